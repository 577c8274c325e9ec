// A learner as the Smart Selector of a real CasAgent (the CAS test harness:
// real bus, fake clock, fake units named like the Navigational ones): chosen
// at the start and at every reselect period, rewarded for the unit that ran.
#include <gtest/gtest.h>

#include "harness.hpp"
#include "marca/agents/learning/slot.hpp"

namespace marca::agents::learning::test {
namespace {

using cas::ActionKind;
using cas::SkillKind;
using cas::SkillStatus;
using cas::TermSlot;
using cas::test::go_to;
using cas::test::pose;
using cas::test::TestAgent;
using cas::test::World;

struct CasNav : ::testing::Test {
  World w;
  TestAgent& seq = w.add("sequencer");
  TestAgent& nav = w.add("nav");
  // NavigationalAgent's registration order; the learner maps them by name.
  cas::test::FakeUnit reactive{"reactive", SkillKind::kRobotic, {ActionKind::kGoTo}};
  cas::test::FakeUnit deliberative{"deliberative", SkillKind::kRobotic, {ActionKind::kGoTo}};
  cas::test::FakeUnit human{"human", SkillKind::kHuman, {ActionKind::kGoTo}};
  LearnerSlot slot;
  TermSlot place = go_to("Ana's office");

  void SetUp() override {
    ASSERT_TRUE(nav.add_skill_unit(reactive));
    ASSERT_TRUE(nav.add_skill_unit(deliberative));
    ASSERT_TRUE(nav.add_skill_unit(human));
    ASSERT_TRUE(nav.add_capability("go-to"));
    ASSERT_TRUE(nav.believe(pose("Ana's office", 4.0, 2.0, 1.57).root()));
    ASSERT_TRUE(seq.believe_capable(nav.id(), "go-to"));
    nav.state = kNavStateSpace.decode(0);
    nav.set_reselect_period_ms(100);
  }
  cas::SkillUnit* unit_for(NavAction a) {
    switch (a) {
      case NavAction::kHuman:
        return &human;
      case NavAction::kDeliberative:
        return &deliberative;
      case NavAction::kReactive:
        return &reactive;
    }
    return nullptr;
  }
};

TEST_F(CasNav, FrozenLearnerWithThePriorDrivesLikeTheIntuitiveRule) {
  LearnerConfig c = nav_learner_config();
  c.frozen = true;
  ASSERT_TRUE(slot.emplace(Algorithm::kQLearning, c));
  nav.set_selector(slot.selector());
  ASSERT_NE(seq.desire(place.root()), cas::kNoTerm);
  w.run(4);
  // O = LM = CO = 0: deliberative.
  ASSERT_EQ(deliberative.starts, 1);
  EXPECT_EQ(nav.selector_log().latest().reason, "exploit");
  // A critical obstacle: the reselection hands over to the person.
  cas::SelectorState s = kNavStateSpace.decode(0);
  s.features[cas::kFeatureCriticalObstacle] = 1;
  nav.state = s;
  w.run(12);
  EXPECT_EQ(human.starts, 1);
  EXPECT_EQ(nav.active_unit(), &human);
  EXPECT_EQ(slot.learner().counters().frozen_rewards, slot.learner().counters().decisions - 1U);
  EXPECT_EQ(slot.learner().counters().updates, 0U);
}

TEST_F(CasNav, ReselectionRewardsTheUnitThatRan) {
  LearnerConfig c = nav_learner_config();
  c.epsilon0 = 0.0;
  c.epsilon_min = 0.0;
  c.hold_max_rewards = 0;  // one transition per reselection period
  ASSERT_TRUE(slot.emplace(Algorithm::kQLearning, c));
  nav.set_selector(slot.selector());
  ASSERT_NE(seq.desire(place.root()), cas::kNoTerm);
  w.run(40);  // 400 ms: the first choice and a few reselections
  const TabularLearner& l = slot.learner();
  ASSERT_GE(l.counters().decisions, 3U);
  // Every reward of a reselection period went to the unit that was running
  // (deliberative, greedy on the prior), in state 0.
  const std::size_t d = static_cast<std::size_t>(NavAction::kDeliberative);
  EXPECT_EQ(l.visits(0, d), l.counters().updates);
  EXPECT_GT(l.counters().updates, 0U);
  EXPECT_EQ(l.counters().bad_units, 0U);
  // TestAgent's step reward is 0: Q(0, deliberative) decays from the prior
  // toward gamma * itself.
  EXPECT_LT(l.q(0, d), kNavPriorQ);
  deliberative.outcome = SkillStatus::kDone;
  const std::uint64_t before = l.counters().updates;
  w.run(4);
  EXPECT_EQ(seq.achieved, 1);
  // skill_reward(done), perhaps after one more reselection period's reward.
  EXPECT_GE(l.counters().updates, before + 1U);
  EXPECT_LE(l.counters().updates, before + 2U);
  EXPECT_EQ(l.visits(0, d), l.counters().updates);
}

TEST_F(CasNav, ExploringLearnerOnlyStartsUnitsOfTheAgent) {
  LearnerConfig c = nav_learner_config();
  c.epsilon0 = 1.0;
  c.epsilon_min = 1.0;
  c.hold_max_rewards = 0;  // a fresh (random) choice every period, not a held one
  ASSERT_TRUE(slot.emplace(Algorithm::kSarsa, c));
  nav.set_selector(slot.selector());
  ASSERT_NE(seq.desire(place.root()), cas::kNoTerm);
  w.run(300);  // 3 s: about 30 reselections, switching at random
  const int starts = reactive.starts + deliberative.starts + human.starts;
  EXPECT_EQ(static_cast<std::uint32_t>(starts), nav.counters().skill_started);
  EXPECT_GT(nav.counters().unit_switches, 5U);
  EXPECT_EQ(slot.learner().counters().explorations, slot.learner().counters().decisions);
  // The unit running is the one the learner's last choice maps to.
  const cas::SelectorLogEntry& last = nav.selector_log().latest();
  ASSERT_LT(last.unit, 3U);
  EXPECT_EQ(nav.active_unit(),
            unit_for(static_cast<NavAction>(slot.learner().action_of_unit(last.unit))));
}

}  // namespace
}  // namespace marca::agents::learning::test
