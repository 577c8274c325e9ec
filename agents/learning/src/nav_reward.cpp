// The Navigational reward: energy, interaction effort, progress, safety.
#include "marca/agents/learning/nav_reward.hpp"

#include <algorithm>
#include <cmath>

namespace marca::agents::learning {

namespace {
// Out-of-range levels read as low, like the state space's fallback.
double level(std::uint8_t l) noexcept {
  return l <= 2 ? static_cast<double>(l) : 0.0;
}
}  // namespace

double nav_effort_per_s(NavAction a) noexcept {
  switch (a) {
    case NavAction::kHuman:
      return kEffortHumanPerS;
    case NavAction::kDeliberative:
      return kEffortDeliberativePerS;
    case NavAction::kReactive:
      return kEffortReactivePerS;
  }
  return kEffortHumanPerS;  // an unknown action is charged the most
}

double nav_effort_per_s(NavAction a, std::uint8_t robot_energy, std::uint8_t human_energy) noexcept {
  const bool person = a == NavAction::kHuman;
  const double below = 2.0 - level(person ? human_energy : robot_energy);
  const double k = person ? kHumanScarcityPerLevel : kRobotScarcityPerLevel;
  return nav_effort_per_s(a) * (1.0 + k * below);
}

NavRewardTerms nav_reward_terms(const NavRewardInputs& in) noexcept {
  NavRewardTerms t{};
  const double dt = std::isfinite(in.dt_s) ? std::clamp(in.dt_s, 0.0, kMaxRewardDtS) : 0.0;
  const double deficit = (2.0 - level(in.robot_energy)) + (2.0 - level(in.human_energy));
  t.energy = -kEnergyDeficitPerLevelPerS * deficit * dt;
  t.time = -kTimeCostPerS * dt;
  t.effort = -nav_effort_per_s(in.action, in.robot_energy, in.human_energy) * dt;
  const double cap_m = kMaxProgressSpeedMps * dt;
  const double progress =
      std::isfinite(in.progress_m) ? std::clamp(in.progress_m, -cap_m, cap_m) : 0.0;
  t.progress = kRewardPerProgressM * progress;
  t.arrival = in.arrived ? kRewardArrival : 0.0;
  t.failure = in.failed && !in.arrived ? -kPenaltyFailure : 0.0;
  double safety = 0.0;
  if (!std::isnan(in.min_clearance_m) && in.min_clearance_m < kNearMissM) {
    const double shortfall = std::clamp((kNearMissM - in.min_clearance_m) / kNearMissM, 0.0, 1.0);
    safety -= kNearMissPerS * shortfall * dt;
  }
  if (in.sentry_stop) safety -= kPenaltySentryStop;
  if (in.collision) safety -= kPenaltyCollision;
  t.safety = safety;
  return t;
}

std::string_view to_string(NavLearnerReward r) noexcept {
  return r == NavLearnerReward::kCostToGo ? "cost-to-go" : "full";
}

bool nav_learner_reward_from_name(std::string_view name, NavLearnerReward& out) noexcept {
  if (name == "full") {
    out = NavLearnerReward::kFull;
    return true;
  }
  if (name == "cost-to-go") {
    out = NavLearnerReward::kCostToGo;
    return true;
  }
  return false;
}

double nav_unfinished_route_reward(double remaining_m) noexcept {
  if (!std::isfinite(remaining_m) || remaining_m <= 0.0) return 0.0;
  return -kRewardPerProgressM * std::min(remaining_m, kMaxUnfinishedRouteM);
}

double nav_reward(const NavRewardInputs& in) noexcept {
  return nav_reward_terms(in).total();
}

void NavRewardAccumulator::add_cycle(double dt_s, double progress_m, double min_clearance_m,
                                     bool collision, bool sentry_stop) noexcept {
  // Safety facts count even from a cycle whose timing is broken.
  collision_ = collision_ || collision;
  sentry_stop_ = sentry_stop_ || sentry_stop;
  if (!std::isnan(min_clearance_m) && min_clearance_m < min_clearance_m_)
    min_clearance_m_ = min_clearance_m;
  if (!std::isfinite(dt_s) || dt_s < 0.0 || !std::isfinite(progress_m)) {
    ++bad_cycles_;
    return;
  }
  dt_s_ += dt_s;
  progress_m_ += progress_m;
}

NavRewardInputs NavRewardAccumulator::take(NavAction action, std::uint8_t robot_energy,
                                           std::uint8_t human_energy, bool arrived,
                                           bool failed) noexcept {
  NavRewardInputs in;
  in.action = action;
  in.robot_energy = robot_energy;
  in.human_energy = human_energy;
  in.progress_m = progress_m_;
  in.dt_s = dt_s_;
  in.min_clearance_m = min_clearance_m_;
  in.collision = collision_;
  in.arrived = arrived;
  in.failed = failed;
  in.sentry_stop = sentry_stop_;
  const std::uint32_t bad = bad_cycles_;
  *this = NavRewardAccumulator{};
  bad_cycles_ = bad;
  return in;
}

}  // namespace marca::agents::learning
