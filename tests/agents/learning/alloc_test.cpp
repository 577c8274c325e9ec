// Its own executable: replaces global operator new to prove that select() and
// reward() of every learner never allocate (they run in the control cycle).
#include <gtest/gtest.h>

#include "alloc_counter.hpp"  // replaces operator new/delete and malloc in this binary
#include "fixtures.hpp"
#include "marca/agents/learning/nav_reward.hpp"
#include "marca/agents/learning/slot.hpp"

namespace marca::agents::learning::test {
namespace {

TEST(LearningAlloc, SelectAndRewardNeverAllocate) {
  NamedUnit reactive("reactive"), deliberative("deliberative"),
      human("human", cas::SkillKind::kHuman);
  const std::array<cas::SkillUnit*, cas::kSkillUnits> units{&reactive, &deliberative, &human,
                                                            nullptr};
  static LearnerSlot slot;
  for (Algorithm alg :
       {Algorithm::kQLearning, Algorithm::kSarsa, Algorithm::kDoubleQ, Algorithm::kUcb}) {
    ASSERT_TRUE(slot.emplace(alg));
    cas::SmartSelector& sel = slot.selector();
    SplitMix64 rng(1);
    const std::uint64_t before = alloc_count::allocs();
    cas::SelectorState s = kNavStateSpace.decode(0);
    for (int k = 0; k < 100'000; ++k) {
      std::array<bool, cas::kSkillUnits> eligible{true, true, true, false};
      if ((k % 5) == 0) eligible[rng.below(3)] = false;
      const cas::UnitChoice c = sel.select(s, cas::ActionKind::kGoTo, units, eligible);
      cas::SelectorState next = kNavStateSpace.decode(rng.below(72));
      if ((k % 997) == 0) next.features[4] = 17;  // bad feature, counted
      NavRewardInputs in;
      in.action = static_cast<NavAction>(slot.learner().action_of_unit(c.unit) % 3);
      in.dt_s = 0.5;
      in.progress_m = rng.uniform() * 0.3;
      sel.reward(s, c.unit, nav_reward(in), next);
      s = next;
      if ((k % 100) == 0) slot.learner().end_episode();
    }
    const std::uint64_t after = alloc_count::allocs();
    EXPECT_EQ(after - before, 0U) << to_string(alg);
    EXPECT_GT(slot.learner().counters().updates, 90'000U);
    EXPECT_GT(slot.learner().counters().bad_states, 0U);
  }
}

}  // namespace
}  // namespace marca::agents::learning::test
