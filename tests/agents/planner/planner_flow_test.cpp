// The paper's Figure 8 flow over a real AclBus: Agenda -> Planner (asks the
// World Modeller) -> Plan Sequencer -> Navigational / Manipulation agents.
// Completion, replanning, the interactive route proposal, and the user's
// cancel during the second elementary action, after which nothing of the task
// is left in any agent.
#include <gtest/gtest.h>

#include "flow_fixture.hpp"

namespace marca::agents::flowtest {
namespace {

TEST_F(Flow, ThreeStepPlanRunsRequestAgreeDoneThroughEveryAgent) {
  ASSERT_NE(agenda->desire(task.root()), cas::kNoTerm);
  run(60);
  EXPECT_EQ(agenda->achieved, 1);
  EXPECT_EQ(agenda->failed, 0);
  EXPECT_GE(agenda->bridge().counters().received[static_cast<std::size_t>(Performative::kAgree)],
            1U);
  // The Planner learnt the unknown door from the World Modeller.
  EXPECT_EQ(planner->planner_counters().door_queries, 1U);
  EXPECT_EQ(planner->believed_door(places.door_hall), DoorState::kOpen);
  // (go-to "corridor") (open-door "door-meeting") (go-to "meeting room")
  const planner::Plan& p = planner->plan();
  ASSERT_EQ(p.count, 3);
  EXPECT_EQ(p.steps[0].kind, cas::ActionKind::kGoTo);
  EXPECT_EQ(p.steps[0].place, places.corridor);
  EXPECT_EQ(p.steps[1].kind, cas::ActionKind::kOpenDoor);
  EXPECT_EQ(p.steps[1].door, places.door_meeting);
  EXPECT_EQ(p.steps[2].place, places.meeting);
  EXPECT_TRUE(p.refined);
  EXPECT_GE(p.steps[0].path.count, 2);
  EXPECT_NEAR(p.steps[0].path.points[p.steps[0].path.count - 1].x_m, 5.0, 1e-9);
  // Navigation did both legs, the person opened the door.
  EXPECT_EQ(drive.starts, 2);
  ASSERT_EQ(person.count, 1U);
  EXPECT_EQ(person.prompts[0].kind, hal::hmi::PromptKind::kOpenDoor);
  EXPECT_EQ(person.prompts[0].param, places.door_meeting);
  EXPECT_EQ(seq->sequencer_counters().steps_done, 3U);
  EXPECT_EQ(seq->sequencer_counters().plans_done, 1U);
  EXPECT_EQ(sent(*seq, Performative::kInform), 1U);  // (done (execute-plan ...))
  expect_nothing_left();
}

// The plan's grid legs are handed over (PlanSink) before the Plan Sequencer is
// asked to execute the plan, so no step can start before its leg is there.
struct RecordingSink final : planner::PlanSink {
  const PlannerAgent* planner{nullptr};
  bool accept{true};
  int calls{0};
  std::size_t steps{0};
  std::size_t legs_with_points{0};
  std::uint32_t requests_sent_before{0};
  bool on_plan(const planner::Plan& p) noexcept override {
    ++calls;
    steps = p.count;
    legs_with_points = 0;
    for (std::size_t k = 0; k < p.count; ++k) {
      if (p.steps[k].kind == cas::ActionKind::kGoTo && p.steps[k].path.count > 0)
        ++legs_with_points;
    }
    requests_sent_before =
        planner->bridge().counters().sent[static_cast<std::size_t>(Performative::kRequest)];
    return accept;
  }
};

TEST_F(Flow, ThePlansLegsAreHandedOverBeforeTheSequencerIsAsked) {
  RecordingSink sink;
  sink.planner = planner.get();
  planner->set_plan_sink(&sink);
  ASSERT_NE(agenda->desire(task.root()), cas::kNoTerm);
  run(60);
  EXPECT_EQ(agenda->achieved, 1);
  ASSERT_EQ(sink.calls, 1);
  EXPECT_EQ(sink.steps, 3U);
  EXPECT_EQ(sink.legs_with_points, 2U);  // both go-to steps carry their grid leg
  // Nothing was requested of anyone when the legs went out; afterwards the
  // execute-plan request was.
  EXPECT_EQ(sink.requests_sent_before, 0U);
  EXPECT_GE(planner->bridge().counters().sent[static_cast<std::size_t>(Performative::kRequest)],
            1U);
  EXPECT_EQ(seq->sequencer_counters().steps_done, 3U);
}

TEST_F(Flow, APlanWhoseLegsCannotBeHandedOverIsNeverSent) {
  RecordingSink sink;
  sink.planner = planner.get();
  sink.accept = false;
  planner->set_plan_sink(&sink);
  ASSERT_NE(agenda->desire(task.root()), cas::kNoTerm);
  run(60);
  EXPECT_GE(sink.calls, 1);
  EXPECT_EQ(agenda->achieved, 0);
  EXPECT_EQ(agenda->failed, 1);
  EXPECT_EQ(agenda->last_failure, "the plan's grid legs could not be handed on");
  EXPECT_EQ(planner->bridge().counters().sent[static_cast<std::size_t>(Performative::kRequest)],
            0U);
  EXPECT_EQ(seq->sequencer_counters().steps_done, 0U);
  EXPECT_EQ(drive.starts, 0);
}

TEST_F(Flow, CancelDuringTheSecondElementaryActionChainsAndForgetsEverything) {
  person.answer_with = false;  // the person has not opened the door yet
  ASSERT_NE(agenda->desire(task.root()), cas::kNoTerm);
  run(40);
  ASSERT_EQ(seq->step_index(), 1U);
  ASSERT_NE(manip->active_action(), cas::kNoTerm);
  ASSERT_EQ(planner->stage(), planner::PlannerStage::kExecuting);
  ASSERT_TRUE(agenda->drop_desire(task_ref()));  // the user says stop
  run(20);
  EXPECT_EQ(sent(*agenda, Performative::kCancel), 1U);
  EXPECT_EQ(sent(*planner, Performative::kCancel), 1U);
  EXPECT_EQ(sent(*seq, Performative::kCancel), 1U);
  EXPECT_EQ(person.withdrawn, 1);  // the prompt is taken back from the person
  for (cas::CasAgent* a :
       std::initializer_list<cas::CasAgent*>{planner.get(), seq.get(), manip.get()}) {
    EXPECT_EQ(sent(*a, Performative::kFailure), 0U) << int{a->id()};
  }
  EXPECT_EQ(agenda->achieved + agenda->failed, 0);
  expect_nothing_left();
}

TEST_F(Flow, NavigationFailureIsReplannedAndThenSucceeds) {
  drive.outcomes = {SkillStatus::kFailed, SkillStatus::kDone, SkillStatus::kDone,
                    SkillStatus::kDone};
  ASSERT_NE(agenda->desire(task.root()), cas::kNoTerm);
  run(90);
  EXPECT_EQ(planner->planner_counters().replans, 1U);
  EXPECT_EQ(planner->planner_counters().plans_made, 2U);
  EXPECT_EQ(seq->sequencer_counters().plans_failed, 1U);
  EXPECT_EQ(agenda->achieved, 1);
  expect_nothing_left();
}

TEST_F(Flow, RefusalsExhaustTheReplansAndTheAgendaGetsAFailure) {
  nav->feasible_now = false;
  ASSERT_NE(agenda->desire(task.root()), cas::kNoTerm);
  // The first refusal carries the reason. The CAS refuser keeps B_j B_i ¬I_j
  // Done(a), so the identical step of a replan is not refused a second time but
  // left unanswered until the Sequencer's reply-by (2 s) expires: a failure too.
  run(1000);
  EXPECT_EQ(planner->planner_counters().replans, 2U);
  EXPECT_EQ(planner->planner_counters().plans_made, 3U);
  EXPECT_EQ(agenda->failed, 1);
  EXPECT_FALSE(agenda->last_failure.empty());
  EXPECT_EQ(drive.starts, 0);
  EXPECT_EQ(planner->stage(), planner::PlannerStage::kIdle);
  for (cas::CasAgent* a :
       std::initializer_list<cas::CasAgent*>{planner.get(), seq.get(), manip.get()}) {
    EXPECT_EQ(task_facts(*a), 0U) << int{a->id()};
    EXPECT_EQ(a->subgoal_count(), 0U);
  }
}

TEST_F(Flow, UnknownGoalFailsWithTheReason) {
  task = plan_go_to("the moon");
  ASSERT_NE(agenda->desire(task.root()), cas::kNoTerm);
  run(20);
  EXPECT_EQ(agenda->failed, 1);
  EXPECT_EQ(agenda->last_failure, "goal is not a place of the world model");
}

TEST_F(Flow, GoalInsideAnObstacleFailsWithTheGridReason) {
  // Fill a block of cells around the meeting room's pose (5, 5).
  for (std::uint32_t row = 45; row < 56; ++row) {
    for (std::uint32_t col = 45; col < 56; ++col) cells[std::size_t{row} * 80 + col] = 100;
  }
  ASSERT_EQ(planner->configure_grid(), planner::GridStatus::kOk);
  ASSERT_NE(agenda->desire(task.root()), cas::kNoTerm);
  run(40);
  EXPECT_EQ(agenda->failed, 1);
  EXPECT_EQ(agenda->last_failure.rfind("goal closer than the chair's half width to an obstacle", 0),
            0U)
      << agenda->last_failure;
  EXPECT_EQ(planner->planner_counters().grid_failures, 1U);
  EXPECT_EQ(drive.starts, 0);
}

TEST_F(Flow, CancelWhileThePlannerStillWaitsForTheWorldModellerLeavesNothing) {
  ASSERT_NE(agenda->desire(task.root()), cas::kNoTerm);
  // Agenda and Planner only: the World Modeller has not answered yet.
  for (int r = 0; r < 3; ++r) {
    agenda->step(now);
    planner->step(now);
    now += 10;
  }
  ASSERT_EQ(planner->stage(), planner::PlannerStage::kLocate);
  ASSERT_TRUE(agenda->drop_desire(task_ref()));
  run(30);
  EXPECT_EQ(planner->planner_counters().plans_made, 0U);
  EXPECT_EQ(sent(*planner, Performative::kRequest), 0U);
  expect_nothing_left();
  // The late answer was forgotten: a new task asks again.
  ASSERT_NE(agenda->desire(task.root()), cas::kNoTerm);
  run(60);
  EXPECT_EQ(agenda->achieved, 1);
  expect_nothing_left();
}

class TwoRoutes : public Flow {
 protected:
  TwoRoutes() : Flow(true) {}
};

TEST_F(TwoRoutes, CloseRoutesAreProposedAndANoTakesTheOther) {
  person.answer = hal::hmi::ReplyKind::kRefused;
  ASSERT_NE(agenda->desire(task.root()), cas::kNoTerm);
  run(60);
  EXPECT_EQ(planner->planner_counters().proposals, 1U);
  EXPECT_EQ(planner->planner_counters().proposals_declined, 1U);
  ASSERT_GE(person.count, 1U);
  EXPECT_EQ(person.prompts[0].kind, hal::hmi::PromptKind::kConfirmRoute);
  EXPECT_EQ(person.prompts[0].param, places.meeting);
  ASSERT_EQ(planner->plan().route.count, 3);
  EXPECT_EQ(planner->plan().route.places[1], places.corridor2);
  EXPECT_EQ(agenda->achieved, 1);
  expect_nothing_left();
}

TEST_F(TwoRoutes, AYesKeepsTheBestRoute) {
  person.answer = hal::hmi::ReplyKind::kAck;
  ASSERT_NE(agenda->desire(task.root()), cas::kNoTerm);
  run(60);
  EXPECT_EQ(planner->planner_counters().proposals, 1U);
  EXPECT_EQ(planner->planner_counters().proposals_declined, 0U);
  EXPECT_EQ(planner->plan().route.places[1], places.corridor);
  EXPECT_EQ(agenda->achieved, 1);
  expect_nothing_left();
}

TEST_F(TwoRoutes, CancelWhileThePersonIsAskedWithdrawsTheProposal) {
  person.answer_with = false;
  ASSERT_NE(agenda->desire(task.root()), cas::kNoTerm);
  run(30);
  ASSERT_EQ(planner->stage(), planner::PlannerStage::kConfirm);
  ASSERT_NE(manip->active_action(), cas::kNoTerm);
  ASSERT_TRUE(agenda->drop_desire(task_ref()));
  run(20);
  EXPECT_EQ(person.withdrawn, 1);
  EXPECT_EQ(sent(*planner, Performative::kCancel), 1U);  // to the Manipulation Agent
  expect_nothing_left();
}

}  // namespace
}  // namespace marca::agents::flowtest

namespace marca::agents::flowtest {
namespace {

// The map knows nothing between the corridor and the meeting room (a band of
// unknown cells right across, SLAM's -1): the only route crosses unmapped
// space, so the person is asked before the chair goes there.
struct ThroughUnknown : Flow {
  void SetUp() override {
    Flow::SetUp();
    for (std::uint32_t row = 28; row < 34; ++row) {
      for (std::uint32_t col = 0; col < 80; ++col)
        cells[std::size_t{row} * 80 + col] = world::GridView::kUnknown;
    }
    ASSERT_EQ(planner->configure_grid(), planner::GridStatus::kOk);
  }
};

TEST_F(ThroughUnknown, TheOnlyRouteThroughUnmappedSpaceIsTakenOnlyWhenThePersonSaysYes) {
  person.answer = hal::hmi::ReplyKind::kDone;  // yes to the route, and the critical door opened
  ASSERT_NE(agenda->desire(task.root()), cas::kNoTerm);
  run(80);
  EXPECT_EQ(planner->planner_counters().unknown_asks, 1U) << planner->last_failure();
  EXPECT_EQ(to_string(planner->stage()), "idle") << agenda->last_failure;
  ASSERT_GE(person.count, 1U);
  EXPECT_EQ(person.prompts[0].kind, hal::hmi::PromptKind::kConfirmRoute);
  EXPECT_EQ(agenda->achieved, 1);
  EXPECT_GE(drive.starts, 1);
  expect_nothing_left();
}

TEST_F(ThroughUnknown, ANoFailsTheTaskWithTheReasonAndNothingMoves) {
  person.answer = hal::hmi::ReplyKind::kRefused;
  ASSERT_NE(agenda->desire(task.root()), cas::kNoTerm);
  run(80);
  EXPECT_EQ(planner->planner_counters().unknown_asks, 1U);
  EXPECT_EQ(planner->planner_counters().unknown_declined, 1U);
  EXPECT_EQ(agenda->failed, 1);
  EXPECT_EQ(agenda->last_failure,
            "the only route crosses unmapped space and the person declined it");
  EXPECT_EQ(drive.starts, 0);
  EXPECT_EQ(planner->stage(), planner::PlannerStage::kIdle);
  EXPECT_EQ(planner->subgoal_count(), 0U);
  EXPECT_EQ(seq->plan(), cas::kNoTerm);
}

}  // namespace
}  // namespace marca::agents::flowtest
