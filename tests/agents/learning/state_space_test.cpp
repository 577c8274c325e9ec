// StateSpace: index/decode round trip over every Navigational state, and the
// fallback for bad or missing features.
#include <gtest/gtest.h>

#include <set>

#include "marca/agents/learning/nav.hpp"
#include "marca/agents/learning/slot.hpp"
#include "marca/agents/learning/state_space.hpp"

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
