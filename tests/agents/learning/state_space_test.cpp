// StateSpace: index/decode round trip over every Navigational state, and the
// fallback for bad or missing features.
#include "marca/agents/learning/state_space.hpp"

#include <gtest/gtest.h>

#include <set>

#include "marca/agents/learning/nav.hpp"
#include "marca/agents/learning/slot.hpp"

namespace marca::agents::learning {
namespace {

TEST(StateSpace, NavigationalHas72States) {
  EXPECT_TRUE(kNavStateSpace.valid());
  EXPECT_EQ(kNavStateSpace.size(), 72U);
  EXPECT_EQ(kNavStateSpace.features(), 5U);
}

TEST(StateSpace, RoundTripOverEveryState) {
  std::set<std::size_t> seen;
  for (std::size_t i = 0; i < kNavStateSpace.size(); ++i) {
    const cas::SelectorState s = kNavStateSpace.decode(i);
    ASSERT_EQ(s.count, 5U);
    for (std::size_t f = 0; f < 5; ++f) ASSERT_LT(s.features[f], kNavStateSpace.cardinality(f));
    const StateIndex back = kNavStateSpace.index(s);
    EXPECT_EQ(back.index, i);
    EXPECT_EQ(back.bad_features, 0U);
    seen.insert(back.index);
  }
  EXPECT_EQ(seen.size(), 72U);
}

TEST(StateSpace, MixedRadixFeatureZeroMostSignificant) {
  cas::SelectorState s{};
  s.count = 5;
  s.features = {1, 0, 1, 2, 1};  // O, LM, CO, RE, HE
  EXPECT_EQ(kNavStateSpace.index(s).index, (((1U * 2 + 0) * 2 + 1) * 3 + 2) * 3 + 1);
}

TEST(StateSpace, BadFeaturesTakeTheCautiousFallback) {
  // Every single-feature corruption of every state: in range, counted, and
  // the bad feature reads as its fallback (obstacles present, energies low).
  for (std::size_t i = 0; i < kNavStateSpace.size(); ++i) {
    for (std::size_t f = 0; f < 5; ++f) {
      for (std::uint8_t bad : {std::uint8_t{3}, std::uint8_t{7}, std::uint8_t{255}}) {
        cas::SelectorState s = kNavStateSpace.decode(i);
        s.features[f] = bad;
        const StateIndex idx = kNavStateSpace.index(s);
        ASSERT_LT(idx.index, 72U);
        if (bad < kNavStateSpace.cardinality(f)) {
          EXPECT_EQ(idx.bad_features, 0U);
          continue;
        }
        EXPECT_EQ(idx.bad_features, 1U);
        cas::SelectorState want = kNavStateSpace.decode(i);
        want.features[f] = kNavStateSpace.fallback(f);
        EXPECT_EQ(idx.index, kNavStateSpace.index(want).index);
      }
    }
  }
  EXPECT_EQ(kNavStateSpace.fallback(0), 1U);
  EXPECT_EQ(kNavStateSpace.fallback(2), 1U);
  EXPECT_EQ(kNavStateSpace.fallback(3), 0U);
}

TEST(StateSpace, MissingFeaturesAreBadToo) {
  cas::SelectorState s{};  // count 0: nothing known
  const StateIndex idx = kNavStateSpace.index(s);
  EXPECT_EQ(idx.bad_features, 5U);
  const cas::SelectorState d = kNavStateSpace.decode(idx.index);
  EXPECT_EQ(d.features[0], 1U);
  EXPECT_EQ(d.features[1], 1U);
  EXPECT_EQ(d.features[2], 1U);
  EXPECT_EQ(d.features[3], 0U);
  EXPECT_EQ(d.features[4], 0U);
}

TEST(StateSpace, InvalidDefinitionsHaveNoStates) {
  constexpr StateSpace zero{{2, 0, 3}};
  EXPECT_FALSE(zero.valid());
  constexpr StateSpace huge{{16, 16, 2}};  // 512 > kMaxStates
  EXPECT_FALSE(huge.valid());
  constexpr StateSpace nine{{2, 2, 2, 2, 2, 2, 2, 2, 2}};  // more features than a SelectorState has
  EXPECT_FALSE(nine.valid());
  EXPECT_EQ(zero.index(cas::SelectorState{}).index, 0U);
  EXPECT_EQ(zero.decode(5).count, 0U);
  // A decode past the end gives the last state, never garbage.
  EXPECT_EQ(kNavStateSpace.index(kNavStateSpace.decode(1000)).index, 71U);
  // A learner built on one directly chooses and learns nothing.
  static QLearning none(nav_learner_config(), huge);
  EXPECT_EQ(none.choose_action(0, {true, true, true, false}), TabularLearner::kNoAction);
  EXPECT_EQ(none.last_reason(), "no eligible unit");
  none.learn_action(0, 0, 1.0, 0);
  EXPECT_EQ(none.counters().updates, 0U);
  static LearnerSlot slot;
  EXPECT_FALSE(slot.emplace(Algorithm::kSarsa, nav_learner_config(), huge));
  EXPECT_EQ(slot.algorithm(), Algorithm::kQLearning);
}

TEST(LearnerSlot, HoldsEachAlgorithmByName) {
  static LearnerSlot slot;
  EXPECT_EQ(slot.algorithm(), Algorithm::kQLearning);
  for (const char* n : {"q-learning", "sarsa", "double-q", "ucb"}) {
    ASSERT_TRUE(slot.emplace(std::string_view{n}));
    EXPECT_EQ(to_string(slot.algorithm()), n);
    EXPECT_EQ(slot.learner().states(), 72U);
  }
  EXPECT_FALSE(slot.emplace(std::string_view{"td-lambda"}));
  EXPECT_EQ(slot.algorithm(), Algorithm::kUcb);
}

}  // namespace
}  // namespace marca::agents::learning
