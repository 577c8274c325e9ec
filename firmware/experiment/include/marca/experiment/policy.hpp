// The policies the experiment compares, behind one interface: a Smart
// Selector for the Navigational Agent plus, for learners, a read of the
// learnt values (Fig 7) and the train / evaluate switch. The learners are
// marca::learning's (one per seed and policy, seeded by the seed); the
// intuitive rule is cas::intuitive_navigation_rule and learns nothing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "marca/agents/cas/selector.hpp"
#include "marca/agents/learning/learner.hpp"
#include "marca/agents/learning/nav.hpp"

namespace marca::experiment {

class Policy {
 public:
  virtual ~Policy() = default;
  [[nodiscard]] virtual agents::cas::SmartSelector& selector() noexcept = 0;
  [[nodiscard]] virtual bool learns() const noexcept = 0;
  // The learnt value of (state index of kNavStateSpace, action in the paper's
  // order HUMAN, DELIBERATIVE, REACTIVE); 0 for a policy that does not learn.
  [[nodiscard]] virtual double q(std::size_t state, std::size_t action) const noexcept = 0;
  // Evaluation episodes: greedy choices, no updates.
  virtual void set_evaluation(bool on) noexcept = 0;
  // After every episode (SARSA closes its pending transition);
  // `terminal_reward` is what the end is worth to a learner (the cost-to-go
  // form's unfinished route, TabularLearner::end_episode).
  virtual void end_episode(double terminal_reward) noexcept = 0;
  // A learner's table from / to the crash-safe files `<path>.a` / `<path>.b`
  // (docs/learning.md, "Persistence"); the rule has none and does nothing.
  // False with `error` naming the file and what was wrong.
  [[nodiscard]] virtual bool load_table(const std::string&, std::string&) { return true; }
  [[nodiscard]] virtual bool save_table(const std::string&, std::string&) { return true; }
};

// "q-learning", "sarsa", "double-q", "ucb" (marca::learning with the
// Navigational defaults and the seed mixed into the learner's PRNG) or
// "intuitive". Null with `error` for another name.
[[nodiscard]] std::unique_ptr<Policy> make_policy(std::string_view name, std::uint64_t seed, std::string& error);
// The same with the learners' configuration from `base` (its seed is
// replaced by the mixed one): for a task whose reward has another scale than
// the Navigational Agent's (the spread prior is in reward units).
[[nodiscard]] std::unique_ptr<Policy> make_policy_with(std::string_view name, std::uint64_t seed,
                                                       const agents::learning::LearnerConfig& base,
                                                       std::string& error);

// One --learner-set text, "KEY=VALUE", applied to `cfg`. Keys: gamma, omega,
// epsilon0, epsilon_min, epsilon_decay, ucb_c, pessimism, spread_pessimism,
// spread_prior_sd, spread_prior_weight (numbers), hold_max_rewards (a whole
// number), discount_per_decision (0 or 1). False with `error` naming the key
// or the value that was wrong, and `cfg` unchanged.
[[nodiscard]] bool apply_learner_setting(agents::learning::LearnerConfig& cfg, std::string_view text,
                                         std::string& error);
// The Navigational defaults for a learner given `form` (its prior's scale,
// nav_learner_config(form)) with every setting applied in order.
[[nodiscard]] bool learner_config_with(
    const std::vector<std::string>& settings, agents::learning::LearnerConfig& out, std::string& error,
    agents::learning::NavLearnerReward form = agents::learning::NavLearnerReward::kFull);

using PolicyFactory =
    std::function<std::unique_ptr<Policy>(std::string_view name, std::uint64_t seed, std::string& error)>;

struct ExperimentConfig;
// The policies of `cfg`: learners with the defaults of its learner reward
// form and its --learner-set settings. False with `error` for a bad setting.
[[nodiscard]] bool policy_factory_for(const ExperimentConfig& cfg, PolicyFactory& out, std::string& error);

}  // namespace marca::experiment
