// The Navigational reward's properties: effort order, energy, progress,
// safety, and robustness to bad numbers.
#include "marca/agents/learning/nav_reward.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace marca::agents::learning {
namespace {

NavRewardInputs base() {
  NavRewardInputs in;
  in.robot_energy = 1;
  in.human_energy = 1;
  in.progress_m = 0.25;
  in.dt_s = 0.5;
  in.min_clearance_m = 2.0;
  return in;
}

// The reward of the same period for HUMAN, DELIBERATIVE and REACTIVE.
struct ByAction {
  double human, deliberative, reactive;
};
ByAction by_action(NavRewardInputs in) {
  ByAction b{};
  in.action = NavAction::kHuman;
  b.human = nav_reward(in);
  in.action = NavAction::kDeliberative;
  b.deliberative = nav_reward(in);
  in.action = NavAction::kReactive;
  b.reactive = nav_reward(in);
  return b;
}

TEST(NavReward, HumanCostsMostReactiveLeast) {
  // Over a grid of the other inputs, the order holds at equal energy levels
  // (the scarcity weights can reorder HUMAN and DELIBERATIVE only when the
  // battery is lower than the person is tired: NavReward.LowBatteryRestedPersonPrefersHelp).
  for (std::uint8_t re = 0; re <= 2; ++re) {
    for (std::uint8_t he = re; he <= re; ++he) {
      for (double progress : {-0.5, 0.0, 0.3, 1.0}) {
        for (double clearance : {0.05, 0.5, 5.0}) {
          NavRewardInputs in = base();
          in.robot_energy = re;
          in.human_energy = he;
          in.progress_m = progress;
          in.min_clearance_m = clearance;
          const ByAction b = by_action(in);
          EXPECT_LT(b.human, b.deliberative);
          EXPECT_LT(b.deliberative, b.reactive);
        }
      }
    }
  }
  EXPECT_GT(nav_effort_per_s(NavAction::kHuman), nav_effort_per_s(NavAction::kDeliberative));
  EXPECT_GT(nav_effort_per_s(NavAction::kDeliberative), nav_effort_per_s(NavAction::kReactive));
}

TEST(NavReward, LowBatteryRestedPersonPrefersHelp) {
  NavRewardInputs in = base();
  in.robot_energy = 0;
  in.human_energy = 2;
  const ByAction b = by_action(in);
  EXPECT_GT(b.human, b.deliberative);  // the robot's planning on a flat battery costs more than the person's help
  EXPECT_GT(b.reactive, b.human);      // and the reactive unit needs neither
  // A full battery and a tired person: the person's help costs most.
  in.robot_energy = 2;
  in.human_energy = 0;
  const ByAction full = by_action(in);
  EXPECT_LT(full.human, full.deliberative);
  EXPECT_DOUBLE_EQ(nav_effort_per_s(NavAction::kDeliberative, 0, 2), kEffortDeliberativePerS * (1.0 + 2.0 * kRobotScarcityPerLevel));
  EXPECT_DOUBLE_EQ(nav_effort_per_s(NavAction::kHuman, 0, 7), kEffortHumanPerS * (1.0 + 2.0 * kHumanScarcityPerLevel));
}

TEST(NavReward, HigherEnergyPaysMore) {
  for (NavAction a : {NavAction::kHuman, NavAction::kDeliberative, NavAction::kReactive}) {
    NavRewardInputs in = base();
    in.action = a;
    for (std::uint8_t l = 0; l < 2; ++l) {
      in.robot_energy = l;
      in.human_energy = 1;
      const double lo = nav_reward(in);
      in.robot_energy = static_cast<std::uint8_t>(l + 1);
      EXPECT_GT(nav_reward(in), lo);
      in.robot_energy = 1;
      in.human_energy = l;
      const double hlo = nav_reward(in);
      in.human_energy = static_cast<std::uint8_t>(l + 1);
      EXPECT_GT(nav_reward(in), hlo);
    }
  }
}

TEST(NavReward, ProgressAndArrivalPay) {
  NavRewardInputs in = base();
  in.progress_m = 0.0;
  const double still = nav_reward(in);
  in.progress_m = 0.4;
  EXPECT_GT(nav_reward(in), still);
  in.progress_m = -0.4;
  EXPECT_LT(nav_reward(in), still);
  in.progress_m = 0.0;
  in.arrived = true;
  EXPECT_NEAR(nav_reward(in) - still, kRewardArrival, 1e-12);
}

// Giving a step up costs what completing it earns: a unit that fails at once
// (and so ends the episode's running costs) must not look cheap. Arrival
// wins over a failure flag in the same period.
TEST(NavReward, GivingUpAStepCostsWhatCompletingItEarns) {
  NavRewardInputs in = base();
  const double plain = nav_reward(in);
  in.failed = true;
  EXPECT_NEAR(nav_reward(in), plain - kPenaltyFailure, 1e-12);
  EXPECT_NEAR(nav_reward_terms(in).failure, -kPenaltyFailure, 1e-12);
  EXPECT_DOUBLE_EQ(kPenaltyFailure, kRewardArrival);
  in.arrived = true;
  EXPECT_NEAR(nav_reward(in), plain + kRewardArrival, 1e-12);
  // Through the accumulator, as the Navigational Agent's skill_reward(false) takes it.
  NavRewardAccumulator acc;
  acc.add_cycle(0.5, 0.25, 2.0, false, false);
  const NavRewardInputs taken = acc.take(NavAction::kReactive, 1, 1, false, true);
  EXPECT_TRUE(taken.failed);
  EXPECT_LT(nav_reward(taken), -kPenaltyFailure / 2.0);
}

TEST(NavReward, CollisionIsStronglyNegative) {
  // Worse than any collision-free period at its best, by far.
  NavRewardInputs best = base();
  best.action = NavAction::kReactive;
  best.robot_energy = 2;
  best.human_energy = 2;
  best.dt_s = kMaxRewardDtS;
  best.progress_m = 100.0;  // capped
  best.arrived = true;
  NavRewardInputs crash = best;
  crash.collision = true;
  EXPECT_LT(nav_reward(crash), -kPenaltyCollision / 2.0);
  EXPECT_GT(nav_reward(best) - nav_reward(crash), kPenaltyCollision - 1e-9);
  // A reflex stop and a near miss cost too, and less than a collision.
  NavRewardInputs in = base();
  const double clean = nav_reward(in);
  in.sentry_stop = true;
  EXPECT_NEAR(nav_reward(in), clean - kPenaltySentryStop, 1e-12);
  in = base();
  in.min_clearance_m = 0.1;
  const double near = nav_reward(in);
  EXPECT_LT(near, clean);
  in.min_clearance_m = 0.0;
  EXPECT_LT(nav_reward(in), near);
  EXPECT_GT(nav_reward(in), clean - kPenaltyCollision);
}

TEST(NavReward, StandingStillNeverPays) {
  // Whatever the unit and energies, a period without progress, arrival or
  // safety event is worth at most 0, and strictly less the longer it lasts.
  for (NavAction a : {NavAction::kHuman, NavAction::kDeliberative, NavAction::kReactive}) {
    for (std::uint8_t re = 0; re <= 2; ++re) {
      for (std::uint8_t he = 0; he <= 2; ++he) {
        NavRewardInputs in = base();
        in.action = a;
        in.robot_energy = re;
        in.human_energy = he;
        in.progress_m = 0.0;
        in.dt_s = 1.0;
        const double one = nav_reward(in);
        in.dt_s = 2.0;
        EXPECT_LT(one, 0.0);
        EXPECT_LT(nav_reward(in), one);
      }
    }
  }
}

TEST(NavReward, ScalesWithThePeriodNotTheCallCount) {
  // Two 0.5 s periods pay what one 1 s period pays.
  NavRewardInputs half = base();
  half.dt_s = 0.5;
  half.progress_m = 0.2;
  NavRewardInputs full = half;
  full.dt_s = 1.0;
  full.progress_m = 0.4;
  EXPECT_NEAR(2.0 * nav_reward(half), nav_reward(full), 1e-12);
}

TEST(NavReward, BadNumbersAreBounded) {
  NavRewardInputs in = base();
  in.dt_s = std::nan("");
  in.progress_m = INFINITY;
  in.min_clearance_m = std::nan("");
  in.robot_energy = 200;
  in.human_energy = 7;
  const NavRewardTerms t = nav_reward_terms(in);
  EXPECT_TRUE(std::isfinite(t.total()));
  EXPECT_DOUBLE_EQ(t.energy, 0.0);  // dt 0
  EXPECT_DOUBLE_EQ(t.time, 0.0);
  EXPECT_DOUBLE_EQ(t.progress, 0.0);
  EXPECT_DOUBLE_EQ(t.safety, 0.0);
  in = base();
  in.dt_s = 1e9;
  in.progress_m = 1e9;
  const NavRewardTerms big = nav_reward_terms(in);
  EXPECT_GE(big.energy, -kEnergyDeficitPerLevelPerS * 4.0 * kMaxRewardDtS - 1e-9);
  EXPECT_GE(big.time, -kTimeCostPerS * kMaxRewardDtS - 1e-9);
  EXPECT_LE(big.progress, kRewardPerProgressM * kMaxProgressSpeedMps * kMaxRewardDtS + 1e-9);
  // An out-of-range energy level reads as low.
  in = base();
  in.robot_energy = 9;
  NavRewardInputs low = base();
  low.robot_energy = 0;
  EXPECT_DOUBLE_EQ(nav_reward(in), nav_reward(low));
}

TEST(NavRewardAccumulator, SumsAPeriodAndStartsTheNext) {
  NavRewardAccumulator acc;
  for (int k = 0; k < 10; ++k) acc.add_cycle(0.05, 0.02, 1.0 - 0.05 * k, false, k == 3);
  acc.add_cycle(std::nan(""), 0.5, 2.0, true, false);  // broken timing, the collision still counts
  const NavRewardInputs in = acc.take(NavAction::kDeliberative, 2, 1, false);
  EXPECT_NEAR(in.dt_s, 0.5, 1e-12);
  EXPECT_NEAR(in.progress_m, 0.2, 1e-12);
  EXPECT_NEAR(in.min_clearance_m, 0.55, 1e-12);
  EXPECT_TRUE(in.collision);
  EXPECT_TRUE(in.sentry_stop);
  EXPECT_EQ(in.action, NavAction::kDeliberative);
  EXPECT_EQ(in.robot_energy, 2U);
  EXPECT_EQ(acc.bad_cycles(), 1U);
  const NavRewardInputs next = acc.take(NavAction::kReactive, 2, 2, true);
  EXPECT_DOUBLE_EQ(next.dt_s, 0.0);
  EXPECT_FALSE(next.collision);
  EXPECT_TRUE(next.arrived);
  EXPECT_EQ(acc.bad_cycles(), 1U);
}

}  // namespace
}  // namespace marca::agents::learning

namespace marca::agents::learning {
namespace {

// The cost-to-go form (NavLearnerReward::kCostToGo): over any run, the
// learner's sum (every term but progress, plus the unfinished route at the
// end) is the full reward's sum less 20 per metre of the route, whatever the
// units did: a constant of the route, so it cannot change which policy is
// best. Property test over random runs, arrived or not, some going back.
TEST(NavLearnerReward, CostToGoSumIsTheFullSumLessTheRoutesWorth) {
  std::uint64_t x = 0x9e3779b97f4a7c15ULL;
  auto next = [&x]() {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    return static_cast<double>(x % 1'000'000) / 1'000'000.0;
  };
  for (int run = 0; run < 200; ++run) {
    const double route_m = 5.0 + 40.0 * next();
    double left_m = route_m;
    double full = 0.0, learner = 0.0;
    const int periods = 10 + static_cast<int>(next() * 150.0);
    for (int k = 0; k < periods && left_m > 0.0; ++k) {
      NavRewardInputs in;
      in.action = static_cast<NavAction>(static_cast<int>(next() * 3.0) % 3);
      in.robot_energy = static_cast<std::uint8_t>(static_cast<int>(next() * 3.0) % 3);
      in.human_energy = static_cast<std::uint8_t>(static_cast<int>(next() * 3.0) % 3);
      in.dt_s = 0.5;
      in.progress_m = std::min(left_m, next() * 0.9 - 0.2);  // within the 2 m/s cap
      in.min_clearance_m = 0.1 + next();
      in.sentry_stop = next() < 0.02;
      left_m -= in.progress_m;
      in.arrived = left_m <= 1e-9;
      const NavRewardTerms t = nav_reward_terms(in);
      full += t.total();
      learner += t.without_progress();
    }
    learner += nav_unfinished_route_reward(left_m);
    EXPECT_NEAR(learner, full - kRewardPerProgressM * route_m, 1e-6) << "run " << run;
  }
}

TEST(NavLearnerReward, NamesAndTheUnfinishedRoutesBounds) {
  NavLearnerReward r = NavLearnerReward::kFull;
  EXPECT_TRUE(nav_learner_reward_from_name("cost-to-go", r));
  EXPECT_EQ(r, NavLearnerReward::kCostToGo);
  EXPECT_EQ(to_string(r), "cost-to-go");
  EXPECT_TRUE(nav_learner_reward_from_name("full", r));
  EXPECT_EQ(to_string(r), "full");
  EXPECT_FALSE(nav_learner_reward_from_name("Full", r));
  EXPECT_FALSE(nav_learner_reward_from_name("", r));
  EXPECT_EQ(r, NavLearnerReward::kFull);  // untouched by a bad name
  EXPECT_DOUBLE_EQ(nav_unfinished_route_reward(2.5), -50.0);
  EXPECT_DOUBLE_EQ(nav_unfinished_route_reward(0.0), 0.0);
  EXPECT_DOUBLE_EQ(nav_unfinished_route_reward(-3.0), 0.0);  // past the goal is not a bonus
  EXPECT_DOUBLE_EQ(nav_unfinished_route_reward(std::nan("")), 0.0);
  EXPECT_DOUBLE_EQ(nav_unfinished_route_reward(1e9), -kRewardPerProgressM * kMaxUnfinishedRouteM);
}

}  // namespace
}  // namespace marca::agents::learning
