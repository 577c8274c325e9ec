// The Navigational Agent's reinforcement (paper, Section 4): high robot and
// human energy and low interaction effort (HUMAN costs most, REACTIVE least,
// DELIBERATIVE between), plus route progress, arrival and safety terms. A pure
// function of one reselection period's facts; docs/learning.md gives every
// constant and why. Rate terms scale with dt_s, so an episode's sum does not
// depend on the reselect period; every rate term is <= 0, so time passing
// never pays by itself (a stalled chair must not out-earn a moving one).
#pragma once

#include <cstdint>
#include <string_view>

#include "marca/agents/learning/nav.hpp"

namespace marca::agents::learning {

struct NavRewardInputs {
  NavAction action{NavAction::kReactive};  // the unit that drove this period
  std::uint8_t robot_energy{2};            // RE 0 low, 1 medium, 2 high (other: low)
  std::uint8_t human_energy{2};            // HE 0 low, 1 medium, 2 high (other: low)
  double progress_m{0.0};                  // along the route this period, negative when going back
  double dt_s{0.0};                        // the period's length
  double min_clearance_m{1e9};             // nearest obstacle seen during the period (NaN: unknown)
  bool collision{false};                   // contact with an obstacle
  bool arrived{false};                     // the goal was reached in this period
  bool failed{false};                      // the unit gave the step up in this period
  bool sentry_stop{false};                 // the Sentry's reflex stopped the chair in this period
};

// Cost per second per energy level below high (RE and HE each 0..2): full
// energy costs nothing, both low costs 4 levels' worth.
inline constexpr double kEnergyDeficitPerLevelPerS = 0.5;
// Cost of every second on the route (an episode's sum rewards being quick).
inline constexpr double kTimeCostPerS = 0.5;
// Effort per second the unit drives, at full energy: the person's
// interaction effort (HUMAN) and the robot's planning effort (DELIBERATIVE);
// REACTIVE needs neither.
inline constexpr double kEffortHumanPerS = 2.0;
inline constexpr double kEffortDeliberativePerS = 0.5;
inline constexpr double kEffortReactivePerS = 0.0;
// Scarcity: each level the effort's own energy is below high multiplies its
// rate by (1 + k levels). The person's effort weighs on HE, the robot's on RE:
// a tired person's help and a flat battery's planning cost more. At equal
// levels (RE = HE) HUMAN still costs most; with a low battery and a rested
// person, the person's help costs less than the robot's planning.
inline constexpr double kHumanScarcityPerLevel = 0.5;
inline constexpr double kRobotScarcityPerLevel = 2.0;
// Route progress, per metre (both signs); |progress| is capped at
// kMaxProgressSpeedMps * dt_s (odometry glitches must not pay).
inline constexpr double kRewardPerProgressM = 20.0;
inline constexpr double kMaxProgressSpeedMps = 2.0;
inline constexpr double kRewardArrival = 50.0;
// A unit that gives a step up ("reactive: no free direction", a person who
// cannot go on) pays what a completed step earns: without it a unit that
// fails at once ends the episode's costs early and looks cheap.
inline constexpr double kPenaltyFailure = 50.0;
// Safety: clearance below kNearMissM costs up to kNearMissPerS (linear in the
// shortfall); a collision and a reflex stop are events of the period.
inline constexpr double kNearMissM = 0.30;
inline constexpr double kNearMissPerS = 10.0;
inline constexpr double kPenaltySentryStop = 25.0;
inline constexpr double kPenaltyCollision = 500.0;
// A period longer than this counts as this long (a stalled loop must not pay).
inline constexpr double kMaxRewardDtS = 5.0;

struct NavRewardTerms {
  double energy{0.0};  // <= 0: the energy deficit
  double time{0.0};    // <= 0
  double effort{0.0};  // <= 0
  double progress{0.0};
  double arrival{0.0};
  double failure{0.0};  // <= 0: the step given up
  double safety{0.0};  // <= 0: near miss, reflex stop, collision
  [[nodiscard]] double total() const noexcept {
    return energy + time + effort + progress + arrival + failure + safety;
  }
  // The cost-to-go form (NavLearnerReward::kCostToGo): every term but progress.
  [[nodiscard]] double without_progress() const noexcept { return total() - progress; }
};

// What the Navigational Agent hands its Smart Selector as a period's reward
// (docs/learning.md, "The learner's reward: the cost-to-go form"). The
// agent's total_reward() (the experiment's measure) is always the full
// reward.
//   kFull      the full reward of the period (nav_reward()).
//   kCostToGo  every term but progress; a run that ends short of its goal
//              pays kRewardPerProgressM per metre of route it left
//              (nav_unfinished_route_reward(), given by whoever ends the run:
//              TabularLearner::end_episode(terminal_reward)). Over a run
//              the learner's undiscounted sum is then the full reward less
//              kRewardPerProgressM x the route's length: a constant of the
//              run's route that no choice of unit changes, so the best
//              policy is the same, while the return no longer carries how
//              much route was left (most of its spread).
// (NavLearnerReward itself is in nav.hpp: the learner's defaults depend on it.)
[[nodiscard]] std::string_view to_string(NavLearnerReward r) noexcept;
// "full" | "cost-to-go"; false (out untouched) for anything else.
[[nodiscard]] bool nav_learner_reward_from_name(std::string_view name, NavLearnerReward& out) noexcept;
// The route a run left unfinished, as the cost-to-go form's terminal reward:
// -kRewardPerProgressM per metre. A negative or non-finite distance is 0;
// the distance counts up to kMaxUnfinishedRouteM.
inline constexpr double kMaxUnfinishedRouteM = 500.0;
[[nodiscard]] double nav_unfinished_route_reward(double remaining_m) noexcept;

// Non-finite or negative dt_s and non-finite progress count as 0.
[[nodiscard]] NavRewardTerms nav_reward_terms(const NavRewardInputs& in) noexcept;
[[nodiscard]] double nav_reward(const NavRewardInputs& in) noexcept;
// The effort rate of an action (per second) at full energy.
[[nodiscard]] double nav_effort_per_s(NavAction a) noexcept;
// The effort rate with the scarcity of the energy it draws on (RE, HE 0..2,
// other values read as low).
[[nodiscard]] double nav_effort_per_s(NavAction a, std::uint8_t robot_energy, std::uint8_t human_energy) noexcept;

// Collects one reselection period's facts cycle by cycle (the agent's
// step_reward() then takes them). Real-time safe; a cycle with a non-finite
// dt or progress is skipped and counted.
class NavRewardAccumulator {
 public:
  void add_cycle(double dt_s, double progress_m, double min_clearance_m, bool collision,
                 bool sentry_stop) noexcept;
  // The period's inputs for the unit that drove it and the energies now;
  // starts the next period.
  [[nodiscard]] NavRewardInputs take(NavAction action, std::uint8_t robot_energy,
                                     std::uint8_t human_energy, bool arrived,
                                     bool failed = false) noexcept;
  [[nodiscard]] double period_s() const noexcept { return dt_s_; }
  [[nodiscard]] std::uint32_t bad_cycles() const noexcept { return bad_cycles_; }

 private:
  double dt_s_{0.0};
  double progress_m_{0.0};
  double min_clearance_m_{1e9};
  bool collision_{false};
  bool sentry_stop_{false};
  std::uint32_t bad_cycles_{0};
};

}  // namespace marca::agents::learning
