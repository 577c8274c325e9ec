// The whole learning pipeline (72-state encoding, Navigational reward,
// Q-learning from the intuitive prior) on a toy stochastic model of a route:
// the paper's Figure 6 comparison in miniature. The model is ours and crude
// (docs/learning.md): what the test shows is that the learner finds and fixes
// where the rule is wrong in it, not figures about the real chair.
#include <gtest/gtest.h>

#include <cstdio>

#include "marca/agents/learning/learners.hpp"
#include "marca/agents/learning/nav_reward.hpp"

namespace marca::agents::learning::test {
namespace {

// One 0.5 s period per step. Progress per step by situation and unit:
//   closed door (CO): only the person gets through (0.2 m);
//   local minimum (LM): reactive stays stuck, deliberative replans (0.15),
//   the person drives out (0.25);
//   obstacle (O): reactive 0.25, deliberative detours slowly (0.1), person 0.2;
//   clear: deliberative 0.35, reactive 0.25, person 0.3.
class ToyRoute {
 public:
  static constexpr double kDtS = 0.5;
  static constexpr double kRouteM = 40.0;
  static constexpr int kMaxSteps = 600;

  explicit ToyRoute(std::uint64_t seed) : rng_(seed) {}

  cas::SelectorState state() const {
    cas::SelectorState s{};
    s.count = 5;
    s.features = {o_, lm_, co_, re_, he_};
    return s;
  }
  bool done() const { return progress_m_ >= kRouteM || steps_ >= kMaxSteps; }

  double step(NavAction a) {
    double dp = 0.0;
    if (co_ != 0) {
      dp = a == NavAction::kHuman ? 0.2 : 0.0;
    } else if (lm_ != 0) {
      dp = a == NavAction::kHuman ? 0.25 : (a == NavAction::kDeliberative ? 0.15 : 0.0);
    } else if (o_ != 0) {
      dp = a == NavAction::kReactive ? 0.25 : (a == NavAction::kDeliberative ? 0.1 : 0.2);
    } else {
      dp = a == NavAction::kDeliberative ? 0.35 : (a == NavAction::kReactive ? 0.25 : 0.3);
    }
    NavRewardInputs in;
    in.action = a;
    in.robot_energy = re_;
    in.human_energy = he_;
    in.progress_m = dp;
    in.dt_s = kDtS;
    in.min_clearance_m = o_ != 0 ? 0.5 : 2.0;
    progress_m_ += dp;
    ++steps_;
    in.arrived = progress_m_ >= kRouteM;
    const double r = nav_reward(in);
    advance(a, dp);
    return r;
  }

 private:
  bool chance(double p) { return rng_.uniform() < p; }
  void advance(NavAction a, double dp) {
    if (co_ != 0) {
      if (a == NavAction::kHuman && ++door_steps_ >= 4) co_ = 0;  // through the door
    } else if (chance(0.02)) {
      co_ = 1;
      door_steps_ = 0;
    }
    if (lm_ != 0) {
      if (dp > 0.0 && chance(0.5)) lm_ = 0;
    } else if (o_ != 0 && a == NavAction::kReactive && chance(0.15)) {
      lm_ = 1;
    }
    o_ = o_ != 0 ? (chance(0.3) ? 0 : 1) : (chance(0.1) ? 1 : 0);
    if (re_ > 0 && chance(0.004)) --re_;
    if (a == NavAction::kHuman) {
      if (he_ > 0 && chance(0.1)) --he_;
    } else if (he_ < 2 && chance(0.05)) {
      ++he_;
    }
  }

  SplitMix64 rng_;
  std::uint8_t o_{0}, lm_{0}, co_{0}, re_{2}, he_{2};
  int door_steps_{0};
  double progress_m_{0.0};
  int steps_{0};
};

double run_episode(TabularLearner& l, std::uint64_t seed) {
  ToyRoute route(seed);
  const std::array<bool, kMaxActions> all{true, true, true, false};
  double total = 0.0;
  while (!route.done()) {
    const std::size_t s = kNavStateSpace.index(route.state()).index;
    const std::uint8_t a = l.choose_action(s, all);
    const double r = route.step(static_cast<NavAction>(a));
    total += r;
    l.learn_action(s, a, r, kNavStateSpace.index(route.state()).index);
  }
  l.end_episode();
  return total;
}

double evaluate(TabularLearner& l, int episodes) {
  l.set_frozen(true);
  double sum = 0.0;
  for (int e = 0; e < episodes; ++e) sum += run_episode(l, 10'000U + static_cast<std::uint64_t>(e));
  l.set_frozen(false);
  return sum / episodes;
}

TEST(ToyRoute, QLearningBeatsTheIntuitiveRuleItStartedFrom) {
  static QLearning rule;  // the prior, never trained: the intuitive algorithm
  static QLearning learnt;
  const double rule_mean = evaluate(rule, 50);
  for (int e = 0; e < 400; ++e) (void)run_episode(learnt, static_cast<std::uint64_t>(e));
  const double learnt_mean = evaluate(learnt, 50);
  std::printf("toy route, mean return over 50 episodes: intuitive %.1f, q-learning %.1f\n",
              rule_mean, learnt_mean);
  EXPECT_GT(learnt_mean, rule_mean);
  // Where the rule is wrong in this model: stuck in a local minimum it keeps
  // the reactive unit, which makes no progress there.
  cas::SelectorState lm{};
  lm.count = 5;
  lm.features = {0, 1, 0, 2, 2};
  const std::size_t s = kNavStateSpace.index(lm).index;
  EXPECT_EQ(rule.best_action(s), static_cast<std::uint8_t>(NavAction::kReactive));
  EXPECT_NE(learnt.best_action(s), static_cast<std::uint8_t>(NavAction::kReactive));
}

}  // namespace
}  // namespace marca::agents::learning::test
