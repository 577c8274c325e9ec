// Zero heap allocations while the Plan Sequencer and the Manipulation Agent
// step through thousands of cycles: whole plans, alerts, clears and resumes.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"  // replaces operator new/delete and malloc in this binary

#include <cstdint>
#include <memory>

#include "sequencer_fixture.hpp"

namespace marca::agents::flowtest {
namespace {

TEST(PlanSequencerAlloc, ThousandsOfCyclesOfPlansAlertsAndResumesAllocateNothing) {
  auto rig = std::make_unique<SeqRig>();
  rig->run(5);  // first steps may warm up gtest internals; not counted
  const std::uint64_t allocs_before = alloc_count::allocs();
  int done = 0;
  for (int k = 0; k < 200; ++k) {
    if (rig->planner->desire(rig->plan.root()) == cas::kNoTerm) break;
    rig->run(20);
    if (k % 10 == 5) {
      (void)rig->send_raw(rig->ids.sentry, acl::Performative::kInform, "alert", "collision");
      rig->run(5);
      (void)rig->send_raw(rig->ids.sentry, acl::Performative::kInform, "alert-cleared", "collision");
      (void)rig->send_raw(rig->ids.user, acl::Performative::kRequest, "resume");
      rig->run(5);
      acl::AclMessage m;
      for (int i = 0; i < 4 && rig->bus->receive(rig->ids.user, m); ++i) {
      }
    }
    done = rig->planner->achieved;
  }
  EXPECT_EQ(alloc_count::allocs() - allocs_before, 0u);
  EXPECT_EQ(done, 200);
  EXPECT_GE(rig->manip->counters().skill_done, 200U);
  EXPECT_GE(rig->seq->counters().steps, 4000U);
}

}  // namespace
}  // namespace marca::agents::flowtest
