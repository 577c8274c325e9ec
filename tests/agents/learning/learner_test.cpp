// The learners' behaviour: convergence on a known MDP, per-pair learning
// rates, epsilon decay, eligibility, unit mapping by name, SARSA's on-policy
// target, Double Q and UCB1 sanity, frozen mode, bad input counted.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <tuple>

#include "fixtures.hpp"
#include "marca/agents/learning/nav_reward.hpp"
#include "marca/agents/learning/learners.hpp"
#include "marca/agents/learning/slot.hpp"

namespace marca::agents::learning::test {
namespace {

LearnerConfig chain_config() {
  LearnerConfig c{};
  c.gamma = 0.9;
  c.epsilon0 = 0.5;
  c.epsilon_min = 0.05;
  c.epsilon_decay = 0.9995;
  c.seed = 7;
  return c;
}

// After training, the greedy policy is optimal (right everywhere) and Q is
// near `want`: tightly for the greedy action (visited all the time), more
// loosely for "stay", which only exploration visits (its learning rate has
// decayed less far along its fixed point).
template <class L>
void expect_converges(const std::array<std::array<double, 2>, ChainMdp::kStates>& want,
                      double tol_right, double tol_stay) {
  static L l(chain_config(), kChainSpace, kChainActions);
  l.reset();
  train_chain(l, 20000, 11);
  for (std::size_t s = 0; s < ChainMdp::kTerminal; ++s) {
    EXPECT_EQ(l.best_action(s), ChainMdp::kRight) << "state " << s;
    EXPECT_NEAR(l.q(s, ChainMdp::kRight), want[s][ChainMdp::kRight], tol_right) << "state " << s;
    EXPECT_NEAR(l.q(s, ChainMdp::kStay), want[s][ChainMdp::kStay], tol_stay) << "state " << s;
    EXPECT_GT(l.visits(s, ChainMdp::kStay), 0U);
  }
}

TEST(QLearning, ConvergesToOptimalQOnChain) {
  expect_converges<QLearning>(ChainMdp::optimal_q(0.9), 1e-6, 0.05);
}
TEST(Sarsa, LearnsTheEpsilonGreedyPolicysQOnChain) {
  // On-policy: the Q of the epsilon-greedy policy it follows (epsilon at its floor).
  expect_converges<Sarsa>(ChainMdp::epsilon_greedy_q(0.9, chain_config().epsilon_min), 0.3, 0.5);
}
TEST(DoubleQ, ConvergesToOptimalQOnChain) {
  expect_converges<DoubleQ>(ChainMdp::optimal_q(0.9), 1e-3, 0.2);
}

TEST(QLearning, RuleFourWithPerPairDecayingRate) {
  LearnerConfig c = chain_config();
  c.omega = 0.8;
  QLearning l(c, kChainSpace, kChainActions);
  EXPECT_DOUBLE_EQ(l.alpha(0, 0), 1.0);
  double q = 0.0;
  for (int n = 0; n < 50; ++n) {
    const double alpha = 1.0 / std::pow(1.0 + n, 0.8);
    EXPECT_NEAR(l.alpha(0, ChainMdp::kStay), alpha, 1e-12);
    // s' = 3 whose Q is 0: target = r.
    l.learn_action(0, ChainMdp::kStay, 2.0, 3);
    q = (1.0 - alpha) * q + alpha * 2.0;
    EXPECT_NEAR(l.q(0, ChainMdp::kStay), q, 1e-12);
    EXPECT_EQ(l.visits(0, ChainMdp::kStay), static_cast<std::uint32_t>(n + 1));
  }
  // Other pairs keep their own rate.
  EXPECT_DOUBLE_EQ(l.alpha(0, ChainMdp::kRight), 1.0);
  EXPECT_DOUBLE_EQ(l.alpha(1, ChainMdp::kStay), 1.0);
  EXPECT_EQ(l.visits(1, ChainMdp::kStay), 0U);
  // Bootstrap on max_a' Q(s', a').
  l.learn_action(2, ChainMdp::kRight, 1.0, 0);
  EXPECT_NEAR(l.q(2, ChainMdp::kRight), 1.0 + 0.9 * l.q(0, ChainMdp::kStay), 1e-12);
}

TEST(QLearning, OmegaIsClampedIntoTheConvergentRange) {
  LearnerConfig c = chain_config();
  c.omega = 0.2;
  QLearning low(c, kChainSpace, kChainActions);
  EXPECT_GT(low.config().omega, 0.5);
  c.omega = 3.0;
  QLearning high(c, kChainSpace, kChainActions);
  EXPECT_LE(high.config().omega, 1.0);
}

TEST(Epsilon, DecaysPerDecisionToItsFloor) {
  LearnerConfig c = chain_config();
  c.epsilon0 = 0.4;
  c.epsilon_decay = 0.99;
  c.epsilon_min = 0.1;
  QLearning l(c, kChainSpace, kChainActions);
  const std::array<bool, kMaxActions> both{true, true, false, false};
  EXPECT_DOUBLE_EQ(l.epsilon(), 0.4);
  for (int k = 1; k <= 300; ++k) {
    (void)l.choose_action(0, both);
    EXPECT_NEAR(l.epsilon(), std::max(0.1, 0.4 * std::pow(0.99, k)), 1e-9) << k;
  }
  EXPECT_DOUBLE_EQ(l.epsilon(), 0.1);
}

TEST(Epsilon, OneExploresAlwaysZeroNever) {
  LearnerConfig c = chain_config();
  c.epsilon0 = 1.0;
  c.epsilon_min = 1.0;
  c.epsilon_decay = 1.0;
  QLearning explorer(c, kChainSpace, kChainActions);
  c.epsilon0 = 0.0;
  c.epsilon_min = 0.0;
  QLearning exploiter(c, kChainSpace, kChainActions);
  exploiter.learn_action(0, ChainMdp::kRight, 5.0, 1);
  const std::array<bool, kMaxActions> both{true, true, false, false};
  std::array<int, 2> picks{};
  for (int k = 0; k < 2000; ++k) {
    picks[explorer.choose_action(0, both)]++;
    EXPECT_EQ(explorer.last_reason(), "explore");
    EXPECT_EQ(exploiter.choose_action(0, both), ChainMdp::kRight);
    EXPECT_EQ(exploiter.last_reason(), "exploit");
  }
  // Uniform exploration: both actions about half the time (binomial, 2000 draws).
  EXPECT_GT(picks[0], 800);
  EXPECT_GT(picks[1], 800);
  EXPECT_EQ(explorer.counters().explorations, 2000U);
  EXPECT_EQ(exploiter.counters().exploitations, 2000U);
}

class Eligibility : public ::testing::TestWithParam<Algorithm> {};

TEST_P(Eligibility, IneligibleUnitsAreNeverChosen) {
  LearnerConfig c = nav_learner_config();
  c.epsilon0 = 1.0;  // explore as much as possible
  c.epsilon_decay = 1.0;
  c.epsilon_min = 1.0;
  static LearnerSlot slot;
  ASSERT_TRUE(slot.emplace(GetParam(), c));
  TabularLearner& l = slot.learner();
  NamedUnit reactive("reactive"), deliberative("deliberative"),
      human("human", cas::SkillKind::kHuman);
  const std::array<cas::SkillUnit*, cas::kSkillUnits> units{&reactive, &deliberative, &human,
                                                            nullptr};
  SplitMix64 rng(3);
  for (int k = 0; k < 20000; ++k) {
    std::array<bool, cas::kSkillUnits> eligible{};
    for (std::size_t u = 0; u < cas::kSkillUnits; ++u) eligible[u] = (rng.next() & 1U) != 0;
    const cas::SelectorState s = kNavStateSpace.decode(rng.below(72));
    const cas::UnitChoice ch = l.select(s, cas::ActionKind::kGoTo, units, eligible);
    const bool any = eligible[0] || eligible[1] || eligible[2];
    if (!any) {
      EXPECT_EQ(ch.unit, 0xFF);
      EXPECT_EQ(ch.reason, "no eligible unit");
      continue;
    }
    ASSERT_LT(ch.unit, 3U);
    ASSERT_TRUE(eligible[ch.unit]) << "unit " << int{ch.unit} << " at " << k;
    if (static_cast<int>(eligible[0]) + eligible[1] + eligible[2] == 1) {
      EXPECT_EQ(ch.reason, "only eligible");
    }
    l.reward(s, ch.unit, rng.uniform() - 0.5, kNavStateSpace.decode(rng.below(72)));
  }
  // Unit slot 3 is empty; an eligible nullptr is never chosen either.
  EXPECT_EQ(l.counters().bad_units, 0U);
}

INSTANTIATE_TEST_SUITE_P(All, Eligibility,
                         ::testing::Values(Algorithm::kQLearning, Algorithm::kSarsa,
                                           Algorithm::kDoubleQ, Algorithm::kUcb),
                         [](const auto& p) {
                           std::string n(to_string(p.param));
                           for (char& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

TEST(UnitMapping, ByNameWhateverTheRegistrationOrder) {
  NamedUnit reactive("reactive"), deliberative("deliberative"),
      human("human", cas::SkillKind::kHuman), other("teleop");
  static QLearning l;
  // NavigationalAgent's order: reactive, deliberative, human.
  l.bind_units({&reactive, &deliberative, &human, nullptr});
  EXPECT_EQ(l.action_of_unit(0), static_cast<std::uint8_t>(NavAction::kReactive));
  EXPECT_EQ(l.action_of_unit(1), static_cast<std::uint8_t>(NavAction::kDeliberative));
  EXPECT_EQ(l.action_of_unit(2), static_cast<std::uint8_t>(NavAction::kHuman));
  EXPECT_EQ(l.action_of_unit(3), TabularLearner::kNoAction);
  // Another order and an unknown unit.
  l.bind_units({&other, &human, &reactive, &deliberative});
  EXPECT_EQ(l.action_of_unit(0), TabularLearner::kNoAction);
  EXPECT_EQ(l.action_of_unit(1), static_cast<std::uint8_t>(NavAction::kHuman));
  EXPECT_EQ(l.action_of_unit(3), static_cast<std::uint8_t>(NavAction::kDeliberative));
  // The reward lands on the action of the unit, not on the unit's index.
  const cas::SelectorState s = kNavStateSpace.decode(10);
  const std::size_t si = kNavStateSpace.index(s).index;
  l.reward(s, 2, 7.0, kNavStateSpace.decode(11));
  EXPECT_EQ(l.visits(si, static_cast<std::size_t>(NavAction::kReactive)), 1U);
  EXPECT_EQ(l.visits(si, static_cast<std::size_t>(NavAction::kHuman)), 0U);
  l.reward(s, 0, 7.0, s);  // "teleop" is no action
  EXPECT_EQ(l.counters().unlearnt_rewards, 1U);
  l.reward(s, 4, 7.0, s);  // no such unit
  l.reward(s, 0xFF, 7.0, s);
  EXPECT_EQ(l.counters().bad_units, 2U);
  EXPECT_EQ(l.counters().updates, 1U);
}

TEST(UnitMapping, UnknownUnitIsNeverChosen) {
  NamedUnit other("teleop"), reactive("reactive");
  LearnerConfig c = nav_learner_config();
  c.epsilon0 = 1.0;
  c.epsilon_min = 1.0;
  QLearning l(c);
  for (int k = 0; k < 100; ++k) {
    const cas::UnitChoice ch =
        l.select(kNavStateSpace.decode(0), cas::ActionKind::kGoTo,
                 {&other, &reactive, nullptr, nullptr}, {true, true, false, false});
    EXPECT_EQ(ch.unit, 1U);
    EXPECT_EQ(ch.reason, "only eligible");
  }
  EXPECT_EQ(l.counters().unknown_units, 100U);
}

TEST(UnitMapping, AnActionOnlyAnUnlearntUnitHandlesStillGetsItsUnit) {
  // The Navigational "stop" unit for (stop): the learner must not fail it.
  NamedUnit reactive("reactive"), stop("stop");
  static QLearning l;
  const std::array<cas::SkillUnit*, cas::kSkillUnits> units{&reactive, nullptr, nullptr, &stop};
  const cas::UnitChoice ch = l.select(kNavStateSpace.decode(0), cas::ActionKind::kStop, units,
                                      {false, false, false, true});
  EXPECT_EQ(ch.unit, 3U);
  EXPECT_EQ(ch.reason, "not learnt: first eligible");
  EXPECT_EQ(l.counters().unlearnt_choices, 1U);
  EXPECT_EQ(l.counters().decisions, 0U);  // not a learning decision
  l.reward(kNavStateSpace.decode(0), 3, 1.0, kNavStateSpace.decode(0));
  EXPECT_EQ(l.counters().unlearnt_rewards, 1U);
  EXPECT_EQ(l.counters().updates, 0U);
  // Nothing eligible at all: no unit.
  EXPECT_EQ(l.select(kNavStateSpace.decode(0), cas::ActionKind::kStop, units, {}).unit, 0xFF);
}

TEST(Sarsa, BootstrapsOnTheActionActuallyTaken) {
  LearnerConfig c = chain_config();
  Sarsa sarsa(c, kChainSpace, kChainActions);
  QLearning ql(c, kChainSpace, kChainActions);
  // Make Q(1, right) = 10 and Q(1, stay) = 2 in both (first updates: alpha 1).
  for (TabularLearner* l :
       {static_cast<TabularLearner*>(&sarsa), static_cast<TabularLearner*>(&ql)}) {
    l->learn_action(1, ChainMdp::kRight, 10.0, ChainMdp::kTerminal);
    l->learn_action(1, ChainMdp::kStay, 2.0, ChainMdp::kTerminal);
    l->end_episode();
  }
  ASSERT_DOUBLE_EQ(sarsa.q(1, ChainMdp::kRight), 10.0);
  ASSERT_DOUBLE_EQ(sarsa.q(1, ChainMdp::kStay), 2.0);
  // (0, right, 0, 1) then the agent stays in 1.
  sarsa.learn_action(0, ChainMdp::kRight, 0.0, 1);
  EXPECT_TRUE(sarsa.pending());
  EXPECT_DOUBLE_EQ(sarsa.q(0, ChainMdp::kRight), 0.0);  // waits for a'
  sarsa.learn_action(1, ChainMdp::kStay, 1.0, 1);
  EXPECT_NEAR(sarsa.q(0, ChainMdp::kRight), 0.9 * 2.0, 1e-12);
  ql.learn_action(0, ChainMdp::kRight, 0.0, 1);
  EXPECT_NEAR(ql.q(0, ChainMdp::kRight), 0.9 * 10.0, 1e-12);
  // end_episode closes the pending one as terminal: target = r.
  sarsa.end_episode();
  EXPECT_FALSE(sarsa.pending());
  EXPECT_EQ(sarsa.visits(1, ChainMdp::kStay), 2U);
}

TEST(DoubleQ, MeanOfTwoTablesAndVisitsOfBoth) {
  DoubleQ l(chain_config(), kChainSpace, kChainActions);
  EXPECT_EQ(l.table_count(), 2U);
  for (int k = 0; k < 200; ++k) l.learn_action(0, ChainMdp::kStay, 3.0, ChainMdp::kTerminal);
  EXPECT_EQ(l.visits(0, ChainMdp::kStay), 200U);
  const std::uint32_t n0 = l.table(0).visits(0, ChainMdp::kStay);
  const std::uint32_t n1 = l.table(1).visits(0, ChainMdp::kStay);
  EXPECT_EQ(n0 + n1, 200U);
  // Each table is updated about half the time (fair coin).
  EXPECT_GT(n0, 60U);
  EXPECT_GT(n1, 60U);
  EXPECT_NEAR(l.q(0, ChainMdp::kStay), 0.5 * (l.table(0).q(0, 0) + l.table(1).q(0, 0)), 1e-12);
  EXPECT_NEAR(l.q(0, ChainMdp::kStay), 3.0, 1e-9);  // terminal s': target = r
}

TEST(DoubleQ, LessOverestimationThanQLearningOnNoisyRewards) {
  // One state, both actions pay N(0,1)-like noise with mean 0 and go to a
  // state whose actions also pay noise: max over noisy estimates is biased up.
  const StateSpace space{{2}};
  const ActionSet acts{{"a", "b"}, 2};
  LearnerConfig c{};
  c.gamma = 0.9;
  c.seed = 5;
  QLearning q(c, space, acts);
  DoubleQ d(c, space, acts);
  SplitMix64 rng(9);
  for (int k = 0; k < 3000; ++k) {
    const std::size_t a = rng.below(2);
    const double r = (rng.uniform() - 0.5) * 4.0;
    q.learn_action(0, a, r, 1);
    d.learn_action(0, a, r, 1);
    const std::size_t b = rng.below(2);
    const double r1 = (rng.uniform() - 0.5) * 4.0;
    q.learn_action(1, b, r1, 1);
    d.learn_action(1, b, r1, 1);
  }
  const double qmax = std::max(q.q(0, 0), q.q(0, 1));
  const double dmax = std::max(d.q(0, 0), d.q(0, 1));
  EXPECT_LT(dmax, qmax);
}

TEST(Ucb1, TriesEveryArmThenPrefersTheBest) {
  const StateSpace space{{1}};
  const ActionSet acts{{"low", "high", "mid"}, 3};
  LearnerConfig c{};
  c.ucb_c = 0.5;
  Ucb1 u(c, space, acts);
  const std::array<bool, kMaxActions> all{true, true, true, false};
  const std::array<double, 3> pay{0.0, 1.0, 0.5};
  std::array<int, 3> plays{};
  for (int k = 0; k < 3; ++k) {
    const std::uint8_t a = u.choose_action(0, all);
    EXPECT_EQ(u.last_reason(), "ucb");
    plays[a]++;
    u.learn_action(0, a, pay[a], 0);
  }
  EXPECT_EQ(plays, (std::array<int, 3>{1, 1, 1}));
  for (int k = 0; k < 2000; ++k) {
    const std::uint8_t a = u.choose_action(0, all);
    plays[a]++;
    u.learn_action(0, a, pay[a], 0);
  }
  EXPECT_GT(plays[1], 1800);
  EXPECT_DOUBLE_EQ(u.q(0, 1), 1.0);
  EXPECT_DOUBLE_EQ(u.q(0, 2), 0.5);
  EXPECT_EQ(u.best_action(0), 1U);
  // Its index: mean + c sqrt(2 ln N / n).
  const double n_total = 2003.0;
  EXPECT_NEAR(u.index(0, 2), 0.5 + 0.5 * std::sqrt(2.0 * std::log(n_total) / plays[2]), 1e-9);
}

TEST(Frozen, GreedyAndNoUpdates) {
  static QLearning l;
  const std::size_t s = 0;  // O=LM=CO=0, RE=HE=low: the prior says deliberative
  EXPECT_EQ(l.best_action(s), static_cast<std::uint8_t>(NavAction::kDeliberative));
  l.set_frozen(true);
  const std::array<bool, kMaxActions> all{true, true, true, false};
  for (int k = 0; k < 500; ++k) {
    EXPECT_EQ(l.choose_action(s, all), static_cast<std::uint8_t>(NavAction::kDeliberative));
    EXPECT_EQ(l.last_reason(), "exploit");
    l.learn_action(s, 0, 100.0, s);
  }
  EXPECT_EQ(l.counters().updates, 0U);
  EXPECT_EQ(l.counters().frozen_rewards, 500U);
  EXPECT_DOUBLE_EQ(l.q(s, 0), kNavPriorOtherQ);  // the prior, untouched
  l.set_frozen(false);
  l.learn_action(s, 0, 100.0, s);
  EXPECT_EQ(l.counters().updates, 1U);
}

TEST(BadInput, CountedAndIgnored) {
  static QLearning l;
  l.learn_action(0, 0, std::nan(""), 1);
  l.learn_action(0, 0, INFINITY, 1);
  EXPECT_EQ(l.counters().bad_rewards, 2U);
  l.learn_action(72, 0, 1.0, 1);
  l.learn_action(0, 0, 1.0, 500);
  EXPECT_EQ(l.counters().bad_states, 2U);
  l.learn_action(0, 3, 1.0, 1);
  l.reward(kNavStateSpace.decode(0), 9, 1.0, kNavStateSpace.decode(0));
  EXPECT_EQ(l.counters().bad_units, 2U);  // action 3 of 3, unit 9 of 4
  EXPECT_EQ(l.counters().updates, 0U);
  // A state with an out-of-range feature is learnt under its fallback, counted.
  NamedUnit reactive("reactive");
  cas::SelectorState bad = kNavStateSpace.decode(0);
  bad.features[3] = 9;
  const cas::UnitChoice ch =
      l.select(bad, cas::ActionKind::kGoTo, {&reactive, nullptr, nullptr, nullptr},
               {true, false, false, false});
  EXPECT_EQ(ch.unit, 0U);
  EXPECT_EQ(l.counters().bad_states, 3U);
}

TEST(Prior, IntuitiveRuleIsTheDefaultTable) {
  static QLearning l;
  for (std::size_t i = 0; i < kNavStates; ++i) {
    const cas::SelectorState s = kNavStateSpace.decode(i);
    NavAction want = NavAction::kReactive;
    if (s.features[cas::kFeatureCriticalObstacle] != 0) {
      want = NavAction::kHuman;
    } else if (s.features[cas::kFeatureObstacle] == 0 &&
               s.features[cas::kFeatureLocalMinimum] == 0) {
      want = NavAction::kDeliberative;
    }
    EXPECT_EQ(l.best_action(i), static_cast<std::uint8_t>(want)) << i;
  }
  LearnerConfig zeros = nav_learner_config();
  zeros.prior = nullptr;
  static QLearning z(zeros);
  for (std::size_t i = 0; i < kNavStates; ++i) EXPECT_DOUBLE_EQ(z.q(i, 1), 0.0);
}

// In the cost-to-go form returns are negative: the rule's action, once
// tried at a return of a few hundred below 0, must still beat the untried
// ones (with the full form's -10 they won at once and the greedy choice
// tried every unit in every state).
TEST(Prior, TheCostToGoFormsUntriedActionsStayBelowATriedReturn) {
  static QLearning full(nav_learner_config(NavLearnerReward::kFull));
  static QLearning cost_to_go(nav_learner_config(NavLearnerReward::kCostToGo));
  for (const auto form : {NavLearnerReward::kFull, NavLearnerReward::kCostToGo}) {
    QLearning& l = form == NavLearnerReward::kFull ? full : cost_to_go;
    const cas::SelectorState clear = kNavStateSpace.decode(0);
    ASSERT_EQ(clear.features[cas::kFeatureObstacle], 0);
    ASSERT_EQ(clear.features[cas::kFeatureCriticalObstacle], 0);
    const std::size_t i = kNavStateSpace.index(clear).index;
    const auto d = static_cast<std::size_t>(NavAction::kDeliberative);
    ASSERT_EQ(l.best_action(i), d);
    const double ret = form == NavLearnerReward::kCostToGo ? -300.0 : 300.0;  // a clear way's return in each form
    l.learn_action(i, d, ret, i, 0.0);
    EXPECT_EQ(l.best_action(i), d) << to_string(form);
  }
}

TEST(Determinism, SameSeedSameChoices) {
  static QLearning a;
  static QLearning b;
  const std::array<bool, kMaxActions> all{true, true, true, false};
  for (int k = 0; k < 1000; ++k) {
    const std::size_t s = static_cast<std::size_t>(k) % kNavStates;
    const std::uint8_t ca = a.choose_action(s, all);
    ASSERT_EQ(ca, b.choose_action(s, all));
    a.learn_action(s, ca, static_cast<double>(k % 7), (s + 1) % kNavStates);
    b.learn_action(s, ca, static_cast<double>(k % 7), (s + 1) % kNavStates);
  }
}

// Decision holding (LearnerConfig::hold_max_rewards): while the state stays
// the same, the chosen unit is kept without an exploration draw, and the
// periods' rewards make one transition, discounted per period, learnt when
// the state changes, when the hold is full, or as terminal at the episode's end.
TEST(Hold, AStretchOfUnchangedStateIsOneTransition) {
  NamedUnit reactive("reactive"), deliberative("deliberative"), human("human", cas::SkillKind::kHuman);
  const std::array<cas::SkillUnit*, cas::kSkillUnits> units{&reactive, &deliberative, &human, nullptr};
  const std::array<bool, cas::kSkillUnits> all{true, true, true, false};
  LearnerConfig c = nav_learner_config();
  c.epsilon0 = 1.0;  // every fresh decision explores: a hold must not
  c.epsilon_min = 1.0;
  c.hold_max_rewards = 4;
  c.discount_per_decision = false;  // gamma per period (the next test: per decision)
  const double g = c.gamma;
  static QLearning l(c);
  const cas::SelectorState s0 = kNavStateSpace.decode(0);
  const cas::SelectorState s1 = kNavStateSpace.decode(1);
  const std::size_t i0 = kNavStateSpace.index(s0).index;
  const std::size_t i1 = kNavStateSpace.index(s1).index;

  const cas::UnitChoice first = l.select(s0, cas::ActionKind::kGoTo, units, all);
  ASSERT_LT(first.unit, 3U);
  const std::size_t a = l.action_of_unit(first.unit);
  const double max0 = std::max({l.q(i0, 0), l.q(i0, 1), l.q(i0, 2)});
  for (int k = 0; k < 3; ++k) {
    l.reward(s0, first.unit, 1.0, s0);
    const cas::UnitChoice again = l.select(s0, cas::ActionKind::kGoTo, units, all);
    EXPECT_EQ(again.unit, first.unit);
    EXPECT_EQ(again.reason, "hold");
  }
  EXPECT_EQ(l.counters().updates, 0U) << "nothing is learnt inside a stretch";
  EXPECT_TRUE(l.holding());
  EXPECT_EQ(l.counters().holds, 3U);
  // The fourth reward fills the hold: one update, the first of the pair (alpha 1).
  l.reward(s0, first.unit, 1.0, s0);
  EXPECT_EQ(l.counters().updates, 1U);
  EXPECT_FALSE(l.holding());
  const double stretch = 1.0 + g + g * g + g * g * g;
  const double g4 = g * g * g * g;
  EXPECT_NEAR(l.q(i0, a), stretch + g4 * max0, 1e-9);

  // A change of state closes the stretch at once, bootstrapping on the new state.
  const double q_before = l.q(i0, a);
  const double alpha = l.alpha(i0, a);
  const double max1 = std::max({l.q(i1, 0), l.q(i1, 1), l.q(i1, 2)});
  l.reward(s0, first.unit, 2.0, s1);
  EXPECT_EQ(l.counters().updates, 2U);
  EXPECT_NEAR(l.q(i0, a), (1.0 - alpha) * q_before + alpha * (2.0 + g * max1), 1e-9);

  // The episode's end closes an open stretch as terminal (no bootstrap).
  l.reward(s1, first.unit, 3.0, s1);
  l.reward(s1, first.unit, 3.0, s1);
  EXPECT_TRUE(l.holding());
  const std::size_t a1 = a;
  const double q1 = l.q(i1, a1);
  const double alpha1 = l.alpha(i1, a1);
  l.end_episode();
  EXPECT_FALSE(l.holding());
  EXPECT_EQ(l.counters().updates, 3U);
  EXPECT_NEAR(l.q(i1, a1), (1.0 - alpha1) * q1 + alpha1 * (3.0 + g * 3.0), 1e-9);

  // Another unit's reward in the same state (a switch the agent made) ends the stretch too.
  (void)l.select(s0, cas::ActionKind::kGoTo, units, all);
  l.reward(s0, 0, 1.0, s0);
  l.reward(s0, 1, 1.0, s0);
  EXPECT_EQ(l.counters().updates, 4U);
}

// discount_per_decision: a stretch's rewards are summed undiscounted and the
// next state's value is discounted once, whatever the stretch's length.
// A reactive unit bound to a learner that holds up to 10 rewards and
// discounts per decision, and two states (the learner is static: its tables
// are large).
struct PerDecisionHold {
  static LearnerConfig config() {
    LearnerConfig c = nav_learner_config();
    c.hold_max_rewards = 10;
    c.discount_per_decision = true;
    return c;
  }
  explicit PerDecisionHold(QLearning& learner) : l(learner) {
    l.bind_units({&reactive, nullptr, nullptr, nullptr});
    a = l.action_of_unit(0);
  }
  NamedUnit reactive{"reactive"};
  QLearning& l;
  const cas::SelectorState s0 = kNavStateSpace.decode(0);
  const cas::SelectorState s1 = kNavStateSpace.decode(1);
  const std::size_t i0 = kNavStateSpace.index(s0).index;
  const std::size_t i1 = kNavStateSpace.index(s1).index;
  std::size_t a{0};
};

TEST(Hold, PerDecisionDiscountSumsTheStretchAndDiscountsOnce) {
  const LearnerConfig c = PerDecisionHold::config();
  static QLearning learner(c);
  PerDecisionHold h(learner);
  QLearning& l = h.l;
  const auto& [s0, s1, i0, i1, a] = std::tie(h.s0, h.s1, h.i0, h.i1, h.a);
  const double max1 = std::max({l.q(i1, 0), l.q(i1, 1), l.q(i1, 2)});
  for (int k = 0; k < 4; ++k) l.reward(s0, 0, 2.0, s0);
  l.reward(s0, 0, 2.0, s1);  // five periods, then the state changes
  EXPECT_EQ(l.counters().updates, 1U);
  EXPECT_NEAR(l.q(i0, a), 10.0 + c.gamma * max1, 1e-9);
}

// end_episode's terminal reward (the cost-to-go form's unfinished route):
// it joins the open stretch, which closes as terminal; with no stretch open it
// is learnt as a terminal transition where the last reward left the run.
TEST(Hold, TheEpisodesEndRewardJoinsTheOpenStretch) {
  static QLearning learner(PerDecisionHold::config());
  PerDecisionHold h(learner);
  QLearning& l = h.l;
  const auto& [s0, s1, i0, i1, a] = std::tie(h.s0, h.s1, h.i0, h.i1, h.a);
  for (int k = 0; k < 3; ++k) l.reward(s0, 0, -1.0, s0);
  l.end_episode(-50.0);
  EXPECT_EQ(l.counters().updates, 1U);
  EXPECT_NEAR(l.q(i0, a), -53.0, 1e-9);  // first update of the pair: alpha 1, no bootstrap

  // The last reward closed its stretch (the state changed): the end is a
  // terminal transition of the state the run ended in, with the same unit.
  l.reward(s0, 0, -1.0, s1);
  EXPECT_FALSE(l.holding());
  EXPECT_EQ(l.counters().updates, 2U);
  l.end_episode(-40.0);
  EXPECT_EQ(l.counters().updates, 3U);
  EXPECT_NEAR(l.q(i1, a), -40.0, 1e-9);

  // Nothing after the end: a second end (no reward between) learns nothing.
  l.end_episode(-40.0);
  EXPECT_EQ(l.counters().updates, 3U);
  // A broken number is counted and the stretch closes as if it were 0.
  l.reward(s0, 0, -1.0, s0);
  const double q0 = l.q(i0, a);
  const double alpha0 = l.alpha(i0, a);
  const std::uint64_t bad = l.counters().bad_rewards;
  l.end_episode(std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(l.counters().bad_rewards, bad + 1U);
  EXPECT_NEAR(l.q(i0, a), (1.0 - alpha0) * q0 + alpha0 * -1.0, 1e-9);
  // Frozen: the end is not learnt.
  l.set_frozen(true);
  l.reward(s0, 0, -1.0, s0);
  const std::uint64_t updates = l.counters().updates;
  l.end_episode(-50.0);
  EXPECT_EQ(l.counters().updates, updates);
}

// Without holding, every reward is its own one-period transition (rule (4)).
TEST(Hold, OffLearnsEveryPeriod) {
  NamedUnit reactive("reactive");
  LearnerConfig c = nav_learner_config();
  c.hold_max_rewards = 0;
  static QLearning l(c);
  const cas::SelectorState s0 = kNavStateSpace.decode(0);
  l.bind_units({&reactive, nullptr, nullptr, nullptr});
  for (int k = 0; k < 3; ++k) l.reward(s0, 0, 1.0, s0);
  EXPECT_EQ(l.counters().updates, 3U);
  EXPECT_FALSE(l.holding());
}

}  // namespace
}  // namespace marca::agents::learning::test

namespace marca::agents::learning {
namespace {

// Pessimism: a value learnt from one sample does not displace a well-sampled
// action whose estimate is only a little lower; a large enough lead does.
TEST(Pessimism, ThinEvidenceDoesNotWinTheGreedyChoice) {
  LearnerConfig c;
  c.prior = nullptr;
  c.gamma = 0.0;  // Q = the sample mean of the rewards
  c.pessimism = 5.0;
  static QLearning l(c, kNavStateSpace, kNavActions);
  l.reset();
  const std::size_t s = 3;
  for (int k = 0; k < 100; ++k) l.learn_action(s, 1, 1.0, s);  // deliberative: 1.0, sampled a lot
  l.learn_action(s, 2, 2.0, s);                                 // reactive: 2.0, once
  EXPECT_GT(l.q(s, 2), l.q(s, 1));
  EXPECT_EQ(l.best_action(s), 1U);  // 2.0 - 5/sqrt(2) < 1.0 - 5/sqrt(101)
  EXPECT_NEAR(l.greedy_score(s, 2), 2.0 - 5.0 / std::sqrt(2.0), 1e-12);
  l.learn_action(s, 2, 9.0, s);  // a second, much better sample: the mean leads by far
  EXPECT_EQ(l.best_action(s), 2U);
  // Without pessimism the plain argmax takes the single sample at once.
  c.pessimism = 0.0;
  static QLearning plain(c, kNavStateSpace, kNavActions);
  plain.reset();
  for (int k = 0; k < 100; ++k) plain.learn_action(s, 1, 1.0, s);
  plain.learn_action(s, 2, 2.0, s);
  EXPECT_EQ(plain.best_action(s), 2U);
}

// Spread-aware pessimism: a lead from a few scattered returns is within their
// standard error and does not win; the same lead from steady returns does.
// The estimate starts at the prior spread and moves to the sample's.
TEST(Pessimism, ALeadWithinTheSpreadOfItsReturnsDoesNotWin) {
  LearnerConfig c;
  c.prior = nullptr;
  c.gamma = 0.0;  // targets = rewards
  c.omega = 1.0;  // alpha = 1 / (1 + n): Q = the sample mean
  c.spread_pessimism = 1.0;
  c.spread_prior_sd = 100.0;
  c.spread_prior_weight = 2.0;
  static QLearning l(c, kNavStateSpace, kNavActions);
  l.reset();
  const std::size_t s = 5;
  EXPECT_DOUBLE_EQ(l.target_sd(s, 0), 100.0);  // nothing seen: the prior spread
  for (int k = 0; k < 200; ++k) l.learn_action(s, 1, k % 2 == 0 ? 90.0 : 110.0, s);  // deliberative: 100 +- 10
  EXPECT_NEAR(l.target_sd(s, 1), std::sqrt((2.0 * 100.0 * 100.0 + 200.0 * 100.0) / 201.0), 1e-9);  // ~14
  // Human: four returns averaging about 160, scattered from -100 to 400.
  for (double r : {400.0, -100.0, 390.0, -50.0}) l.learn_action(s, 0, r, s);
  EXPECT_NEAR(l.q(s, 0), 160.0, 1e-9);
  EXPECT_NEAR(l.q(s, 1), 100.0, 1e-9);
  EXPECT_GT(l.target_sd(s, 0), 200.0);
  EXPECT_EQ(l.best_action(s), 1U);  // 160 - 220/sqrt(5) = 62 < 100 - 14/sqrt(201) = 99
  // Reactive: four steady returns of 160 win: 160 - 63/sqrt(5) = 132 (the
  // prior's weight keeps the spread at 63, not 0).
  for (int k = 0; k < 4; ++k) l.learn_action(s, 2, 160.0, s);
  EXPECT_LT(l.target_sd(s, 2), 100.0);
  EXPECT_EQ(l.best_action(s), 2U);
  // Off: the scattered lead wins at once.
  c.spread_pessimism = 0.0;
  static QLearning plain(c, kNavStateSpace, kNavActions);
  plain.reset();
  for (int k = 0; k < 200; ++k) plain.learn_action(s, 1, k % 2 == 0 ? 90.0 : 110.0, s);
  for (double r : {400.0, -100.0, 390.0, -50.0}) plain.learn_action(s, 0, r, s);
  EXPECT_EQ(plain.best_action(s), 0U);
  // A reset (and a load) starts the statistics afresh.
  l.reset();
  EXPECT_DOUBLE_EQ(l.target_sd(s, 1), 100.0);
}

// The spread is measured in the units of each learner's own greedy score:
// Double Q scores the sum of its two tables (twice the return), UCB1 the mean
// reward of one decision (no bootstrap, whatever gamma is).
TEST(Pessimism, EachLearnerMeasuresTheSpreadOfItsOwnScore) {
  LearnerConfig c;
  c.prior = nullptr;
  c.spread_pessimism = 1.0;
  c.spread_prior_weight = 0.0;  // the sample's own spread
  const std::size_t s = 5;
  const std::size_t rich = 6;
  const std::size_t poor = 7;
  // Sample sd of 200 rewards alternating 90 / 110: sqrt(200 * 100 / 199).
  const double sd = std::sqrt(200.0 * 100.0 / 199.0);
  c.gamma = 0.0;
  static DoubleQ dq(c, kNavStateSpace, kNavActions);
  dq.reset();
  for (int k = 0; k < 200; ++k) dq.learn_action(s, 1, k % 2 == 0 ? 90.0 : 110.0, s);
  EXPECT_NEAR(dq.target_sd(s, 1), 2.0 * sd, 1e-9);
  c.gamma = 0.9;
  static Ucb1 ucb(c, kNavStateSpace, kNavActions);
  ucb.reset();
  ucb.learn_action(rich, 0, 1000.0, rich);  // next states of very different value
  ucb.learn_action(poor, 0, 0.0, poor);
  for (int k = 0; k < 200; ++k) ucb.learn_action(s, 1, k % 2 == 0 ? 90.0 : 110.0, k % 2 == 0 ? rich : poor);
  EXPECT_NEAR(ucb.target_sd(s, 1), sd, 1e-9);
  // Q-learning bootstraps: the same stream scatters by the next states' values.
  static QLearning q(c, kNavStateSpace, kNavActions);
  q.reset();
  for (int k = 0; k < 50; ++k) q.learn_action(rich, 0, 100.0, rich);
  for (int k = 0; k < 200; ++k) q.learn_action(s, 1, k % 2 == 0 ? 90.0 : 110.0, k % 2 == 0 ? rich : poor);
  EXPECT_GT(q.target_sd(s, 1), 10.0 * sd);
}

}  // namespace
}  // namespace marca::agents::learning
