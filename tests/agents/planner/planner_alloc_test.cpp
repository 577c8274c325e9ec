// Zero heap allocations once the agents are built: hundreds of whole tasks
// through Planner (routes, door queries, A* refinement), Plan Sequencer and
// Manipulation Agent, including failures that replan.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"  // replaces operator new/delete and malloc in this binary

#include <cstdint>

#include "flow_fixture.hpp"

namespace marca::agents::flowtest {
namespace {

class PlannerAlloc : public Flow {};

TEST_F(PlannerAlloc, HundredsOfTasksWithReplansAllocateNothing) {
  run(2);
  const std::uint64_t allocs_before = alloc_count::allocs();
  int tasks = 0;
  for (int k = 0; k < 100; ++k) {
    // Every fourth task the first drive fails once: a replan.
    drive.starts = 0;
    drive.outcomes = {k % 4 == 0 ? SkillStatus::kFailed : SkillStatus::kDone, SkillStatus::kDone,
                           SkillStatus::kDone, SkillStatus::kDone};
    if (agenda->desire(task.root()) == cas::kNoTerm) break;
    run(90);
    tasks = agenda->achieved;
  }
  EXPECT_EQ(alloc_count::allocs() - allocs_before, 0u);
  EXPECT_EQ(tasks, 100);
  EXPECT_EQ(planner->planner_counters().replans, 25U);
  EXPECT_GE(planner->grid().counters().searches, 200U);
}

}  // namespace
}  // namespace marca::agents::flowtest
