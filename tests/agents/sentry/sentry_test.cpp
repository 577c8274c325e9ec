// Sentry core: reflex stops in the same cycle, laser/drive/battery health,
// voluntary caps, inhibition and its log.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "marca/agents/sentry/sentry.hpp"
#include "grid_helpers.hpp"
#include "scan_helpers.hpp"

namespace marca::agents::sentry {
namespace {

using testing::add_box;
using testing::empty_scan;
using testing::healthy_snapshot;
using testing::set_speed;

constexpr std::int64_t kMs = 1'000'000;

// A wall across the corridor whose near face is `gap_m` ahead of the front edge.
hal::LaserScan wall_ahead(double gap_m, std::uint32_t seq = 1) {
  hal::LaserScan s = empty_scan(seq);
  const double x = SentryConfig{}.footprint.front_m + gap_m;
  add_box(s, x, -3.0, x + 0.2, 3.0);
  return s;
}

TEST(SentryGeometry, StoppingDistanceFormula) {
  const SentryConfig c;
  EXPECT_DOUBLE_EQ(stopping_distance_m(c, 0.0), c.stop_margin_m);
  const double v = 1.2;
  EXPECT_NEAR(stopping_distance_m(c, v), v * v / 2.0 + v * 0.1 + 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(stopping_distance_m(c, -v), stopping_distance_m(c, v));
}

TEST(SentryGeometry, StraightSweepMeasuresFromTheFrontEdge) {
  const SentryConfig c;
  const SweepResult r = sweep(c, wall_ahead(1.0), Twist{0.5, 0.0});
  EXPECT_NEAR(r.contact_m, 1.0, 0.01);
  EXPECT_FALSE(r.collision);
}

TEST(SentryGeometry, ObstacleBesideTheCorridorIsNotInTheWay) {
  const SentryConfig c;
  hal::LaserScan s = empty_scan();
  add_box(s, 0.9, 0.6, 1.5, 1.0);  // left of the 0.80 m wide corridor
  EXPECT_GT(sweep(c, s, Twist{0.8, 0.0}).contact_m, 100.0);
}

TEST(SentryGeometry, TurningSweepsTowardTheObstacleOnlyOnThatSide) {
  const SentryConfig c;
  hal::LaserScan s = empty_scan();
  add_box(s, 1.6, 0.9, 1.8, 1.3);  // ahead-left, outside the straight corridor
  EXPECT_GT(sweep(c, s, Twist{0.6, 0.0}).contact_m, 100.0);
  const SweepResult left = sweep(c, s, Twist{0.6, 0.4});  // R = 1.5 m to the left
  EXPECT_LT(left.contact_m, 2.0);
  EXPECT_GT(left.contact_m, 0.5);
  EXPECT_GT(sweep(c, s, Twist{0.6, -0.4}).contact_m, 100.0);
}

TEST(SentryGeometry, TurningOnTheSpotSweepsBothEnds) {
  const SentryConfig c;
  // Just outside the front-left corner: a left spin swings the front into it.
  hal::LaserScan front = empty_scan();
  add_box(front, 0.50, 0.46, 0.60, 0.56);
  const SweepResult spin_left = sweep(c, front, Twist{0.0, 0.8});
  EXPECT_LT(spin_left.contact_m, spin_left.stop_dist_m);
  // Beside the right flank, ahead of the axle: a left spin swings the rear-right
  // corner forward along the flank into it (about 45 degrees of turn).
  hal::LaserScan flank = empty_scan();
  add_box(flank, 0.05, -0.55, 0.15, -0.47);
  const SweepResult rear = sweep(c, flank, Twist{0.0, 0.8});
  EXPECT_LT(rear.contact_m, 1.0);
  EXPECT_GT(rear.contact_m, 0.3);
  EXPECT_FALSE(rear.collision);
  // Out of reach of the spinning footprint (farther than its corners).
  hal::LaserScan far = empty_scan();
  add_box(far, 0.3, -1.3, 0.4, -1.2);
  EXPECT_GT(sweep(c, far, Twist{0.0, 0.8}).contact_m, 100.0);
  // The same through check(): the spin is stopped in the same cycle.
  Sentry sentry(c);
  const SentryVerdict v = sentry.check(healthy_snapshot(front), Pose{}, Twist{0.0, 0.8}, kMs);
  EXPECT_TRUE(v.stop);
  EXPECT_NE(v.reflexes & kReflexObstacle, 0u);
}

TEST(SentryGeometry, ReversingLooksBehindTheRearEdge) {
  const SentryConfig c;
  hal::LaserScan s = empty_scan();
  add_box(s, 0.9, -0.2, 1.1, 0.2);  // ahead
  EXPECT_LT(sweep(c, s, Twist{0.5, 0.0}).contact_m, 1.0);
  EXPECT_GT(sweep(c, s, Twist{-0.5, 0.0}).contact_m, 100.0);
}

class SentryStop : public ::testing::TestWithParam<double> {};

TEST_P(SentryStop, StopsInTheSameCycleInsideTheStoppingDistanceOnly) {
  const double v = GetParam();
  const SentryConfig c;
  const double d_stop = stopping_distance_m(c, v);
  {
    Sentry sentry(c);
    hal::SensorSnapshot snap = healthy_snapshot(wall_ahead(d_stop - 0.05));
    set_speed(snap, v);
    const SentryVerdict out = sentry.check(snap, Pose{}, Twist{v, 0.0}, 10 * kMs);
    EXPECT_TRUE(out.stop) << "v " << v;
    EXPECT_NE(out.reflexes & kReflexObstacle, 0u);
    EXPECT_FALSE(out.quick_stop);  // a plain obstacle stop brakes on the drive's ramp
    EXPECT_EQ(out.command.v_mps, 0.0);
    EXPECT_EQ(out.command.omega_rad_s, 0.0);
    Reflex alert{};
    ASSERT_TRUE(sentry.pop_alert(alert));
    EXPECT_EQ(alert_name(alert), "obstacle");
  }
  {
    Sentry sentry(c);
    hal::SensorSnapshot snap = healthy_snapshot(wall_ahead(d_stop + 0.10));
    set_speed(snap, v);
    const SentryVerdict out = sentry.check(snap, Pose{}, Twist{v, 0.0}, 10 * kMs);
    EXPECT_EQ(out.reflexes & kReflexObstacle, 0u) << "v " << v;
    EXPECT_FALSE(out.stop);
    EXPECT_GT(out.command.v_mps, 0.0);
  }
}

// Named by speed (".../v1_20_mps"), so a failing case in ctest says which one.
INSTANTIATE_TEST_SUITE_P(Speeds, SentryStop, ::testing::Values(0.2, 0.5, 0.8, 1.2, 1.5),
                         [](const ::testing::TestParamInfo<double>& i) {
                           const long cmps = std::lround(i.param * 100.0);
                           std::string tail = std::to_string(cmps % 100);
                           if (tail.size() < 2) tail.insert(0, "0");
                           return "v" + std::to_string(cmps / 100) + "_" + tail + "_mps";
                         });

TEST(Sentry, CollisionWhenAReturnIsAtTheFootprint) {
  Sentry sentry;
  hal::LaserScan s = empty_scan();
  add_box(s, 0.70, 0.30, 0.78, 0.50);  // overlapping the front-left corner
  const SentryVerdict out = sentry.check(healthy_snapshot(s), Pose{}, Twist{0.0, 0.0}, kMs);
  EXPECT_NE(out.reflexes & kReflexCollision, 0u);
  EXPECT_TRUE(out.quick_stop);
}

TEST(Sentry, StaleLaserStopsAfterTheTimeout) {
  Sentry sentry;
  hal::SensorSnapshot snap = healthy_snapshot(empty_scan(5));
  EXPECT_FALSE(sentry.check(snap, Pose{}, Twist{0.5, 0.0}, 0).stop);
  EXPECT_FALSE(sentry.check(snap, Pose{}, Twist{0.5, 0.0}, 250 * kMs).stop);  // same seq, at the limit
  const SentryVerdict out = sentry.check(snap, Pose{}, Twist{0.5, 0.0}, 251 * kMs);
  EXPECT_TRUE(out.stop);
  EXPECT_TRUE(out.quick_stop);
  EXPECT_NE(out.reflexes & kReflexLaserStale, 0u);
  Reflex a{};
  ASSERT_TRUE(sentry.pop_alert(a));
  EXPECT_EQ(alert_name(a), "laser-stale");
  // A new scan clears it, and the clear is queued for the sequencer.
  snap.laser.seq = 6;
  EXPECT_FALSE(sentry.check(snap, Pose{}, Twist{0.5, 0.0}, 260 * kMs).stop);
  bool cleared = false;
  ASSERT_TRUE(sentry.pop_alert(a, &cleared));
  EXPECT_EQ(alert_name(a), "laser-stale");
  EXPECT_TRUE(cleared);
}

TEST(Sentry, NoScanYetOrLaserDeadIsStale) {
  Sentry sentry;
  hal::SensorSnapshot snap = healthy_snapshot(empty_scan());
  snap.laser.stamp_ns = 0;
  EXPECT_NE(sentry.check(snap, Pose{}, Twist{}, kMs).reflexes & kReflexLaserStale, 0u);
  Sentry other;
  hal::SensorSnapshot dead = healthy_snapshot(empty_scan());
  dead.alive[static_cast<std::size_t>(hal::Device::kLaser)] = false;
  EXPECT_NE(other.check(dead, Pose{}, Twist{}, kMs).reflexes & kReflexLaserStale, 0u);
}

TEST(Sentry, StuckLaserWhileMovingStops) {
  const SentryConfig c;
  Sentry sentry(c);
  hal::SensorSnapshot snap = healthy_snapshot(wall_ahead(5.0));
  set_speed(snap, 0.5);
  std::int64_t t = 0;
  for (std::uint32_t k = 0; k < c.stuck_scans; ++k) {
    snap.laser.seq = 100 + k;
    t += 20 * kMs;
    EXPECT_EQ(sentry.check(snap, Pose{}, Twist{0.5, 0.0}, t).reflexes & kReflexLaserStuck, 0u) << k;
  }
  snap.laser.seq = 200;
  t += 20 * kMs;
  const SentryVerdict out = sentry.check(snap, Pose{}, Twist{0.5, 0.0}, t);
  EXPECT_NE(out.reflexes & kReflexLaserStuck, 0u);
  EXPECT_TRUE(out.quick_stop);
}

TEST(Sentry, IdenticalScansWhileStandingStillAreNotStuck) {
  Sentry sentry;
  hal::SensorSnapshot snap = healthy_snapshot(wall_ahead(5.0));
  for (std::uint32_t k = 0; k < 50; ++k) {
    snap.laser.seq = k + 1;
    EXPECT_EQ(sentry.check(snap, Pose{}, Twist{}, (k + 1) * 20 * kMs).reflexes, 0u);
  }
}

TEST(Sentry, DriveFaultsStopWithQuickStop) {
  for (int variant = 0; variant < 4; ++variant) {
    Sentry sentry;
    hal::SensorSnapshot snap = healthy_snapshot(empty_scan());
    if (variant == 0) snap.wheels[1].fault_flags = hal::kDriveFaultEmcy;
    if (variant == 1) snap.drives_trusted = false;
    if (variant == 2) snap.wheels[0].state = hal::DriveState::kFault;
    if (variant == 3) snap.alive[static_cast<std::size_t>(hal::Device::kRightDrive)] = false;
    const SentryVerdict out = sentry.check(snap, Pose{}, Twist{0.5, 0.0}, kMs);
    EXPECT_TRUE(out.stop) << variant;
    EXPECT_TRUE(out.quick_stop) << variant;
    EXPECT_NE(out.reflexes & kReflexDriveFault, 0u) << variant;
    Reflex a{};
    ASSERT_TRUE(sentry.pop_alert(a));
    EXPECT_EQ(alert_name(a), "device-fault");
  }
}

TEST(Sentry, BatteryCriticalStopsAndAlertsOnce) {
  Sentry sentry;
  hal::SensorSnapshot snap = healthy_snapshot(empty_scan());
  snap.battery.alarms = hal::kBatteryAlarmCriticalSoc;
  for (int k = 1; k <= 5; ++k) {
    snap.laser.seq = static_cast<std::uint32_t>(k);
    const SentryVerdict out = sentry.check(snap, Pose{}, Twist{0.5, 0.0}, k * 20 * kMs);
    EXPECT_TRUE(out.quick_stop);
    EXPECT_NE(out.reflexes & kReflexBattery, 0u);
  }
  EXPECT_EQ(sentry.pending_alerts(), 1u);  // rising edge only
  Reflex a{};
  ASSERT_TRUE(sentry.pop_alert(a));
  EXPECT_EQ(alert_name(a), "battery-critical");
  // A low (not critical) SoC alarm does not stop.
  Sentry calm;
  snap.battery.alarms = hal::kBatteryAlarmLowSoc;
  EXPECT_FALSE(calm.check(snap, Pose{}, Twist{0.5, 0.0}, kMs).stop);
}

TEST(SentryVoluntary, SlowdownProfile) {
  const SentryConfig c;
  EXPECT_DOUBLE_EQ(speed_cap_for_distance(c, 0.0), c.creep_mps);
  EXPECT_DOUBLE_EQ(speed_cap_for_distance(c, c.slow_near_m), c.creep_mps);
  EXPECT_DOUBLE_EQ(speed_cap_for_distance(c, c.slow_far_m), c.v_max_mps);
  EXPECT_DOUBLE_EQ(speed_cap_for_distance(c, 100.0), c.v_max_mps);
  double prev = 0.0;
  for (int k = 0; k <= 40; ++k) {
    const double cap = speed_cap_for_distance(c, 0.1 * k);
    EXPECT_GE(cap, prev);
    prev = cap;
  }
}

TEST(SentryVoluntary, CapsNearAnObstacleKeepingTheCurvature) {
  Sentry sentry;
  hal::SensorSnapshot snap = healthy_snapshot(wall_ahead(1.2));
  const SentryVerdict out = sentry.check(snap, Pose{}, Twist{1.2, 0.0}, kMs);
  ASSERT_FALSE(out.stop);
  EXPECT_EQ(out.cap_reason, Voluntary::kObstacle);
  EXPECT_NEAR(out.command.v_mps, speed_cap_for_distance(sentry.config(), 1.2), 0.02);
  // A curved command keeps omega / v.
  Sentry s2;
  const SentryVerdict curved = s2.check(snap, Pose{}, Twist{1.2, 0.12}, kMs);
  ASSERT_FALSE(curved.stop);
  EXPECT_NEAR(curved.command.omega_rad_s / curved.command.v_mps, 0.1, 1e-9);
}

TEST(SentryVoluntary, DoorwayCap) {
  SentryConfig c;
  c.doors[0] = Segment{5.0, -0.45, 5.0, 0.45};
  c.door_count = 1;
  Sentry sentry(c);
  hal::SensorSnapshot snap = healthy_snapshot(empty_scan());
  EXPECT_EQ(sentry.check(snap, Pose{2.0, 0.0, 0.0}, Twist{1.0, 0.0}, kMs).command.v_mps, 1.0);
  const SentryVerdict near = sentry.check(snap, Pose{4.3, 0.0, 0.0}, Twist{1.0, 0.0}, 2 * kMs);
  EXPECT_EQ(near.cap_reason, Voluntary::kDoor);
  EXPECT_DOUBLE_EQ(near.command.v_mps, c.door_cap_mps);
}

TEST(SentryInhibition, PureFunctionCases) {
  const PersonPreferences ok_person{};
  const CurrentAction dock{ApproachKind::kDock, true, 8.0};
  RobotState good{true, true, true, false, false, 0.1};
  EXPECT_TRUE(inhibition_allowed(ok_person, dock, good, 10.0).allowed);

  RobotState stale = good;
  stale.laser_fresh = false;
  const InhibitDecision d = inhibition_allowed(ok_person, dock, stale, 10.0);
  EXPECT_FALSE(d.allowed);
  EXPECT_EQ(d.reason, "laser stale or stuck");
  RobotState drive = good;
  drive.drives_ok = false;
  EXPECT_FALSE(inhibition_allowed(ok_person, dock, drive, 10.0).allowed);
  RobotState battery = good;
  battery.battery_ok = false;
  EXPECT_FALSE(inhibition_allowed(ok_person, dock, battery, 10.0).allowed);
  EXPECT_FALSE(inhibition_allowed(PersonPreferences{false, 10.0}, dock, good, 10.0).allowed);
  EXPECT_FALSE(inhibition_allowed(ok_person, CurrentAction{ApproachKind::kNone, true, 5.0}, good, 10.0).allowed);
  EXPECT_FALSE(inhibition_allowed(ok_person, CurrentAction{ApproachKind::kDock, true, 11.0}, good, 10.0).allowed);
  EXPECT_FALSE(inhibition_allowed(PersonPreferences{true, 5.0}, dock, good, 10.0).allowed);  // 8 s > person's 5 s
  EXPECT_FALSE(inhibition_allowed(ok_person, CurrentAction{ApproachKind::kDock, false, 5.0}, good, 10.0).allowed);
  RobotState fast = good;
  fast.speed_mps = 1.0;
  EXPECT_FALSE(inhibition_allowed(ok_person, dock, fast, 10.0).allowed);
}

TEST(SentryInhibition, CapExpiryAndLog) {
  const SentryConfig c;
  Sentry sentry(c);
  // The desk 0.10 m ahead: inside the stopping distance even at creep speed.
  hal::SensorSnapshot snap = healthy_snapshot(wall_ahead(0.10));
  std::int64_t t = kMs;
  ASSERT_TRUE(sentry.check(snap, Pose{}, Twist{0.3, 0.0}, t).stop);
  const InhibitDecision d = sentry.request_inhibition(PersonPreferences{}, CurrentAction{ApproachKind::kDock, true, 10.0}, t);
  ASSERT_TRUE(d.allowed);
  EXPECT_TRUE(sentry.inhibited());
  EXPECT_EQ(sentry.inhibit_log().latest().event, InhibitEvent::kGranted);
  std::uint32_t seq = 2;
  for (int k = 0; k < 10; ++k) {
    t += 900 * kMs;
    snap.laser.seq = seq++;
    const SentryVerdict out = sentry.check(snap, Pose{}, Twist{0.3, 0.0}, t);
    ASSERT_FALSE(out.stop) << k;
    EXPECT_LE(out.command.v_mps, c.inhibit_cap_mps + 1e-12);
    EXPECT_TRUE(sentry.inhibited());  // the cap is the lower of creep (0.10) and the inhibition cap
  }
  t += 2000 * kMs;  // past the 10 s
  snap.laser.seq = seq++;
  EXPECT_TRUE(sentry.check(snap, Pose{}, Twist{0.3, 0.0}, t).stop);
  EXPECT_FALSE(sentry.inhibited());
  EXPECT_EQ(sentry.inhibit_log().latest().event, InhibitEvent::kExpired);
  EXPECT_EQ(sentry.inhibit_log().size(), 2u);
}

TEST(SentryInhibition, HardCapAppliesWhileInhibited) {
  const SentryConfig c;
  Sentry sentry(c);
  hal::SensorSnapshot snap = healthy_snapshot(wall_ahead(0.9));
  (void)sentry.check(snap, Pose{}, Twist{}, 0);
  ASSERT_TRUE(sentry.request_inhibition(PersonPreferences{}, CurrentAction{ApproachKind::kApproach, true, 3.0}, 0).allowed);
  snap.laser.seq = 2;
  const SentryVerdict out = sentry.check(snap, Pose{}, Twist{0.6, 0.3}, 20 * kMs);
  ASSERT_FALSE(out.stop);
  EXPECT_EQ(out.cap_reason, Voluntary::kInhibited);
  EXPECT_DOUBLE_EQ(out.command.v_mps, c.inhibit_cap_mps);
  EXPECT_DOUBLE_EQ(out.command.omega_rad_s, 0.3 * c.inhibit_cap_mps / 0.6);
  EXPECT_EQ(sentry.counters().inhibited_cycles, 1u);
}

TEST(SentryInhibition, RefusedOnStaleLaserAndRevokedWhenItGoesStale) {
  Sentry sentry;
  hal::SensorSnapshot snap = healthy_snapshot(empty_scan(1));
  (void)sentry.check(snap, Pose{}, Twist{}, 0);
  (void)sentry.check(snap, Pose{}, Twist{}, 300 * kMs);  // stale now
  const InhibitDecision d = sentry.request_inhibition(PersonPreferences{}, CurrentAction{ApproachKind::kDock, true, 5.0}, 300 * kMs);
  EXPECT_FALSE(d.allowed);
  EXPECT_EQ(sentry.inhibit_log().latest().event, InhibitEvent::kRefused);
  EXPECT_EQ(sentry.inhibit_log().latest().reason, "laser stale or stuck");

  Sentry other;
  snap.laser.seq = 2;
  (void)other.check(snap, Pose{}, Twist{}, 0);
  ASSERT_TRUE(other.request_inhibition(PersonPreferences{}, CurrentAction{ApproachKind::kApproach, true, 5.0}, 0).allowed);
  (void)other.check(snap, Pose{}, Twist{}, 400 * kMs);  // same seq: stale
  EXPECT_FALSE(other.inhibited());
  EXPECT_EQ(other.inhibit_log().latest().event, InhibitEvent::kRevoked);
}

TEST(SentryInhibition, CollisionStillStopsWhileInhibited) {
  Sentry sentry;
  hal::SensorSnapshot snap = healthy_snapshot(empty_scan(1));
  (void)sentry.check(snap, Pose{}, Twist{}, 0);
  ASSERT_TRUE(sentry.request_inhibition(PersonPreferences{}, CurrentAction{ApproachKind::kDock, true, 5.0}, 0).allowed);
  hal::LaserScan s = empty_scan(2);
  add_box(s, 0.70, -0.2, 0.79, 0.2);
  snap.laser = s;
  const SentryVerdict out = sentry.check(snap, Pose{}, Twist{0.1, 0.0}, 20 * kMs);
  EXPECT_NE(out.reflexes & kReflexCollision, 0u);
  EXPECT_TRUE(out.stop);
}

TEST(Sentry, PersonAlertsCountPressesNotCycles) {
  Sentry sentry;
  hal::SensorSnapshot snap = healthy_snapshot(empty_scan());
  std::int64_t t = 0;
  auto cycle = [&](std::uint16_t buttons) {
    snap.joystick.buttons = buttons;
    snap.laser.seq++;
    t += 20 * kMs;
    return sentry.check(snap, Pose{}, Twist{0.5, 0.0}, t);
  };
  EXPECT_TRUE(cycle(hal::kButtonStop).stop);
  EXPECT_TRUE(cycle(hal::kButtonStop).stop);  // held
  EXPECT_FALSE(cycle(0).stop);
  (void)cycle(hal::kButtonHorn);
  (void)cycle(0);
  EXPECT_EQ(sentry.person_alerts(), 2u);
}

TEST(Sentry, OverrideCommand) {
  hal::ActuatorCommand cmd;
  cmd.enable = true;
  cmd.wheels[0].velocity_rad_s = 6.0f;
  cmd.wheels[1].velocity_rad_s = 4.0f;
  SentryVerdict capped;
  capped.command = Twist{0.5, 0.0};
  Sentry::override_command(capped, 1.0, cmd);
  EXPECT_FLOAT_EQ(cmd.wheels[0].velocity_rad_s, 3.0f);
  EXPECT_FLOAT_EQ(cmd.wheels[1].velocity_rad_s, 2.0f);
  SentryVerdict fault;
  fault.stop = true;
  fault.quick_stop = true;
  Sentry::override_command(fault, 1.0, cmd);
  EXPECT_EQ(cmd.wheels[0].velocity_rad_s, 0.0f);
  EXPECT_TRUE(cmd.quick_stop);
}

}  // namespace
}  // namespace marca::agents::sentry

namespace marca::agents::sentry {
namespace {

// A turn on the spot swings the rear half of the footprint, which the front
// laser cannot see, into a wall the map knows: the reflex stops it. Going
// straight, turning away, or no map: no stop.
TEST(SentryGeometry, RearSwingIntoAMappedWallIsStopped) {
  const testing::TestGrid m = testing::wall_grid();
  SentryConfig c;
  c.footprint.front_m = 0.60;
  c.footprint.rear_m = 0.50;
  c.map = &m.grid;
  // Chair facing +x, axle 0.45 m above the wall's face at y = 1.05 (half width 0.35:
  // 0.10 m between its right side and the wall).
  const Pose p{2.0, 1.50, 0.0};
  // Turning left (CCW) on the spot swings the rear to the right, down toward the wall.
  EXPECT_TRUE(rear_swing_blocked(c, p, Twist{0.0, 0.8}));
  // Turning right swings the rear up, away from it... and the front's right
  // side is the laser's to judge, not this check.
  EXPECT_FALSE(rear_swing_blocked(c, p, Twist{0.0, -0.8}));
  EXPECT_FALSE(rear_swing_blocked(c, p, Twist{0.5, 0.0}));  // straight
  const Pose far{2.0, 2.5, 0.0};
  EXPECT_FALSE(rear_swing_blocked(c, far, Twist{0.0, 0.8}));  // room to turn
  c.map = nullptr;
  EXPECT_FALSE(rear_swing_blocked(c, p, Twist{0.0, 0.8}));
  // Through the whole check: the command is stopped and counted.
  c.map = &m.grid;
  Sentry s(c);
  const hal::SensorSnapshot snap = healthy_snapshot(empty_scan());
  const SentryVerdict v = s.check(snap, p, Twist{0.0, 0.8}, 1'000'000'000);
  EXPECT_TRUE(v.stop);
  EXPECT_NE(v.reflexes & kReflexObstacle, 0U);
  EXPECT_EQ(s.counters().rear_swing_stops, 1U);
}

// The doorway a reactive chair collided in (rule-reactive, seed 7, episode
// 14, before the fix): a 1.0 m door in a 0.2 m wall along y = 10, the chair
// just through it and turning left toward the corridor. The jamb's face
// (x = 3.5) met the right side of the footprint 0.05 m ahead of its rear
// corner, between the seven points the check used to sample: the turn went
// on into the frame. The outline is now sampled densely enough that no
// cell corner slips between two samples.
TEST(SentryGeometry, RearSwingCatchesAJambBetweenTheOldSamplePoints) {
  const testing::TestGrid m = testing::doorway_grid();  // the door of the trace
  SentryConfig c;
  c.footprint.front_m = 0.60;
  c.footprint.rear_m = 0.50;
  c.map = &m.grid;
  // 0.1 s before the contact, as the trace had it.
  EXPECT_TRUE(rear_swing_blocked(c, Pose{2.9855, 10.3352, 1.9096}, Twist{0.176, 0.8}));
  // The same turn in the middle of the corridor, and the turn away: free.
  EXPECT_FALSE(rear_swing_blocked(c, Pose{3.0, 11.0, 1.9096}, Twist{0.176, 0.8}));
  EXPECT_FALSE(rear_swing_blocked(c, Pose{3.0, 10.3, 1.5708}, Twist{0.0, 0.0}));
  // A turn about a far ICR (a wide arc) is still bounded and still sees the jamb.
  EXPECT_TRUE(rear_swing_blocked(c, Pose{2.9855, 10.3352, 1.9096}, Twist{1.0, 0.2}));
}

// A person the chair drove past and who stopped beside its rear: the laser
// saw them, then lost them behind its field of view. The Sentry remembers
// where, and a turn that would swing the rear into them is stopped; the turn
// away is not; without the memory (and no map) nothing would stop it; driving
// on forgets them.
TEST(SentryMemory, APersonWhoLeftTheViewBesideTheRearBlocksTheTurnTowardThem) {
  SentryConfig c;
  c.footprint.front_m = 0.60;
  c.footprint.rear_m = 0.50;
  // The person, a 0.4 m square in the world frame, left of the final pose's rear.
  constexpr double kX0 = -0.75, kY0 = 0.45, kX1 = -0.35, kY1 = 0.85;
  const auto drive_past = [&](Sentry& s, double to_x, std::uint32_t& seq, std::int64_t& t) {
    for (double x = -1.5; x <= to_x + 1e-9; x += 0.05) {
      hal::LaserScan scan = empty_scan(++seq);
      add_box(scan, kX0 - x, kY0, kX1 - x, kY1);  // the chair faces +x: a shift only
      hal::SensorSnapshot snap = healthy_snapshot(scan);
      t += 50 * kMs;
      (void)s.check(snap, Pose{x, 0.0, 0.0}, Twist{0.3, 0.0}, t);
    }
  };
  std::uint32_t seq = 0;
  std::int64_t t = 1'000'000'000;
  Sentry s(c);
  drive_past(s, 0.0, seq, t);
  ASSERT_GT(s.memory().size(), 0U) << "the person's returns left the view and were kept";
  const Pose here{0.0, 0.0, 0.0};
  EXPECT_TRUE(memory_swing_blocked(c, s.memory(), here, Twist{0.0, -0.8}))
      << "turning right on the spot swings the rear-left corner into the person";
  EXPECT_FALSE(memory_swing_blocked(c, s.memory(), here, Twist{0.0, 0.8})) << "turning left swings it away";
  EXPECT_FALSE(memory_swing_blocked(c, s.memory(), here, Twist{0.4, 0.0})) << "ahead is the laser's to judge";
  // Through the whole check, on the next scan (the person is still there).
  hal::LaserScan scan = empty_scan(++seq);
  add_box(scan, kX0, kY0, kX1, kY1);
  t += 50 * kMs;
  const SentryVerdict v = s.check(healthy_snapshot(scan), here, Twist{0.0, -0.8}, t);
  EXPECT_TRUE(v.stop);
  EXPECT_NE(v.reflexes & kReflexObstacle, 0U);
  EXPECT_EQ(s.counters().memory_stops, 1U);

  // The same drive without the memory: the turn would go ahead.
  SentryConfig off = c;
  off.remember_returns = false;
  Sentry blind(off);
  seq = 0;
  drive_past(blind, 0.0, seq, t);
  EXPECT_EQ(blind.memory().size(), 0U);
  scan = empty_scan(++seq);
  add_box(scan, kX0, kY0, kX1, kY1);
  t += 50 * kMs;
  EXPECT_FALSE(blind.check(healthy_snapshot(scan), here, Twist{0.0, -0.8}, t).stop);

  // Driving on: the person falls farther than memory_radius_m behind and is forgotten.
  Sentry on(c);
  seq = 0;
  drive_past(on, 1.5, seq, t);
  EXPECT_EQ(on.memory().size(), 0U);
  EXPECT_FALSE(memory_swing_blocked(c, on.memory(), Pose{1.5, 0.0, 0.0}, Twist{0.0, -0.8}));
}

// A remembered point that comes back into view is the scan's again, and one
// the chair now covers is stale (nothing stands inside the chair).
TEST(SentryMemory, WhatIsInViewAgainOrUnderTheChairIsForgotten) {
  SentryConfig c;
  c.footprint.front_m = 0.60;
  c.footprint.rear_m = 0.50;
  const hal::LaserScan scan = empty_scan();
  // Behind the laser (blind) and in front of it (in view).
  EXPECT_FALSE(in_laser_view(c, scan, Pose{}, -0.6, 0.6));
  EXPECT_TRUE(in_laser_view(c, scan, Pose{}, 1.0, 0.2));
  // Turned by pi, the same world point is ahead.
  EXPECT_TRUE(in_laser_view(c, scan, Pose{0.0, 0.0, 3.14159}, -0.6, 0.2));
  // Hidden behind a nearer return on its beam.
  hal::LaserScan wall = empty_scan();
  add_box(wall, 0.8, -1.0, 0.9, 1.0);
  EXPECT_FALSE(in_laser_view(c, wall, Pose{}, 2.0, 0.0));

  ObstacleMemory m;
  hal::LaserScan person = empty_scan(1);
  add_box(person, -0.35, 0.45, -0.05, 0.75);  // beside the laser's edge of view
  m.update(c, person, Pose{}, 1);
  EXPECT_EQ(m.size(), 0U) << "still in view: the scan has it";
  // Turn right by 0.4 rad: the returns near the left edge leave the view.
  m.update(c, empty_scan(2), Pose{0.0, 0.0, -0.4}, 2);
  ASSERT_GT(m.size(), 0U);
  // Turn back: in view again, forgotten.
  m.update(c, empty_scan(3), Pose{0.0, 0.0, 0.0}, 3);
  EXPECT_EQ(m.size(), 0U);
}

}  // namespace
}  // namespace marca::agents::sentry
