// The Navigational Agent's learning problem (paper, Section 4): 72 states from
// O, LM, CO (no/yes) x RE, HE (low/medium/high), features in the order of
// FactorValues::state(); three actions named like its skill units.
#pragma once

#include <cstddef>
#include <cstdint>

#include "marca/agents/cas/selector.hpp"
#include "marca/agents/learning/learner.hpp"
#include "marca/agents/learning/state_space.hpp"

namespace marca::agents::learning {

// A bad feature reads as the cautious value: obstacle, local minimum and
// critical obstacle present, energies low (docs/learning.md).
inline constexpr StateSpace kNavStateSpace{{2, 2, 2, 3, 3}, {1, 1, 1, 0, 0}};
inline constexpr std::size_t kNavStates = 72;
static_assert(kNavStateSpace.size() == kNavStates);

// Action indices, the paper's order HUMAN, DELIBERATIVE, REACTIVE.
enum class NavAction : std::uint8_t { kHuman = 0, kDeliberative = 1, kReactive = 2 };
inline constexpr std::size_t kNavActionCount = 3;
inline constexpr ActionSet kNavActions{{"human", "deliberative", "reactive"}, kNavActionCount};

// The intuitive rule as a prior: the action it picks starts at kNavPriorQ,
// the others at kNavPriorOtherQ (so an untrained or fallback table behaves
// like the rule). A pair's first update replaces its prior (alpha 1), so the
// prior only orders the untried: with the others at 0 the rule's action,
// once sampled at a negative value, lost at once to every untried action.
inline constexpr double kNavPriorQ = 1.0;
inline constexpr double kNavPriorOtherQ = -10.0;
// What the agent gives the learner as reward (nav_reward.hpp explains):
// the full reward, or its cost-to-go form.
enum class NavLearnerReward : std::uint8_t { kFull = 0, kCostToGo = 1 };
// In the cost-to-go form a run's return is what the rest of it costs, so
// learnt values are negative (about -400 to +50) and an untried action at
// -10 would look better than the rule's tried one: the greedy choice then
// tried every unit in every state (the first tuning run: 14 % HUMAN, -13 %
// against the rule). Its untried actions start below any return of a run
// that ends within 90 s and leaves less than 20 m of its route.
inline constexpr double kNavPriorOtherQCostToGo = -1000.0;
// The greedy choice's pessimism (LearnerConfig::pessimism), in the unit of a
// held decision's return (tens to hundreds with decision holding).
inline constexpr double kNavPessimism = 5.0;
// Spread-aware pessimism (LearnerConfig::spread_pessimism): one standard
// error of the pair's held returns, the spread starting at 100 (the scale of
// an evaluation episode's sd is 200-300) with the weight of two samples.
inline constexpr double kNavSpreadPessimism = 1.0;
inline constexpr double kNavSpreadPriorSd = 100.0;
inline constexpr double kNavSpreadPriorWeight = 2.0;
// Decision holding (LearnerConfig::hold_max_rewards, discount_per_decision):
// a choice holds while the state is unchanged, for up to 120 reselection
// periods (60 s), and gamma discounts per decision (docs/learning.md).
inline constexpr std::uint32_t kNavHoldMaxRewards = 120;
// Epsilon's decay per decision: with holding a mission makes 10 to 20
// decisions, so the floor (0.02) comes after about 270 decisions.
inline constexpr double kNavEpsilonDecay = 0.99;
[[nodiscard]] double nav_intuitive_prior(const cas::SelectorState& state,
                                         std::size_t action) noexcept;
// The same with the others at kNavPriorOtherQCostToGo.
[[nodiscard]] double nav_intuitive_prior_cost_to_go(const cas::SelectorState& state,
                                                    std::size_t action) noexcept;

// Defaults for the Navigational Agent (docs/learning.md): gamma 0.9 per
// decision with decision holding, omega 0.8, epsilon 0.3 -> 0.02 by 0.99
// per decision, the intuitive prior, the pessimistic greedy choice (fixed
// and spread-aware).
[[nodiscard]] LearnerConfig nav_learner_config() noexcept;
// The defaults for a learner given `form` (the prior's scale follows it).
[[nodiscard]] LearnerConfig nav_learner_config(NavLearnerReward form) noexcept;

}  // namespace marca::agents::learning
