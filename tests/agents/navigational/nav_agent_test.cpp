// NavigationalAgent over a real AclBus: a plain sequencer asks (go-to "desk"),
// the Smart Selector picks the unit from the factors, the chair is simulated
// by integrating the command, and Done or failure comes back through the CAS.
#include <gtest/gtest.h>

#include <span>
#include <string>

#include "marca/acl/bus.hpp"
#include "marca/acl/codec.hpp"
#include "marca/agents/learning/nav_reward.hpp"
#include "marca/agents/navigational/nav_agent.hpp"
#include "world.hpp"

namespace marca::agents::navigational {
namespace {

using Bus = acl::AclBus<8, 1, 8, 64>;
using testing::add_rect;
using testing::cast;
using testing::Wall;
constexpr std::int64_t kUtc = 1'800'000'000'000;

struct Rig {
  explicit Rig(const FactorConfig& fc = {}, const NavConfig& nc = {}) : nav{port, nav_id, world_id, nc} {
    nav.configure_factors(fc);
    EXPECT_TRUE(nav.add_place("desk", 7));
    acl::ContentTerm desk;
    acl::TermWriter w(desk);
    (void)cas::write_pose(w, "desk", goal.x_m, goal.y_m, 0.0);
    EXPECT_EQ(w.finish(), acl::TermStatus::kOk);
    EXPECT_TRUE(nav.believe(desk.root()));
  }
  Bus bus;
  acl::AgentId nav_id{*bus.add_agent("navigational", 0)};
  acl::AgentId seq_id{*bus.add_agent("plan-sequencer", 0)};
  acl::AgentId world_id{*bus.add_agent("world-modeller", 0)};
  cas::BusPort<Bus> port{bus};
  NavigationalAgent nav;
  Point2 goal{4.0, 0.0};
  Pose2 pose{};
  std::vector<Wall> walls;
  std::int64_t t_ms{0};
  std::uint32_t seq{1};
  hal::JoystickState joystick{};

  void request_go_to() {
    acl::AclMessage m;
    m.performative = acl::Performative::kRequest;
    m.sender = seq_id;
    (void)m.receivers.add(nav_id);
    (void)m.reply_with.assign("r-seq-1");
    (void)m.conversation_id.assign("c-seq-1");
    (void)m.language.assign(cas::kLanguage);
    (void)m.ontology.assign(cas::kOntology);
    acl::TermWriter w(m.content);
    (void)cas::write_go_to(w, "desk");
    ASSERT_EQ(w.finish(), acl::TermStatus::kOk);
    ASSERT_TRUE(bus.send(m).ok());
  }

  NavTwist cycle(bool move = true) {
    hal::SensorSnapshot s = agents::testing::healthy_snapshot(cast(pose, walls, seq++));
    s.joystick = joystick;
    t_ms += 50;
    const NavTwist tw = nav.cycle(s, pose, 0, kUtc + t_ms);
    if (move) testing::integrate(pose, tw.v_mps, tw.omega_rad_s, 0.05);
    return tw;
  }

  // Messages to the sequencer, printed.
  std::vector<std::string> to_sequencer() {
    std::vector<std::string> out;
    acl::AclMessage m;
    while (bus.receive(seq_id, m)) out.push_back(acl::to_string(m, bus.directory()));
    return out;
  }
};

bool contains(const std::vector<std::string>& v, std::string_view what) {
  for (const auto& s : v) {
    if (s.find(what) != std::string::npos) return true;
  }
  return false;
}

TEST(NavAgent, ClearWayIsDeliberativeAndReportsDone) {
  Rig r;
  r.request_go_to();
  (void)r.cycle();
  ASSERT_NE(r.nav.active_unit(), nullptr);
  EXPECT_EQ(r.nav.active_unit()->name(), "deliberative");
  EXPECT_EQ(r.nav.selector_log().latest().reason, "clear way: deliberative");
  std::vector<std::string> msgs = r.to_sequencer();
  EXPECT_TRUE(contains(msgs, "(agree")) << (msgs.empty() ? "" : msgs[0]);
  for (int k = 0; k < 1000 && r.nav.active_action() != cas::kNoTerm; ++k) (void)r.cycle();
  EXPECT_EQ(r.nav.active_action(), cas::kNoTerm);
  EXPECT_LT(std::hypot(r.pose.x_m - r.goal.x_m, r.pose.y_m - r.goal.y_m), 0.2);
  msgs = r.to_sequencer();
  EXPECT_TRUE(contains(msgs, "(inform")) ;
  EXPECT_TRUE(contains(msgs, "(done (go-to \"desk\"))")) << (msgs.empty() ? "" : msgs[0]);
  EXPECT_TRUE(contains(msgs, ":in-reply-to r-seq-1"));
  EXPECT_EQ(r.cycle().v_mps, 0.0);  // nothing to do: stand still
}

// NavConfig::learner_reward: the cost-to-go form gives the selector every
// term but progress; the agent's total_reward() (the experiment's measure)
// stays the full reward. Driving the 4 m to the desk, the two differ by the
// progress paid: 20 per metre of the route.
TEST(NavAgent, TheCostToGoFormGivesTheSelectorEverythingButProgress) {
  for (const auto form : {learning::NavLearnerReward::kFull, learning::NavLearnerReward::kCostToGo}) {
    NavConfig nc;
    nc.learner_reward = form;
    Rig r({}, nc);
    r.request_go_to();
    for (int k = 0; k < 1000 && (k == 0 || r.nav.active_action() != cas::kNoTerm); ++k) (void)r.cycle();
    ASSERT_EQ(r.nav.active_action(), cas::kNoTerm);
    ASSERT_LT(std::hypot(r.pose.x_m - r.goal.x_m, r.pose.y_m - r.goal.y_m), 0.2);
    if (form == learning::NavLearnerReward::kFull) {
      EXPECT_DOUBLE_EQ(r.nav.learner_reward_sum(), r.nav.total_reward());
    } else {
      EXPECT_NEAR(r.nav.total_reward() - r.nav.learner_reward_sum(), learning::kRewardPerProgressM * 4.0,
                  learning::kRewardPerProgressM * 0.2);
      EXPECT_LT(r.nav.learner_reward_sum(), learning::kRewardArrival);  // the costs of the drive, then the arrival
    }
  }
}

TEST(NavAgent, ObstacleAheadIsReactiveThenDeliberativeAroundIt) {
  // The point here is the reselection. Around this box the units take about
  // 10 s since the reactive carrot is the far lookahead (63 s before, when a
  // near carrot swung aside and VFH+ and the turn took turns facing the box,
  // 88 s before the narrow-passage fallback). The stall time is off all the
  // same, as the test is of the reselection (StalledStepFails... below).
  NavConfig nc;
  nc.stall_fail_ms = 0;
  Rig r{FactorConfig{}, nc};
  add_rect(r.walls, 1.3, -0.3, 1.6, 0.3);  // a box 1.3 m ahead of the axle, on the way to the desk
  r.request_go_to();
  (void)r.cycle();
  ASSERT_NE(r.nav.active_unit(), nullptr);
  EXPECT_TRUE(r.nav.factors().obstacle);
  EXPECT_EQ(r.nav.active_unit()->name(), "reactive");
  bool saw_deliberative_later = false;
  for (int k = 0; k < 2000 && r.nav.active_action() != cas::kNoTerm; ++k) {
    (void)r.cycle();
    if (r.nav.active_unit() != nullptr && r.nav.active_unit()->name() == "deliberative") saw_deliberative_later = true;
  }
  EXPECT_EQ(r.nav.active_action(), cas::kNoTerm);
  EXPECT_TRUE(contains(r.to_sequencer(), "(done (go-to \"desk\"))"));
  EXPECT_TRUE(saw_deliberative_later);  // the reselection switched once the way was clear
}

TEST(NavAgent, CriticalDoorAsksThePersonAndPassesTheJoystick) {
  FactorConfig fc;
  fc.critical_doors[0] = DoorSegment{{2.0, -0.45}, {2.0, 0.45}};
  fc.critical_door_count = 1;
  Rig r(fc);
  r.walls.push_back({{2.0, -0.45}, {2.0, 0.45}});  // the door, closed
  r.request_go_to();
  (void)r.cycle(false);
  ASSERT_NE(r.nav.active_unit(), nullptr);
  EXPECT_TRUE(r.nav.factors().critical_obstacle);
  EXPECT_EQ(r.nav.active_unit()->name(), "human");
  EXPECT_EQ(r.nav.human().interventions(), 1u);
  hal::CanFrame f{};
  ASSERT_TRUE(r.nav.pop_hmi_frame(f));
  hal::hmi::Prompt p{};
  ASSERT_EQ(hal::hmi::parse_prompt(f, hal::hmi::kNodeModule, p), hal::hmi::Reject::kNone);
  EXPECT_EQ(p.kind, hal::hmi::PromptKind::kGuide);
  EXPECT_EQ(p.param, 7);
  // The joystick passes while the enable switch is held, not otherwise.
  r.joystick = hal::JoystickState{0.25f, 0.5f, 0, true};
  NavTwist tw = r.cycle(false);
  EXPECT_NEAR(tw.v_mps, 0.4, 1e-6);
  EXPECT_NEAR(tw.omega_rad_s, 0.25, 1e-6);
  r.joystick.deadman = false;
  tw = r.cycle(false);
  EXPECT_EQ(tw.v_mps, 0.0);
  // The person reports done.
  r.nav.on_hmi_reply(hal::hmi::Reply{p.seq, hal::hmi::ReplyKind::kDone, 0});
  (void)r.cycle(false);
  EXPECT_EQ(r.nav.active_action(), cas::kNoTerm);
  EXPECT_TRUE(contains(r.to_sequencer(), "(done (go-to \"desk\"))"));
}

TEST(NavAgent, PersonUnableIsAFailure) {
  FactorConfig fc;
  fc.critical_doors[0] = DoorSegment{{2.0, -0.45}, {2.0, 0.45}};
  fc.critical_door_count = 1;
  Rig r(fc);
  r.walls.push_back({{2.0, -0.45}, {2.0, 0.45}});
  r.request_go_to();
  (void)r.cycle(false);
  hal::CanFrame f{};
  ASSERT_TRUE(r.nav.pop_hmi_frame(f));
  hal::hmi::Prompt p{};
  ASSERT_EQ(hal::hmi::parse_prompt(f, hal::hmi::kNodeModule, p), hal::hmi::Reject::kNone);
  r.nav.on_hmi_reply(hal::hmi::Reply{p.seq, hal::hmi::ReplyKind::kUnable, 0});
  (void)r.cycle(false);
  EXPECT_EQ(r.nav.active_action(), cas::kNoTerm);
  const auto msgs = r.to_sequencer();
  EXPECT_TRUE(contains(msgs, "(failure")) << (msgs.empty() ? "" : msgs.back());
}

TEST(NavAgent, BoxedInWithTheAskingOffFailsWithTheReason) {
  NavConfig nc;
  nc.excuse_after_ms = 0;  // no "excuse me", no wheel offered: the units' own give-up
  Rig r({}, nc);
  add_rect(r.walls, -0.6, -0.7, 1.2, 0.7);  // walls all around, close
  r.request_go_to();
  for (int k = 0; k < 400 && r.nav.active_action() == cas::kNoTerm; ++k) (void)r.cycle(false);
  for (int k = 0; k < 400 && r.nav.active_action() != cas::kNoTerm; ++k) (void)r.cycle(false);
  EXPECT_EQ(r.nav.active_action(), cas::kNoTerm);
  const auto msgs = r.to_sequencer();
  EXPECT_TRUE(contains(msgs, "(failure")) << (msgs.empty() ? "" : msgs.back());
  EXPECT_TRUE(contains(msgs, "reactive: no free direction")) << (msgs.empty() ? "" : msgs.back());
  // Giving the step up is paid for (fail_active): the Smart Selector must
  // not learn that failing at once is cheap. Without it the few seconds of
  // standing boxed in cost about -5.
  EXPECT_LE(r.nav.total_reward(), -agents::learning::kPenaltyFailure);
}

// Hemmed in by what the map does not have (no map here: everything the laser
// sees is unexpected): the chair says "excuse me", waits, then offers the
// occupant the wheel; when they cannot pass either, the go-to fails with the
// spot, which the Planner's replan avoids.
std::vector<hal::hmi::Prompt> prompts_of(Rig& r) {
  std::vector<hal::hmi::Prompt> out;
  hal::CanFrame f{};
  while (r.nav.pop_hmi_frame(f)) {
    hal::hmi::Prompt p{};
    if (hal::hmi::parse_prompt(f, hal::hmi::kNodeModule, p) == hal::hmi::Reject::kNone) out.push_back(p);
  }
  return out;
}

TEST(NavAgent, BlockedItSaysExcuseMeThenOffersTheWheelThenFailsWithTheSpot) {
  Rig r;
  add_rect(r.walls, -0.6, -0.7, 1.2, 0.7);
  r.request_go_to();
  std::vector<hal::hmi::Prompt> said;
  for (int k = 0; k < 400 && r.nav.excuses() == 0; ++k) {
    (void)r.cycle(false);
    for (const auto& p : prompts_of(r)) said.push_back(p);
  }
  ASSERT_EQ(r.nav.excuses(), 1U);
  ASSERT_FALSE(said.empty());
  EXPECT_EQ(said.back().kind, hal::hmi::PromptKind::kInfo);
  EXPECT_EQ(said.back().param, hal::hmi::kInfoExcuseMe);
  // Nobody moves: after the wait the person is offered the wheel (a guide prompt).
  hal::hmi::Prompt guide{};
  for (int k = 0; k < 400 && r.nav.human_offers() == 0; ++k) (void)r.cycle(false);
  ASSERT_EQ(r.nav.human_offers(), 1U);
  ASSERT_NE(r.nav.active_unit(), nullptr);
  EXPECT_EQ(r.nav.active_unit()->name(), "human");
  for (const auto& p : prompts_of(r)) {
    if (p.kind == hal::hmi::PromptKind::kGuide) guide = p;
  }
  ASSERT_EQ(guide.kind, hal::hmi::PromptKind::kGuide);
  EXPECT_EQ(r.nav.active_action() != cas::kNoTerm, true);  // no failure while we waited
  r.nav.on_hmi_reply(hal::hmi::Reply{guide.seq, hal::hmi::ReplyKind::kUnable, 0});
  (void)r.cycle(false);
  (void)r.cycle(false);
  EXPECT_EQ(r.nav.active_action(), cas::kNoTerm);
  const auto msgs = r.to_sequencer();
  EXPECT_TRUE(contains(msgs, "blocked by something not in the map at (")) << (msgs.empty() ? "" : msgs.back());
}

TEST(NavAgent, AWayThatClearsAfterTheExcuseIsDrivenOn) {
  Rig r;
  // A person standing 0.9 m ahead in open space (a box on the laser), no map.
  add_rect(r.walls, 0.9, -0.6, 1.3, 0.6);
  add_rect(r.walls, -0.6, -0.7, 0.85, 0.7);  // and walls round the chair, so there is no way round
  r.request_go_to();
  for (int k = 0; k < 400 && r.nav.excuses() == 0; ++k) (void)r.cycle(false);
  ASSERT_EQ(r.nav.excuses(), 1U);
  r.walls.clear();  // they stepped aside, and the walls were a box the chair was in
  for (int k = 0; k < 40; ++k) (void)r.cycle(false);
  EXPECT_EQ(r.nav.ways_cleared(), 1U);
  EXPECT_EQ(r.nav.human_offers(), 0U);
  EXPECT_NE(r.nav.active_action(), cas::kNoTerm);
  EXPECT_GT(r.nav.command().v_mps, 0.0);
}

// The chair gets nowhere (the wheels turn, the pose does not change) and no
// unit gives up by itself: the deliberative unit sees a clear path. The step
// fails after NavConfig::stall_fail_ms, once; a new request starts a new clock.
TEST(NavAgent, StalledStepFailsAfterTheStallTimeAndANewRequestStartsAfresh) {
  Rig r;
  const std::int64_t stall = NavConfig{}.stall_fail_ms;
  ASSERT_GT(stall, 0);
  r.request_go_to();
  (void)r.cycle(false);
  ASSERT_NE(r.nav.active_unit(), nullptr);
  const std::int64_t start = r.t_ms;
  for (int k = 0; k < 2000 && r.nav.active_action() != cas::kNoTerm; ++k) (void)r.cycle(false);
  EXPECT_EQ(r.nav.active_action(), cas::kNoTerm);
  EXPECT_GE(r.t_ms - start, stall);
  EXPECT_LE(r.t_ms - start, stall + 200);
  EXPECT_EQ(r.nav.stalls(), 1u);
  const auto msgs = r.to_sequencer();
  EXPECT_TRUE(contains(msgs, "\"navigation: no progress\"")) << (msgs.empty() ? "" : msgs.back());
  EXPECT_LE(r.nav.total_reward(), -agents::learning::kPenaltyFailure);  // the give-up is paid for

  r.request_go_to();  // the same go-to again: it runs the full stall time again
  (void)r.cycle(false);
  const std::int64_t again = r.t_ms;
  ASSERT_NE(r.nav.active_unit(), nullptr);
  for (int k = 0; k < 2000 && r.nav.active_action() != cas::kNoTerm; ++k) (void)r.cycle(false);
  EXPECT_GE(r.t_ms - again, stall);
  EXPECT_EQ(r.nav.stalls(), 2u);
}

// Progress restarts the clock: a chair that moves, slowly, is not stalled.
TEST(NavAgent, SlowProgressIsNotAStall) {
  Rig r;
  r.request_go_to();
  (void)r.cycle(false);
  for (int k = 0; k < 1200 && r.nav.active_action() != cas::kNoTerm; ++k) {
    (void)r.cycle(false);
    if (k % 200 == 199) r.pose.x_m += 0.3;  // 0.3 m every 10 s (the stall time is longer)
  }
  EXPECT_NE(r.nav.active_action(), cas::kNoTerm);
  EXPECT_EQ(r.nav.stalls(), 0u);
}

TEST(NavAgent, PlannedPathIsFollowedAndDetoursAroundANewObstacle) {
  Rig r;
  const std::array<Point2, 3> path{Point2{0, 0}, Point2{2.0, 0.0}, Point2{4.0, 0.0}};
  ASSERT_TRUE(r.nav.set_planned_path(path));
  r.request_go_to();
  (void)r.cycle();
  ASSERT_NE(r.nav.active_unit(), nullptr);
  EXPECT_EQ(r.nav.active_unit()->name(), "deliberative");
  EXPECT_EQ(r.nav.deliberative().tracker().size(), 3u);
  // Let it drive, then drop a box on the path (1.1 m ahead of it).
  for (int k = 0; k < 10; ++k) (void)r.cycle();
  add_rect(r.walls, r.pose.x_m + 1.9, -0.25, r.pose.x_m + 2.2, 0.25);
  // Drive the deliberative unit directly (the selector would pick reactive for O).
  std::vector<Wall> walls = r.walls;
  NavShared sh;
  DeliberativeUnit unit(sh);
  cas::SkillParams params;
  params.action = cas::ActionKind::kGoTo;
  params.has_pose = true;
  params.x_m = 4.0;
  Pose2 p = r.pose;
  sh.pose = p;
  ASSERT_TRUE(unit.start(params, 0));
  bool done = false;
  hal::SensorSnapshot s;
  for (int k = 0; k < 3000 && !done; ++k) {
    s = agents::testing::healthy_snapshot(cast(p, walls, static_cast<std::uint32_t>(k)));
    sh.snapshot = &s;
    sh.pose = p;
    sh.out = NavTwist{};
    done = unit.step(k * 50) == cas::SkillStatus::kDone;
    ASSERT_EQ(sh.fail_reason.data(), nullptr) << k << ": " << sh.fail_reason;
    testing::integrate(p, sh.out.v_mps, sh.out.omega_rad_s, 0.05);
    sh.speed_mps = sh.out.v_mps;
  }
  EXPECT_TRUE(done);
  EXPECT_GE(unit.detours(), 1u);
  EXPECT_FALSE(unit.detouring());
}

// The reactive unit alone, stepped on a scan of `walls`, the chair moved by
// its command. `refuse` stands for a Sentry that holds a command (the chair
// does not move that cycle). Stops at done, at a wall contact or after `cycles`.
struct ReactiveRun {
  bool done{false};
  bool contact{false};
  double min_clearance_m{1e9};
  int cycles{0};
  std::uint32_t straightenings{0};
};

template <typename OnStep, typename Refuse>
ReactiveRun drive_reactive(NavShared& sh, std::span<const Point2> path, const std::vector<Wall>& walls, Pose2 p,
                           int cycles, OnStep on_step, Refuse refuse) {
  for (std::size_t i = 0; i < path.size(); ++i) sh.planned[i] = path[i];
  sh.planned_count = path.size();
  sh.planned_for = path.back();
  ReactiveUnit unit(sh);
  cas::SkillParams params;
  params.action = cas::ActionKind::kGoTo;
  params.has_pose = true;
  params.x_m = path.back().x_m;
  params.y_m = path.back().y_m;
  sh.pose = p;
  ReactiveRun out;
  if (!unit.start(params, 0)) return out;
  hal::SensorSnapshot s;
  for (int k = 0; k < cycles && !out.done && !out.contact; ++k) {
    s = agents::testing::healthy_snapshot(cast(p, walls, static_cast<std::uint32_t>(k + 1)));
    sh.snapshot = &s;
    sh.pose = p;
    sh.out = NavTwist{};
    out.done = unit.step(k * 50) == cas::SkillStatus::kDone;
    out.cycles = k + 1;
    on_step(k, p, sh.out, unit);
    const bool held = refuse(k, sh.out);
    if (!held) testing::integrate(p, sh.out.v_mps, sh.out.omega_rad_s, 0.05);
    sh.speed_mps = held ? 0.0 : sh.out.v_mps;
    out.min_clearance_m = std::min(out.min_clearance_m, testing::footprint_clearance(p, walls, out.contact));
  }
  out.straightenings = unit.straightenings();
  return out;
}

template <typename Refuse = bool (*)(int, const NavTwist&)>
ReactiveRun drive_reactive(const NavConfig& cfg, std::span<const Point2> path, const std::vector<Wall>& walls,
                           Pose2 p, int cycles, Refuse refuse = [](int, const NavTwist&) { return false; }) {
  NavShared sh;
  sh.cfg = cfg;
  return drive_reactive(sh, path, walls, p, cycles, [](int, const Pose2&, const NavTwist&, const ReactiveUnit&) {},
                        refuse);
}

// An L of 1.8 m corridors: east along y = 0, then north along x = 5. The
// route's corner is in the middle of the junction. The reactive unit's carrot
// waits there, so the chair drives to it and turns on the spot where it has
// room (its footrests sweep 0.87 m round the axle, and the corridor leaves
// 0.90 m each side of its middle), not as soon as the carrot swings round.
TEST(NavAgent, ReactiveTurnsAtTheRoutesCornerWhereTheChairHasRoom) {
  std::vector<Wall> walls;
  add_rect(walls, -1.0, -1.1, 6.1, -0.9);  // south, under the junction too
  add_rect(walls, 5.9, -1.1, 6.1, 7.0);    // east
  add_rect(walls, -1.0, 0.9, 4.1, 1.1);    // north of the east-west leg
  add_rect(walls, 3.9, 0.9, 4.1, 7.0);     // west of the northern leg
  const std::array<Point2, 3> path{Point2{0.0, 0.0}, Point2{5.0, 0.0}, Point2{5.0, 5.0}};
  NavShared sh;
  double farthest_turn_from_corner_m = 0.0;
  bool turned_on_the_spot = false;
  const ReactiveRun r = drive_reactive(
      sh, path, walls, Pose2{0.3, 0.0, 0.0}, 1600,
      [&](int, const Pose2& p, const NavTwist& out, const ReactiveUnit&) {
        if (std::fabs(out.v_mps) < 0.01 && std::fabs(out.omega_rad_s) > 0.3 && p.x_m > 2.0) {
          turned_on_the_spot = true;
          farthest_turn_from_corner_m = std::max(farthest_turn_from_corner_m, std::hypot(p.x_m - 5.0, p.y_m));
        }
      },
      [](int, const NavTwist&) { return false; });
  EXPECT_TRUE(r.done);
  EXPECT_FALSE(r.contact);
  EXPECT_GT(r.min_clearance_m, 0.02);
  EXPECT_TRUE(turned_on_the_spot);
  EXPECT_LT(farthest_turn_from_corner_m, 0.35);  // the corner's reach, 0.25 m, plus the stopping
}

// A goal 0.95 m in front of a wall (the charging dock of the lab world is
// 1.0 m from one). VFH+ closes every direction toward a wall nearer than
// 1.4 m (d_max 3 m, tau_high 1.6), so it creeps the last metre in its
// hysteresis band and slows with the obstacle density. Driving straight at a
// goal in sight, the reactive unit arrives in under 5 s; without, it takes
// more than twice as long (12.6 s here).
TEST(NavAgent, ReactiveDrivesStraightAtAGoalInFrontOfAWall) {
  std::vector<Wall> walls;
  add_rect(walls, 2.95, -3.0, 3.15, 3.0);
  const std::array<Point2, 2> path{Point2{0.0, 0.0}, Point2{2.0, 0.0}};
  const ReactiveRun r = drive_reactive(NavConfig{}, path, walls, Pose2{0.0, 0.0, 0.0}, 600);
  EXPECT_TRUE(r.done);
  EXPECT_FALSE(r.contact);
  EXPECT_LT(r.cycles, 100);
  NavConfig off;
  off.goal_in_sight_m = 0.0;
  const ReactiveRun without = drive_reactive(off, path, walls, Pose2{0.0, 0.0, 0.0}, 600);
  EXPECT_FALSE(without.contact);
  EXPECT_GT(without.cycles, 2 * r.cycles);
}

// The carrot is to the left, and the turn toward it is held (as the Sentry
// holds a turn that would swing the rear into a frame). After
// reactive_refused_ms the unit straightens out: straight on, holding its
// heading; not before.
TEST(NavAgent, ReactiveStraightensOutWhenATurnIsHeld) {
  const std::array<Point2, 2> path{Point2{0.0, 0.0}, Point2{0.0, 4.0}};
  NavShared sh;
  int first_straight = -1;
  const ReactiveRun r = drive_reactive(
      sh, path, {}, Pose2{0.0, 0.0, 0.0}, 60,
      [&](int k, const Pose2&, const NavTwist& out, const ReactiveUnit&) {
        if (first_straight < 0 && out.v_mps > 0.3 && std::fabs(out.omega_rad_s) < 0.05) first_straight = k;
      },
      [](int, const NavTwist& out) { return std::fabs(out.omega_rad_s) > 0.01; });
  EXPECT_EQ(r.straightenings, 1u);
  const int refused_cycles = static_cast<int>(NavConfig{}.reactive_refused_ms / 50);
  EXPECT_GE(first_straight, refused_cycles);
  EXPECT_LE(first_straight, refused_cycles + 2);
  NavConfig off;
  off.reactive_refused_ms = 0;
  const ReactiveRun without = drive_reactive(off, path, {}, Pose2{0.0, 0.0, 0.0}, 60, [](int, const NavTwist& out) {
    return std::fabs(out.omega_rad_s) > 0.01;
  });
  EXPECT_EQ(without.straightenings, 0u);
}

// The reactive unit alone through a 1.0 m door into a 1.8 m corridor whose
// route bends right 0.4 m past the door (as A*'s does out of Juan's office in
// the lab world; the bends are 45 degrees, so the carrot does not wait at a
// corner, and the route ahead draws the chair round while it is in the door). It gets
// through on VFH+'s narrow-passage fallback and then drives on straight
// until its rear half (which the laser cannot see) is out of the frame before
// it turns. Without the doorway exit it turns in the doorway and its rear
// swings into the jamb (there is no Sentry here to stop it).
struct ReactiveDoorRun {
  bool exited{false};
  bool jamb_contact{false};
  double max_turn_in_door_rad_s{0.0};  // |omega| while the rear half is in the door frame
  double max_x_m{-1e9};
};

ReactiveDoorRun reactive_through_door(double doorway_exit_m) {
  std::vector<Wall> door;
  add_rect(door, 2.0, -30.0, 2.2, -0.5);  // the wall with the door, x 2.0..2.2
  add_rect(door, 2.0, 0.5, 2.2, 30.0);
  std::vector<Wall> walls = door;
  walls.push_back({{4.0, -30.0}, {4.0, 30.0}});  // the corridor's far wall
  NavShared sh;
  sh.cfg.doorway_exit_m = doorway_exit_m;
  const std::array<Point2, 4> path{Point2{0.0, 0.0}, Point2{2.6, 0.0}, Point2{3.3, -0.7}, Point2{3.3, -3.0}};
  ReactiveDoorRun out;
  const ReactiveRun r = drive_reactive(
      sh, path, walls, Pose2{0.0, 0.05, 0.0}, 600,
      [&](int, const Pose2& p, const NavTwist& cmd, const ReactiveUnit& unit) {
        out.exited = out.exited || unit.leaving_narrow();
        const double rear_x = p.x_m - 0.5 * std::cos(p.theta_rad);
        if (rear_x < 2.2 && p.x_m > 2.0) {
          out.max_turn_in_door_rad_s = std::max(out.max_turn_in_door_rad_s, std::fabs(cmd.omega_rad_s));
        }
        out.max_x_m = std::max(out.max_x_m, p.x_m);
      },
      [](int, const NavTwist&) { return false; });
  out.jamb_contact = r.contact;
  return out;
}

TEST(NavAgent, ReactiveLeavesADoorwayStraightBeforeItTurns) {
  const ReactiveDoorRun with = reactive_through_door(NavConfig{}.doorway_exit_m);
  EXPECT_TRUE(with.exited);
  EXPECT_FALSE(with.jamb_contact);
  EXPECT_LE(with.max_turn_in_door_rad_s, 0.15 + 1e-9);
  EXPECT_GT(with.max_x_m, 2.9);  // through, into the middle of the corridor
  const ReactiveDoorRun without = reactive_through_door(0.0);
  EXPECT_GT(without.max_turn_in_door_rad_s, 0.5);
  EXPECT_TRUE(without.jamb_contact);
}

}  // namespace
}  // namespace marca::agents::navigational
