// The user-input module emulator and the simulated person behind it: reaction
// delays, doors, guiding, routes, fatigue and scripted commands, all on the
// fake clock through the real CAN frames of the human channel.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

#include "marca/hal/devices/joystick.hpp"
#include "marca/hal/hmi/hmi.hpp"
#include "marca/sim/human/person.hpp"
#include "rig.hpp"

namespace simdev_test {
namespace {

namespace hmi = marca::hal::hmi;
namespace hu = marca::sim::human;
namespace dev = marca::hal::devices;

struct Heard {
  std::int64_t t_ns;
  hmi::Message kind;
  hmi::Reply reply;
  hmi::UserCommand command;
};

class PersonRig {
 public:
  explicit PersonRig(hu::PersonConfig cfg = {}) : rig(false), person(cfg, rig.devices().user_input()) {
    rig.each_ms = [this](std::int64_t now) {
      // A unicycle chair driven by the stick: 1 m/s and 1 rad/s at full deflection.
      const auto& s = person.joystick();
      if (s.deadman) {
        pose.theta_rad += 1.0 * static_cast<double>(s.x) * 1e-3;
        pose.x_m += 1.0 * static_cast<double>(s.y) * std::cos(pose.theta_rad) * 1e-3;
        pose.y_m += 1.0 * static_cast<double>(s.y) * std::sin(pose.theta_rad) * 1e-3;
      }
      person.set_pose(pose);
      person.step(now);
    };
    rig.run_ms(100);
    rig.send(co::encode_nmt(co::NmtCommand::kStart, 0));
    rig.run_ms(2);
  }
  std::int64_t prompt(hmi::PromptKind kind, std::uint16_t param, std::uint8_t timeout_s = 0) {
    CanFrame f{};
    EXPECT_TRUE(hmi::encode(hmi::Prompt{++seq, kind, param, timeout_s}, f));
    rig.send(f);
    const std::int64_t t = rig.now();
    rig.run_ms(1);
    return t;
  }
  // Everything the controller heard on 0x285/0x385 so far.
  const std::vector<Heard>& heard() {
    for (; fed < rig.log().size(); ++fed) {
      const Logged& l = rig.log()[fed];
      if (l.f.id != 0x285 && l.f.id != 0x385) continue;
      Heard h{l.t_ns, hmi::Message::kNone, {}, {}};
      EXPECT_EQ(dec.decode(l.f, h.kind, h.reply, h.command), hmi::Reject::kNone) << dec.last_reject().c_str();
      all.push_back(h);
    }
    return all;
  }
  std::vector<hmi::Reply> replies_to(std::uint16_t s) {
    std::vector<hmi::Reply> r;
    for (const Heard& h : heard()) {
      if (h.kind == hmi::Message::kReply && h.reply.prompt_seq == s) r.push_back(h.reply);
    }
    return r;
  }
  std::optional<std::int64_t> reply_time(std::uint16_t s, hmi::ReplyKind k) {
    for (const Heard& h : heard()) {
      if (h.kind == hmi::Message::kReply && h.reply.prompt_seq == s && h.reply.kind == k) return h.t_ns;
    }
    return std::nullopt;
  }

  Rig rig;
  hu::Person person;
  marca::sim::Pose2 pose{};
  std::uint16_t seq{0};
  hmi::ModuleDecoder dec;
  std::vector<Heard> all;
  std::size_t fed{0};
};

TEST(UserInputEmulator, JoystickGoesOutOnEverySyncWithARollingCounter) {
  Rig rig(false);
  rig.run_ms(100);
  rig.send(co::encode_nmt(co::NmtCommand::kStart, 5));
  rig.run_ms(2);
  auto& ui = rig.devices().user_input();
  ui.set_joystick({0.25f, -0.5f, marca::hal::kButtonConfirm, true});
  dev::JoystickDecoder dec;
  marca::hal::JoystickState s{};
  for (int i = 0; i < 5; ++i) {
    rig.send(co::encode_sync());
    rig.run_ms(2);
    ASSERT_NE(rig.last(0x185), nullptr);
    ASSERT_EQ(dec.decode(rig.last(0x185)->f, s), dev::Reject::kNone);
  }
  EXPECT_EQ(rig.count(0x185), 5u);
  EXPECT_NEAR(s.x, 0.25f, 1e-4f);
  EXPECT_NEAR(s.y, -0.5f, 1e-4f);
  EXPECT_TRUE(s.deadman);
  EXPECT_EQ(s.buttons, marca::hal::kButtonConfirm);
  // Stuck module: the same frame, counter frozen; the decoder says so.
  ui.set_joystick_stuck(true);
  rig.send(co::encode_sync());
  rig.run_ms(2);
  EXPECT_EQ(dec.decode(rig.last(0x185)->f, s), dev::Reject::kStuckCounter);
}

TEST(UserInputEmulator, RejectsMalformedPromptsAndHoldsRepliesUntilOperational) {
  Rig rig(false);
  rig.run_ms(100);
  auto& ui = rig.devices().user_input();
  ASSERT_TRUE(ui.reply({9, hmi::ReplyKind::kAck, 0}));
  rig.run_ms(5);
  EXPECT_EQ(rig.count(0x285), 0u);  // pre-operational: TPDOs wait
  rig.send(co::encode_nmt(co::NmtCommand::kStart, 5));
  rig.run_ms(3);
  EXPECT_EQ(rig.count(0x285), 1u);
  CanFrame bad = co::make_frame(0x205, 8);
  bad.data[2] = 42;
  rig.send(bad);
  rig.run_ms(3);
  hmi::Prompt p{};
  EXPECT_FALSE(ui.poll_prompt(p));
  EXPECT_EQ(ui.counters().prompts_rejected, 1u);
}

TEST(Person, AnswersAfterAHumanReactionDelay) {
  hu::PersonConfig cfg{};
  cfg.seed = 5;
  cfg.fatigue.slowdown = 0.0;  // isolate the delay itself
  PersonRig pr(cfg);
  std::vector<double> delays_s;
  for (int i = 0; i < 20; ++i) {
    const std::int64_t t0 = pr.prompt(hmi::PromptKind::kInfo, 7);
    pr.rig.run_ms(800);
    const auto t = pr.reply_time(pr.seq, hmi::ReplyKind::kAck);
    ASSERT_TRUE(t.has_value()) << i;
    delays_s.push_back(static_cast<double>(*t - t0) * 1e-9);
  }
  double lo = 1.0, hi = 0.0;
  for (double d : delays_s) {
    lo = std::min(lo, d);
    hi = std::max(hi, d);
    // 300..600 ms plus the bus and step latency (a few ms of fake time).
    EXPECT_GE(d, 0.300);
    EXPECT_LE(d, 0.606);
  }
  EXPECT_GT(hi - lo, 0.1) << "the delay should vary";
}

TEST(Person, TirednessSlowsTheReaction) {
  hu::PersonConfig rested{};
  rested.reaction_min_s = rested.reaction_max_s = 0.4;
  hu::PersonConfig tired = rested;
  tired.fatigue.initial = 0.8;
  tired.fatigue.recovery_tau_s = 1e9;
  PersonRig a(rested), b(tired);
  const std::int64_t ta = a.prompt(hmi::PromptKind::kInfo, 0);
  const std::int64_t tb = b.prompt(hmi::PromptKind::kInfo, 0);
  a.rig.run_ms(1200);
  b.rig.run_ms(1200);
  const auto ra = a.reply_time(1, hmi::ReplyKind::kAck);
  const auto rb = b.reply_time(1, hmi::ReplyKind::kAck);
  ASSERT_TRUE(ra && rb);
  EXPECT_GT(*rb - tb, *ra - ta + 250 * kMs);  // 0.4 s x (1 + 0.8)
}

TEST(Person, OpensTheDoorThroughTheCallbackAndRepliesDone) {
  hu::PersonConfig cfg{};
  PersonRig pr(cfg);
  std::vector<std::pair<std::int64_t, std::uint16_t>> opened;
  pr.person.set_door_opener([&](std::uint16_t door) {
    opened.emplace_back(pr.rig.now(), door);
    return true;
  });
  pr.prompt(hmi::PromptKind::kOpenDoor, 2);
  pr.rig.run_ms(6000);
  const auto ack = pr.reply_time(1, hmi::ReplyKind::kAck);
  const auto done = pr.reply_time(1, hmi::ReplyKind::kDone);
  ASSERT_TRUE(ack && done);
  ASSERT_EQ(opened.size(), 1u);
  EXPECT_EQ(opened[0].second, 2);
  // Acknowledged first, then 2..4 s to reach and open the door, then done.
  EXPECT_GE(opened[0].first - *ack, 1990 * kMs);
  EXPECT_LE(opened[0].first - *ack, 4010 * kMs);
  EXPECT_GE(*done, opened[0].first);
  EXPECT_EQ(pr.replies_to(1).size(), 2u);
  EXPECT_EQ(pr.person.counters().doors_opened, 1u);
}

TEST(Person, ADoorThatWillNotOpenIsReportedUnable) {
  PersonRig pr;
  pr.person.set_door_opener([](std::uint16_t) { return false; });
  pr.prompt(hmi::PromptKind::kOpenDoor, 0);
  pr.rig.run_ms(6000);
  EXPECT_TRUE(pr.reply_time(1, hmi::ReplyKind::kUnable).has_value());
  EXPECT_FALSE(pr.reply_time(1, hmi::ReplyKind::kDone).has_value());
  // No elevator caller wired: unable as well.
  pr.prompt(hmi::PromptKind::kCallElevator, 4);
  pr.rig.run_ms(5000);
  EXPECT_TRUE(pr.reply_time(2, hmi::ReplyKind::kUnable).has_value());
}

TEST(Person, GuidesTheChairAlongTheWaypointsToTheGoal) {
  PersonRig pr;
  pr.person.set_guide_path({{3.0, 0.0}, {3.0, 3.0}});
  pr.prompt(hmi::PromptKind::kGuide, 1);
  bool deadman_seen = false;
  for (int i = 0; i < 30000 && !pr.reply_time(1, hmi::ReplyKind::kDone); ++i) {
    pr.rig.step_ms();
    deadman_seen |= pr.person.joystick().deadman;
  }
  ASSERT_TRUE(pr.reply_time(1, hmi::ReplyKind::kAck).has_value());
  ASSERT_TRUE(pr.reply_time(1, hmi::ReplyKind::kDone).has_value());
  EXPECT_TRUE(deadman_seen);
  EXPECT_NEAR(pr.pose.x_m, 3.0, 0.45);
  EXPECT_NEAR(pr.pose.y_m, 3.0, 0.45);
  EXPECT_FALSE(pr.person.guiding());
  EXPECT_FALSE(pr.person.joystick().deadman);
  EXPECT_GE(pr.person.counters().joystick_actuations, 1u);
  // The stick reached the bus: joystick frames on SYNC carry the deflection.
  EXPECT_GT(pr.person.counters().joystick_time_s, 3.0);
}

TEST(Person, GuidesToAPlaceByIndexFromThePlacesFile) {
  marca::sim::Places places;
  places.places.push_back({"dock", "dock", {0.0, 0.0, 0.0}, "", 0.5, {}, 1});
  places.places.push_back({"Ana's office", "room", {2.0, -1.0, 0.0}, "", 0.5, {}, 2});
  PersonRig pr;
  pr.person.set_places(&places);
  pr.prompt(hmi::PromptKind::kGuide, 1);
  pr.rig.run_until([&] { return pr.reply_time(1, hmi::ReplyKind::kDone).has_value(); }, 20000);
  ASSERT_TRUE(pr.reply_time(1, hmi::ReplyKind::kDone).has_value());
  EXPECT_NEAR(std::hypot(pr.pose.x_m - 2.0, pr.pose.y_m + 1.0), 0.0, 0.45);
  // An index that is no place: unable.
  pr.prompt(hmi::PromptKind::kGuide, 9);
  pr.rig.run_ms(1500);
  EXPECT_TRUE(pr.reply_time(2, hmi::ReplyKind::kUnable).has_value());
}

TEST(Person, FatigueRisesWithJoystickEffortAndRecoversAtRest) {
  hu::PersonConfig cfg{};
  PersonRig pr(cfg);
  pr.person.set_guide_path({{500.0, 0.0}});  // far away: two minutes of driving
  pr.prompt(hmi::PromptKind::kGuide, 0);
  pr.rig.run_ms(1000);
  const double early = pr.person.fatigue();
  pr.rig.run_ms(120000);
  const double worked = pr.person.fatigue();
  EXPECT_GT(worked, early + 0.3);
  EXPECT_LE(worked, 1.0);
  // Withdrawn: the person lets go, rests, recovers.
  pr.prompt(hmi::PromptKind::kCancelPrompt, 1);
  pr.rig.run_ms(1000);
  EXPECT_FALSE(pr.person.guiding());
  EXPECT_FALSE(pr.person.joystick().deadman);
  pr.rig.run_ms(300000);
  const double rested = pr.person.fatigue();
  EXPECT_LT(rested, worked * 0.45);  // e^-1 after one recovery time constant
  EXPECT_GE(rested, 0.0);
}

TEST(Person, TooTiredToGuideOrOpenDoorsAnswersUnable) {
  hu::PersonConfig cfg{};
  cfg.fatigue.initial = 0.95;
  cfg.fatigue.recovery_tau_s = 1e9;
  PersonRig pr(cfg);
  pr.prompt(hmi::PromptKind::kGuide, 0);
  pr.prompt(hmi::PromptKind::kOpenDoor, 0);
  pr.prompt(hmi::PromptKind::kInfo, 0);
  pr.rig.run_ms(3000);
  EXPECT_TRUE(pr.reply_time(1, hmi::ReplyKind::kUnable).has_value());
  EXPECT_TRUE(pr.reply_time(2, hmi::ReplyKind::kUnable).has_value());
  EXPECT_TRUE(pr.reply_time(3, hmi::ReplyKind::kAck).has_value());  // still listening
}

TEST(Person, PicksRoutesByPreferenceAndConfirms) {
  hu::PersonConfig always_first{};
  always_first.prefer_first_route_probability = 1.0;
  hu::PersonConfig never_first{};
  never_first.prefer_first_route_probability = 0.0;
  never_first.confirm_probability = 0.0;
  PersonRig a(always_first), b(never_first);
  for (int i = 0; i < 10; ++i) {
    a.prompt(hmi::PromptKind::kPickRoute, 3);
    b.prompt(hmi::PromptKind::kPickRoute, 3);
    a.rig.run_ms(700);
    b.rig.run_ms(700);
  }
  for (std::uint16_t s = 1; s <= 10; ++s) {
    const auto ra = a.replies_to(s);
    const auto rb = b.replies_to(s);
    ASSERT_EQ(ra.size(), 1u);
    ASSERT_EQ(rb.size(), 1u);
    EXPECT_EQ(ra[0].kind, hmi::ReplyKind::kPicked);
    EXPECT_EQ(ra[0].choice, 0);
    EXPECT_GE(rb[0].choice, 1);
    EXPECT_LE(rb[0].choice, 2);
  }
  a.prompt(hmi::PromptKind::kConfirmRoute, 4);
  b.prompt(hmi::PromptKind::kConfirmRoute, 4);
  a.rig.run_ms(700);
  b.rig.run_ms(700);
  EXPECT_TRUE(a.reply_time(11, hmi::ReplyKind::kAck).has_value());
  EXPECT_TRUE(b.reply_time(11, hmi::ReplyKind::kRefused).has_value());
}

TEST(Person, SaysTheScriptedCommandsAtTheirTimes) {
  hu::PersonConfig cfg{};
  cfg.commands = {{2.5, hmi::UserCommandKind::kStop, hmi::kNoPlace, "stop"},
                  {1.0, hmi::UserCommandKind::kGoTo, 4, "go to Ana's office"},
                  {4.0, hmi::UserCommandKind::kCancel, hmi::kNoPlace, "cancel"},
                  {4.5, hmi::UserCommandKind::kResume, hmi::kNoPlace, "resume"}};
  PersonRig pr(cfg);
  pr.rig.run_ms(5000);
  std::vector<Heard> cmds;
  for (const Heard& h : pr.heard()) {
    if (h.kind == hmi::Message::kCommand) cmds.push_back(h);
  }
  ASSERT_EQ(cmds.size(), 4u);
  const double at[] = {1.0, 2.5, 4.0, 4.5};
  const hmi::UserCommandKind kinds[] = {hmi::UserCommandKind::kGoTo, hmi::UserCommandKind::kStop,
                                        hmi::UserCommandKind::kCancel, hmi::UserCommandKind::kResume};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(cmds[i].command.kind, kinds[i]);
    EXPECT_EQ(cmds[i].command.seq, i + 1);
    EXPECT_GE(cmds[i].t_ns, static_cast<std::int64_t>(at[i] * 1e9));
    EXPECT_LE(cmds[i].t_ns, static_cast<std::int64_t>(at[i] * 1e9) + 3 * kMs);
  }
  EXPECT_EQ(cmds[0].command.place, 4);
  EXPECT_EQ(pr.dec.commands_lost(), 0u);
}

TEST(Person, PressesStopOnACloseObstacleOnceAfterAReaction) {
  PersonRig pr;
  dev::JoystickDecoder jd;
  // Approaching a wall: clearance falls 1 mm per ms at 1 m/s.
  double clearance = 1.5;
  std::int64_t crossed = 0;
  int pressed_ms = 0;
  for (int i = 0; i < 3000; ++i) {
    clearance = std::max(0.2, clearance - 0.001);
    if (crossed == 0 && clearance < 0.5) crossed = pr.rig.now();
    pr.person.set_clearance_m(clearance, 1.0);
    if (i % 10 == 0) pr.rig.send(co::encode_sync());  // the controller's cycle
    pr.rig.step_ms();
    pressed_ms += (pr.person.joystick().buttons & marca::hal::kButtonStop) != 0 ? 1 : 0;
  }
  EXPECT_EQ(pr.person.counters().alerts, 1u);
  EXPECT_NEAR(pressed_ms, 500, 2);
  // Backing off re-arms; the next approach is a second alert.
  pr.person.set_clearance_m(2.0, 1.0);
  pr.rig.run_ms(10);
  pr.person.set_clearance_m(0.3, 1.0);
  pr.rig.run_ms(1500);
  EXPECT_EQ(pr.person.counters().alerts, 2u);
  // Standing still next to a wall is no alert.
  pr.person.set_clearance_m(2.0, 0.0);
  pr.rig.run_ms(10);
  pr.person.set_clearance_m(0.3, 0.0);
  pr.rig.run_ms(1500);
  EXPECT_EQ(pr.person.counters().alerts, 2u);
  // The press went out on the bus in the joystick frame.
  bool seen = false;
  for (const Logged& l : pr.rig.log()) {
    marca::hal::JoystickState s{};
    if (l.f.id == 0x185 && jd.decode(l.f, s) == dev::Reject::kNone) seen |= (s.buttons & marca::hal::kButtonStop) != 0;
  }
  EXPECT_TRUE(seen);
  ASSERT_NE(crossed, 0);
}

// In the simulated missions the occupant warns with the horn (a stop press
// would end the mission), and never alerts while driving the chair themselves.
TEST(Person, AlertsWithTheConfiguredButtonAndNotWhileGuiding) {
  hu::PersonConfig cfg{};
  cfg.alert_button = marca::hal::kButtonHorn;
  PersonRig pr(cfg);
  pr.person.set_clearance_m(2.0, 1.0);
  pr.rig.run_ms(10);
  pr.person.set_clearance_m(0.3, 1.0);
  bool horn = false;
  bool stop = false;
  for (int i = 0; i < 1500; ++i) {
    pr.rig.step_ms();
    horn |= (pr.person.joystick().buttons & marca::hal::kButtonHorn) != 0;
    stop |= (pr.person.joystick().buttons & marca::hal::kButtonStop) != 0;
  }
  EXPECT_EQ(pr.person.counters().alerts, 1u);
  EXPECT_TRUE(horn);
  EXPECT_FALSE(stop);
  // Guiding, the person steers clear instead: the same approach is no alert.
  pr.person.set_guide_path({{100.0, 0.0}});
  pr.prompt(hmi::PromptKind::kGuide, 0);
  pr.rig.run_ms(1000);
  ASSERT_TRUE(pr.person.guiding());
  pr.person.set_clearance_m(2.0, 1.0);
  pr.rig.run_ms(10);
  pr.person.set_clearance_m(0.3, 1.0);
  pr.rig.run_ms(1500);
  EXPECT_EQ(pr.person.counters().alerts, 1u);
}

TEST(Person, SayingStopPausesGuidingUntilResumeAndCancelDropsIt) {
  hu::PersonConfig cfg{};
  cfg.commands = {{3.0, hmi::UserCommandKind::kStop, hmi::kNoPlace, "stop"},
                  {5.0, hmi::UserCommandKind::kResume, hmi::kNoPlace, "resume"},
                  {7.0, hmi::UserCommandKind::kCancel, hmi::kNoPlace, "cancel"}};
  PersonRig pr(cfg);
  pr.person.set_guide_path({{100.0, 0.0}});
  pr.prompt(hmi::PromptKind::kGuide, 0);
  pr.rig.run_ms(2800);
  EXPECT_GT(pr.person.joystick().y, 0.3f);
  pr.rig.run_ms(500);  // 3.4 s
  EXPECT_TRUE(pr.person.paused());
  EXPECT_TRUE(pr.person.guiding());
  EXPECT_EQ(pr.person.joystick().y, 0.0f);
  const double x_paused = pr.pose.x_m;
  pr.rig.run_ms(1000);
  EXPECT_EQ(pr.pose.x_m, x_paused);
  pr.rig.run_ms(1000);  // 5.4 s: resumed
  EXPECT_FALSE(pr.person.paused());
  EXPECT_GT(pr.person.joystick().y, 0.3f);
  pr.rig.run_ms(2000);  // 7.4 s: cancelled
  EXPECT_FALSE(pr.person.guiding());
  EXPECT_EQ(pr.person.joystick().y, 0.0f);
}

TEST(Person, DeterministicGivenTheSeed) {
  auto run = [](std::uint64_t seed) {
    hu::PersonConfig cfg{};
    cfg.seed = seed;
    cfg.prefer_first_route_probability = 0.5;
    PersonRig pr(cfg);
    std::vector<std::int64_t> out;
    for (int i = 0; i < 8; ++i) {
      pr.prompt(i % 2 ? hmi::PromptKind::kPickRoute : hmi::PromptKind::kInfo, 4);
      pr.rig.run_ms(700);
    }
    for (const Heard& h : pr.heard()) {
      out.push_back(h.t_ns);
      out.push_back(h.reply.choice);
    }
    return out;
  };
  EXPECT_EQ(run(3), run(3));
  EXPECT_NE(run(3), run(4));
}

TEST(Person, CommandsFromTheScenarioUseThePlacesFileIndices) {
  marca::sim::Places places;
  places.file = "places.yaml";
  places.places.push_back({"dock", "dock", {}, "", 0.5, {}, 1});
  places.places.push_back({"Ana's office", "room", {}, "", 0.5, {}, 2});
  places.doors.push_back({"lab door", {"dock", "Ana's office"}, {}, marca::sim::DoorState::kClosed, true, false, 3});
  marca::sim::Scenario sc;
  sc.file = "s.yaml";
  sc.commands.push_back({3.0, "go to Ana's office", marca::sim::CommandKind::kGoTo, "Ana's office", 7});
  sc.commands.push_back({9.0, "stop", marca::sim::CommandKind::kStop, "", 8});
  auto r = hu::commands_from_scenario(sc, places);
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(r.commands.size(), 2u);
  EXPECT_EQ(r.commands[0].place, 1);
  EXPECT_EQ(r.commands[1].kind, hmi::UserCommandKind::kStop);
  EXPECT_EQ(hu::door_index(places, "lab door"), std::optional<std::uint16_t>(0));
  sc.commands.push_back({10.0, "go to Mars", marca::sim::CommandKind::kGoTo, "Mars", 9});
  r = hu::commands_from_scenario(sc, places);
  EXPECT_NE(r.error.find("s.yaml:9"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("Mars"), std::string::npos);
}

}  // namespace
}  // namespace simdev_test
