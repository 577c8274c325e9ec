// CanHal against scripted fake devices on a VirtualBus: bring-up, the snapshot,
// commands, and every bad-input and fault case with its defined state (fault
// flags, counters, a readable reason). Whenever the HAL can no longer trust its
// view of the drives, the next RPDO1 controlwords must command quick stop.
// The human channel: replies/commands into the snapshot (bounded per cycle,
// the rest next cycle), prompts out, also while stopped and with a full backlog.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "fake_devices.hpp"
#include "marca/hal/canhal/can_hal.hpp"

namespace {

using namespace canhal_test;
using marca::hal::ActuatorCommand;
using marca::hal::BusState;
using marca::hal::Device;
using marca::hal::DriveState;
using marca::hal::HalStatus;
using marca::hal::LifecycleState;
using marca::hal::SensorSnapshot;
using marca::hal::canhal::CanHal;
using marca::hal::canhal::DeviceLayout;
using marca::hal::canhal::HalCause;

constexpr std::uint16_t kQuickStopCw = co::cia402::kCmdQuickStop;

bool contains(std::string_view hay, std::string_view needle) {
  return hay.find(needle) != std::string_view::npos;
}

// A node that is not on the configured bus: sends whatever the test gives it.
class Rogue final : public FakeNode {
 public:
  Rogue() : FakeNode(9, 100) { booted_ = false; }
};

struct Rig {
  explicit Rig(const DeviceLayout& l = DeviceLayout::wheelchair(), bool fd = true)
      : layout(l), bench(l, fd), hal(bench.port(), bench.clock, l) {
    rogue.attach(bench.bus, fd);
  }

  DeviceLayout layout;
  Bench bench;
  CanHal hal;
  Rogue rogue;
  SensorSnapshot snap{};
  ActuatorCommand cmd{};
  HalStatus read_status{HalStatus::kOk};
  HalStatus write_status{HalStatus::kOk};
  std::int64_t period_ms = 10;

  bool bring_up() {
    return hal.init().ok && hal.configure().ok && hal.activate().ok;
  }
  void cycle() {
    const std::int64_t now = bench.clock.now_ns();
    read_status = hal.read(now, snap);
    write_status = hal.write(now, cmd);
    rogue.step(now);
    bench.sleep_ms(period_ms);
  }
  void cycles(int n) {
    for (int i = 0; i < n; ++i) cycle();
  }
  template <typename Pred>
  bool cycle_until(Pred p, int max = 500) {
    for (int i = 0; i < max && !p(); ++i) cycle();
    return p();
  }
  bool enable() {
    if (!bring_up()) return false;
    cmd.enable = true;
    return cycle_until([&] {
      return snap.wheels[0].state == DriveState::kOperationEnabled &&
             snap.wheels[1].state == DriveState::kOperationEnabled;
    });
  }
  bool trusted() const { return snap.drives_trusted; }

  // After a trust loss: every RPDO1 each drive receives from now on commands quick stop.
  void expect_quick_stop_next(int cycles_to_run = 5) {
    const std::uint64_t l0 = bench.left.rpdo_count;
    const std::uint64_t r0 = bench.right.rpdo_count;
    cycles(cycles_to_run);
    for (FakeDrive* d : {&bench.left, &bench.right}) {
      const std::uint64_t from = d == &bench.left ? l0 : r0;
      ASSERT_GT(d->rpdo_count, from) << "drive " << int(d->id()) << " got no RPDO1";
      for (std::uint64_t k = from; k < d->rpdo_count; ++k) {
        EXPECT_EQ(d->controlword_at(k), kQuickStopCw) << "drive " << int(d->id()) << " RPDO #" << k;
      }
    }
  }
};

// ---------------------------------------------------------------------------

TEST(CanHal, BringsUpTheBusAndFillsTheSnapshot) {
  Rig r;
  ASSERT_TRUE(r.hal.init().ok);
  const auto c = r.hal.configure();
  ASSERT_TRUE(c.ok) << c.reason;
  EXPECT_TRUE(contains(c.reason, "5 nodes booted, 2 drives configured")) << c.reason;
  EXPECT_EQ(r.hal.state(), LifecycleState::kInactive);
  // The SDO sequence really reached the drive's dictionary.
  EXPECT_EQ(r.bench.left.od_value(0x1017, 0), 100u);
  EXPECT_EQ(r.bench.left.od_value(0x6060, 0), 3u);
  ASSERT_TRUE(r.hal.activate().ok);
  r.cmd.enable = true;
  ASSERT_TRUE(r.cycle_until([&] { return r.snap.wheels[1].state == DriveState::kOperationEnabled; }));
  r.cycles(30);  // a laser scan every 100 ms
  EXPECT_EQ(r.read_status, HalStatus::kOk) << r.hal.reason();
  EXPECT_EQ(r.hal.cause(), HalCause::kNone);
  EXPECT_EQ(r.hal.reason(), "ok");
  for (bool a : r.snap.alive) EXPECT_TRUE(a);
  EXPECT_TRUE(r.snap.bus_ok);
  EXPECT_TRUE(r.snap.drives_trusted);
  EXPECT_GT(r.snap.laser.stamp_ns, 0);
  EXPECT_EQ(r.snap.laser.beam_count, 541);
  EXPECT_NEAR(r.snap.laser.ranges_m[100], 5.0f, 1e-3f);
  EXPECT_NEAR(r.snap.battery.voltage_v, 25.2f, 0.01f);
  EXPECT_TRUE(r.snap.joystick.deadman);
  EXPECT_EQ(r.hal.counters().tx_backlog_overflow, 0u);
  EXPECT_EQ(r.bench.left.nmt(), co::NmtState::kOperational);
}

TEST(CanHal, WheelVelocitiesGoOutAndComeBackInRadPerSecond) {
  DeviceLayout l = DeviceLayout::wheelchair();
  l.drive_inverted[1] = true;  // the right motor is mounted mirrored
  Rig r(l);
  ASSERT_TRUE(r.enable());
  r.cmd.wheels[0].velocity_rad_s = 1.5f;
  r.cmd.wheels[1].velocity_rad_s = 2.0f;
  r.cycles(10);
  EXPECT_EQ(r.bench.left.target, 1500);
  EXPECT_EQ(r.bench.right.target, -2000);  // inverted on the wire
  EXPECT_NEAR(r.snap.wheels[0].velocity_rad_s, 1.5f, 1e-3f);
  EXPECT_NEAR(r.snap.wheels[1].velocity_rad_s, 2.0f, 1e-3f);  // "+ = forward" again
  const double p0 = r.snap.wheels[0].position_rad;
  r.cycles(100);  // 1 s
  EXPECT_NEAR(r.snap.wheels[0].position_rad - p0, 1.5, 0.05);
}

TEST(CanHal, OutOfRangeOrNanVelocityStopsBothWheelsAndIsCounted) {
  Rig r;
  ASSERT_TRUE(r.enable());
  r.cmd.wheels[0].velocity_rad_s = 1.0f;
  r.cmd.wheels[1].velocity_rad_s = 1.0f;
  r.cycles(5);
  ASSERT_EQ(r.bench.left.target, 1000);
  r.cmd.wheels[1].velocity_rad_s = 500.0f;  // beyond max_velocity_rad_s (20)
  r.cycles(5);
  EXPECT_EQ(r.bench.left.target, 0);
  EXPECT_EQ(r.bench.right.target, 0);
  EXPECT_GE(r.hal.counters().velocity_rejected, 1u);
  EXPECT_TRUE(contains(r.hal.last_reject(), "beyond")) << r.hal.last_reject();
  r.cmd.wheels[1].velocity_rad_s = std::numeric_limits<float>::quiet_NaN();
  r.cycles(3);
  EXPECT_EQ(r.bench.right.target, 0);
  EXPECT_TRUE(r.snap.drives_trusted);  // a bad command is refused, not a reason to distrust
}

TEST(CanHal, WrongDlcDeviceFramesAreRejectedAndChangeNothing) {
  Rig r;
  ASSERT_TRUE(r.enable());
  r.cycles(20);
  const float v0 = r.snap.battery.voltage_v;
  r.bench.joystick.sending = false;  // only the rogue's frame below
  CanFrame js = co::make_frame(0x185, 6);  // joystick frame must be 8 bytes
  js.data[0] = 0xFF;
  js.data[1] = 0x7F;
  CanFrame bms = co::make_frame(0x184, 3);  // BMS status must be 8 bytes
  r.rogue.send(js);
  r.rogue.send(bms);
  r.cycles(2);
  EXPECT_GE(r.hal.joystick().rejects().count(dev::Reject::kWrongDlc), 1u);
  EXPECT_GE(r.hal.bms().rejects().count(dev::Reject::kWrongDlc), 1u);
  EXPECT_EQ(r.snap.joystick.x, 0.0f);
  EXPECT_EQ(r.snap.battery.voltage_v, v0);
  EXPECT_TRUE(r.snap.drives_trusted);
}

TEST(CanHal, OutOfRangeDeviceValuesAreRejected) {
  Rig r;
  ASSERT_TRUE(r.enable());
  r.cycles(20);
  const float v0 = r.snap.battery.voltage_v;
  CanFrame bms = co::make_frame(0x184, 8);
  bms.data[0] = 0xFF;  // 655.35 V: beyond the 80 V range
  bms.data[1] = 0xFF;
  bms.data[7] = 0x55;
  r.rogue.send(bms);
  CanFrame alarm = co::make_frame(0x284, 4);
  alarm.data[3] = 0x80;  // an undefined alarm bit
  r.rogue.send(alarm);
  r.cycles(2);
  EXPECT_GE(r.hal.bms().rejects().total, 2u);
  EXPECT_EQ(r.snap.battery.voltage_v, v0);
  EXPECT_EQ(r.snap.battery.alarms, 0u);
  EXPECT_TRUE(contains(r.hal.last_reject(), "BMS")) << r.hal.last_reject();
}

TEST(CanHal, UnknownIdsAndForeignFormatsAreCountedNotApplied) {
  Rig r;
  ASSERT_TRUE(r.enable());
  const auto before = r.hal.master().counters();
  CanFrame ext = co::make_frame(0x12345678, 8);
  ext.flags = CanFrame::kExtended;
  r.rogue.send(ext);
  r.rogue.send(co::make_frame(0x7E5, 8));  // LSS: not in the predefined set
  CanFrame rtr = co::make_frame(0x701, 0);
  rtr.flags = CanFrame::kRtr;
  r.rogue.send(rtr);
  r.cycles(3);
  const auto& after = r.hal.master().counters();
  EXPECT_GE(after.rejected_format, before.rejected_format + 2);
  EXPECT_EQ(after.rejected_unknown_id, before.rejected_unknown_id + 1);
  EXPECT_TRUE(r.snap.drives_trusted);
  EXPECT_EQ(r.read_status, HalStatus::kOk) << r.hal.reason();
}

TEST(CanHal, FramesFromAnUnexpectedNodeIdAreRejected) {
  Rig r;
  ASSERT_TRUE(r.enable());
  const auto before = r.hal.master().counters().rejected_unexpected_node;
  r.rogue.send(co::encode_heartbeat(9, co::NmtState::kOperational));
  CanFrame js = co::make_frame(0x186, 8);  // a joystick-shaped frame from node 6
  r.rogue.send(js);
  r.cycles(2);
  EXPECT_EQ(r.hal.master().counters().rejected_unexpected_node, before + 2);
  EXPECT_TRUE(contains(r.hal.master().last_reject().view(), "not on the configured bus"));
  EXPECT_TRUE(r.snap.alive[static_cast<std::size_t>(Device::kJoystick)]);
}

TEST(CanHal, TornLaserScanIsDroppedAndTheNextOneAccepted) {
  Rig r;
  ASSERT_TRUE(r.enable());
  r.cycles(30);
  const auto scans = r.hal.counters().laser_scans;
  ASSERT_GT(scans, 0u);
  r.bench.laser.drop_one_segment = true;
  r.cycles(15);  // the torn scan, then a good one
  EXPECT_GE(r.hal.laser().rejects().count(dev::Reject::kTornScan), 1u);
  r.cycles(15);
  EXPECT_GE(r.hal.counters().laser_scans, scans + 1);
  EXPECT_TRUE(r.snap.alive[static_cast<std::size_t>(Device::kLaser)]);
}

TEST(CanHal, LaserThatStopsScanningIsReportedDeadWithAReason) {
  Rig r;
  ASSERT_TRUE(r.enable());
  r.cycles(30);
  r.bench.laser.scanning = false;  // heartbeat goes on, data stops
  r.cycles(40);
  EXPECT_FALSE(r.snap.alive[static_cast<std::size_t>(Device::kLaser)]);
  EXPECT_EQ(r.hal.cause(), HalCause::kDeviceDead);
  EXPECT_EQ(r.read_status, HalStatus::kDegraded);
  EXPECT_TRUE(contains(r.hal.reason(), "laser")) << r.hal.reason();
  EXPECT_TRUE(contains(r.hal.reason(), "stale")) << r.hal.reason();
  EXPECT_TRUE(r.snap.drives_trusted);  // the laser is not a drive
}

TEST(CanHal, SdoAbortDuringConfigureFailsWithNodeObjectAndAbortText) {
  Rig r;
  r.bench.left.abort_index = 0x1600;
  ASSERT_TRUE(r.hal.init().ok);
  const auto c = r.hal.configure();
  EXPECT_FALSE(c.ok);
  EXPECT_TRUE(contains(c.reason, "left drive")) << c.reason;
  EXPECT_TRUE(contains(c.reason, "0x1600")) << c.reason;
  EXPECT_TRUE(contains(c.reason, "0x06090030")) << c.reason;
  EXPECT_EQ(r.hal.state(), LifecycleState::kUnconfigured);
  EXPECT_EQ(r.hal.cause(), HalCause::kConfigFailed);
  EXPECT_FALSE(r.hal.activate().ok);
  SensorSnapshot s{};
  EXPECT_EQ(r.hal.read(r.bench.clock.now_ns(), s), HalStatus::kError);
  EXPECT_FALSE(s.drives_trusted);
  EXPECT_EQ(r.hal.write(r.bench.clock.now_ns(), ActuatorCommand{}), HalStatus::kError);
}

TEST(CanHal, SdoTimeoutDuringConfigureFails) {
  Rig r;
  r.bench.right.answer_sdo = false;
  ASSERT_TRUE(r.hal.init().ok);
  const auto c = r.hal.configure();
  EXPECT_FALSE(c.ok);
  EXPECT_TRUE(contains(c.reason, "right drive")) << c.reason;
  EXPECT_TRUE(contains(c.reason, "no SDO response")) << c.reason;
}

TEST(CanHal, NodeThatNeverBootsFailsConfigureByItsDeadline) {
  Rig r;
  r.bench.bms.ignore_reset = true;
  ASSERT_TRUE(r.hal.init().ok);
  const std::int64_t t0 = r.bench.clock.now_ns();
  const auto c = r.hal.configure();
  EXPECT_FALSE(c.ok);
  EXPECT_TRUE(contains(c.reason, "BMS")) << c.reason;
  EXPECT_TRUE(contains(c.reason, "did not boot within 2000 ms")) << c.reason;
  EXPECT_LE(r.bench.clock.now_ns() - t0, 2'200 * kMs);  // bounded by the boot timeout
}

TEST(CanHal, AbsentDeviceIsNotWaitedFor) {
  DeviceLayout l = DeviceLayout::wheelchair();
  l.node(Device::kLaser).present = false;
  Rig r(l);
  r.bench.laser.mute = true;
  ASSERT_TRUE(r.enable());
  r.cycles(20);
  EXPECT_FALSE(r.snap.alive[static_cast<std::size_t>(Device::kLaser)]);
  EXPECT_EQ(r.hal.cause(), HalCause::kNone) << r.hal.reason();
}

TEST(CanHal, DriveHeartbeatTimeoutLosesTrustAndQuickStops) {
  Rig r;
  ASSERT_TRUE(r.enable());
  r.cmd.wheels[0].velocity_rad_s = 1.0f;
  r.cmd.wheels[1].velocity_rad_s = 1.0f;
  r.cycles(10);
  r.bench.left.heartbeat = false;
  ASSERT_TRUE(r.cycle_until([&] { return !r.trusted(); }, 60));
  EXPECT_EQ(r.hal.cause(), HalCause::kDrivesUntrusted);
  EXPECT_TRUE(contains(r.hal.reason(), "heartbeat lost")) << r.hal.reason();
  EXPECT_TRUE(contains(r.hal.reason(), "left drive")) << r.hal.reason();
  EXPECT_NE(r.snap.wheels[0].fault_flags & marca::hal::kDriveFaultHeartbeat, 0u);
  EXPECT_EQ(r.hal.counters().trust_losses, 1u);
  r.expect_quick_stop_next();
  EXPECT_EQ(r.bench.left.target, 0);
  EXPECT_EQ(r.bench.right.target, 0);
  // Events reach a logger with the same reason.
  co::Event e{};
  bool saw = false;
  while (r.hal.poll_event(e)) saw = saw || e.kind == co::EventKind::kTrustLost;
  EXPECT_TRUE(saw);
}

TEST(CanHal, StaleTpdoLosesTrustAndQuickStops) {
  Rig r;
  ASSERT_TRUE(r.enable());
  r.bench.right.send_tpdo1 = false;
  ASSERT_TRUE(r.cycle_until([&] { return !r.trusted(); }, 30));
  EXPECT_TRUE(contains(r.hal.reason(), "TPDO1 stale")) << r.hal.reason();
  EXPECT_NE(r.snap.wheels[1].fault_flags & marca::hal::kDriveFaultStalePdo, 0u);
  r.expect_quick_stop_next();
}

TEST(CanHal, RepeatedWrongDlcFromADriveLosesTrust) {
  Rig r;
  ASSERT_TRUE(r.enable());
  r.bench.left.tpdo1_len = 4;
  ASSERT_TRUE(r.cycle_until([&] { return !r.trusted(); }, 30));
  EXPECT_GE(r.hal.master().counters().rejected_length, 5u);
  EXPECT_TRUE(contains(r.hal.reason(), "bad PDOs in a row")) << r.hal.reason();
  r.expect_quick_stop_next();
}

TEST(CanHal, ImplausibleDriveVelocityIsRejectedThenLosesTrust) {
  Rig r;
  ASSERT_TRUE(r.enable());
  r.bench.right.tpdo1_velocity_override = 1'000'000;  // 1000 rad/s
  ASSERT_TRUE(r.cycle_until([&] { return !r.trusted(); }, 30));
  EXPECT_GE(r.hal.master().counters().rejected_value, 5u);
  EXPECT_LT(std::fabs(r.snap.wheels[1].velocity_rad_s), 40.0f);  // never applied
  r.expect_quick_stop_next();
}

TEST(CanHal, EmcyIsSurfacedAndADriveFaultQuickStops) {
  Rig r;
  ASSERT_TRUE(r.enable());
  r.bench.left.emcy(0x2310, 0x03);  // continuous over-current
  r.cycles(2);
  EXPECT_EQ(r.snap.wheels[0].last_emcy_code, 0x2310);
  EXPECT_NE(r.snap.wheels[0].fault_flags & marca::hal::kDriveFaultEmcy, 0u);
  r.bench.left.inject_fault();
  ASSERT_TRUE(r.cycle_until([&] { return !r.trusted(); }, 60));
  EXPECT_EQ(r.snap.wheels[0].state, DriveState::kFault);
  EXPECT_NE(r.snap.wheels[0].fault_flags & marca::hal::kDriveFaultState, 0u);
  r.expect_quick_stop_next();
  r.bench.left.emcy(0x0000, 0x00);  // error reset
  r.cycles(2);
  EXPECT_EQ(r.snap.wheels[0].last_emcy_code, 0);
  EXPECT_EQ(r.snap.wheels[0].fault_flags & marca::hal::kDriveFaultEmcy, 0u);
}

TEST(CanHal, DriveRebootWhileRunningLosesTrust) {
  Rig r;
  ASSERT_TRUE(r.enable());
  r.bench.right.reboot(r.bench.clock.now_ns());
  ASSERT_TRUE(r.cycle_until([&] { return !r.trusted(); }, 10));
  EXPECT_TRUE(contains(r.hal.reason(), "rebooted")) << r.hal.reason();
  // The rebooted drive is pre-operational and ignores RPDOs; the other one must stop.
  const std::uint64_t l0 = r.bench.left.rpdo_count;
  r.cycles(5);
  ASSERT_GT(r.bench.left.rpdo_count, l0);
  for (std::uint64_t k = l0; k < r.bench.left.rpdo_count; ++k) {
    EXPECT_EQ(r.bench.left.controlword_at(k), kQuickStopCw);
  }
}

TEST(CanHal, ErrorPassiveIsReportedAndRecovers) {
  Rig r;
  ASSERT_TRUE(r.enable());
  r.bench.bus.set_corrupt_probability(1.0);
  ASSERT_TRUE(r.cycle_until([&] { return r.bench.port().bus_state() == BusState::kErrorPassive; }, 50));
  r.bench.bus.set_corrupt_probability(0.0);
  r.cycle();
  EXPECT_FALSE(r.snap.bus_ok);
  EXPECT_NE(r.read_status, HalStatus::kOk);
  EXPECT_NE(r.hal.cause(), HalCause::kNone);
  // Lost frames made the drives' data stale: that is a trust loss with quick stop.
  if (!r.trusted()) r.expect_quick_stop_next();
  ASSERT_TRUE(r.cycle_until([&] { return r.bench.port().bus_state() == BusState::kErrorActive; }, 3000));
  r.cycle();
  EXPECT_TRUE(r.snap.bus_ok);
}

TEST(CanHal, BusOffKeepsFramesQuickStopsOnRecoveryAndCanReEnable) {
  Rig r;
  ASSERT_TRUE(r.enable());
  r.cmd.wheels[0].velocity_rad_s = 1.0f;
  r.cmd.wheels[1].velocity_rad_s = 1.0f;
  r.cycles(5);
  r.bench.bus.force_bus_off(r.bench.port());
  r.cycles(3);
  EXPECT_EQ(r.read_status, HalStatus::kError);
  EXPECT_EQ(r.hal.cause(), HalCause::kBusOff);
  EXPECT_TRUE(contains(r.hal.reason(), "bus-off")) << r.hal.reason();
  EXPECT_FALSE(r.snap.bus_ok);
  EXPECT_FALSE(r.snap.drives_trusted);
  EXPECT_EQ(r.hal.counters().bus_off_events, 1u);
  EXPECT_GT(r.hal.counters().tx_bus_off, 0u);
  EXPECT_GT(r.hal.tx_backlog(), 0u);  // kept, not dropped
  EXPECT_LE(r.hal.tx_backlog(), marca::hal::canhal::kTxBacklogDepth);
  EXPECT_GT(r.hal.counters().tx_superseded, 0u);  // one RPDO1 per drive, the newest
  const std::uint64_t l0 = r.bench.left.rpdo_count;
  const std::uint64_t r0 = r.bench.right.rpdo_count;
  r.bench.bus.recover(r.bench.port());
  r.cycles(5);
  ASSERT_GT(r.bench.left.rpdo_count, l0);
  ASSERT_GT(r.bench.right.rpdo_count, r0);
  EXPECT_EQ(r.bench.left.controlword_at(l0), kQuickStopCw);  // the very first one after the bus is back
  EXPECT_EQ(r.bench.right.controlword_at(r0), kQuickStopCw);
  EXPECT_GT(r.hal.counters().tx_retried, 0u);
  EXPECT_EQ(r.hal.tx_backlog(), 0u);
  EXPECT_EQ(r.bench.left.target, 0);
  // An explicit re-enable (falling then rising edge) clears the trust loss now that frames flow.
  r.cmd.enable = false;
  r.cycles(2);
  r.cmd.enable = true;
  ASSERT_TRUE(r.cycle_until([&] {
    return r.trusted() && r.snap.wheels[0].state == DriveState::kOperationEnabled &&
           r.snap.wheels[1].state == DriveState::kOperationEnabled;
  }, 100)) << r.hal.reason() << " / " << r.hal.last_reject();
  r.cycles(5);
  EXPECT_EQ(r.bench.left.target, 1000);
}

TEST(CanHal, EnableWhileTheCauseRemainsIsRefusedWithReason) {
  Rig r;
  ASSERT_TRUE(r.enable());
  r.bench.left.heartbeat = false;
  ASSERT_TRUE(r.cycle_until([&] { return !r.trusted(); }, 60));
  r.cmd.enable = false;
  r.cycles(2);
  r.cmd.enable = true;
  r.cycles(3);
  EXPECT_FALSE(r.trusted());
  EXPECT_GE(r.hal.counters().enable_refused, 1u);
  EXPECT_TRUE(contains(r.hal.last_reject(), "enable refused")) << r.hal.last_reject();
  r.expect_quick_stop_next();
}

TEST(CanHal, FullTxQueueIsRetriedNextCycleSafetyFramesFirst) {
  Rig r;
  ASSERT_TRUE(r.enable());
  // The wire stops (no arbitration rounds): the port's TX queue fills up.
  r.bench.frozen = true;
  for (int i = 0; i < 20; ++i) {
    const std::int64_t now = r.bench.clock.now_ns();
    r.read_status = r.hal.read(now, r.snap);
    r.write_status = r.hal.write(now, r.cmd);
    r.bench.clock.advance_by(10 * kMs);  // time moves, the bus does not
  }
  EXPECT_GT(r.hal.counters().tx_queue_full, 0u);
  EXPECT_GT(r.hal.tx_backlog(), 0u);
  EXPECT_LE(r.hal.tx_backlog(), marca::hal::canhal::kTxBacklogDepth);
  EXPECT_EQ(r.write_status, HalStatus::kDegraded);
  EXPECT_FALSE(r.trusted());  // no TPDOs for 200 ms
  r.bench.frozen = false;
  const std::uint64_t l0 = r.bench.left.rpdo_count;
  r.cycles(3);
  // The port's own queue drains first (frames queued before the freeze), then the
  // backlog, safety frames first: the newest RPDO1s are quick stops.
  ASSERT_GT(r.bench.left.rpdo_count, l0);
  EXPECT_GT(r.hal.counters().tx_retried, 0u);
  r.expect_quick_stop_next();
  EXPECT_EQ(r.hal.counters().tx_backlog_overflow, 0u);
}

TEST(CanHal, FloodBeyondTheBudgetIsCountedAndCaughtUp) {
  DeviceLayout l = DeviceLayout::wheelchair();
  l.rx_budget_frames = 32;
  Rig r(l);
  ASSERT_TRUE(r.enable());
  r.cycles(10);
  const auto unknown0 = r.hal.master().counters().rejected_unknown_id;
  for (int i = 0; i < 90; ++i) r.rogue.send(co::make_frame(0x7E5, 8));
  r.rogue.step(r.bench.clock.now_ns());
  r.bench.sleep_ms(5);  // the burst lands in the controller's receive queue
  r.cycle();
  EXPECT_GE(r.hal.counters().rx_budget_hits, 1u);
  EXPECT_EQ(r.hal.cause(), HalCause::kRxFlood);
  EXPECT_EQ(r.read_status, HalStatus::kDegraded);
  EXPECT_TRUE(contains(r.hal.reason(), "32 frames")) << r.hal.reason();
  r.cycles(10);
  const auto hits = r.hal.counters().rx_budget_hits;
  r.cycles(10);
  EXPECT_EQ(r.hal.counters().rx_budget_hits, hits);  // caught up
  EXPECT_EQ(r.hal.master().counters().rejected_unknown_id, unknown0 + 90);  // every frame seen
  EXPECT_EQ(r.bench.port().counters().rx_overflow, 0u);
  EXPECT_TRUE(r.trusted());  // responsive throughout: no TPDO went stale
  EXPECT_EQ(r.read_status, HalStatus::kOk) << r.hal.reason();
}

TEST(CanHal, RandomFramesNeverCorruptTheSnapshot) {
  Rig r;
  ASSERT_TRUE(r.enable());
  std::uint64_t x = 0x9E3779B97F4A7C15ull;  // xorshift: deterministic, replays exactly
  auto next = [&x] {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    return x;
  };
  for (int cycle = 0; cycle < 400; ++cycle) {
    for (int k = 0; k < 40; ++k) {
      CanFrame f{};
      const std::uint64_t v = next();
      f.id = static_cast<std::uint32_t>(v & 0x7FF);
      f.flags = static_cast<std::uint8_t>((v >> 11) & 0x0F) & ~CanFrame::kBrs;
      if ((f.flags & CanFrame::kExtended) != 0) f.id = static_cast<std::uint32_t>(v >> 20) & 0x1FFFFFFF;
      if ((f.flags & CanFrame::kFd) != 0) f.flags &= ~CanFrame::kRtr;
      const std::uint8_t len = static_cast<std::uint8_t>((v >> 16) % 65);
      f.len = f.is_fd() ? marca::hal::fd_len_for(len) : static_cast<std::uint8_t>(len % 9);
      for (std::uint8_t i = 0; i < f.len; ++i) f.data[i] = static_cast<std::uint8_t>(next());
      r.rogue.send(f);
    }
    r.cycle();
    for (const auto& w : r.snap.wheels) {
      ASSERT_TRUE(std::isfinite(w.velocity_rad_s));
      ASSERT_LE(std::fabs(w.velocity_rad_s), 40.0f);
      ASSERT_TRUE(std::isfinite(w.position_rad));
    }
    ASSERT_LE(std::fabs(r.snap.joystick.x), 1.0f);
    ASSERT_LE(std::fabs(r.snap.joystick.y), 1.0f);
    ASSERT_LE(r.snap.battery.voltage_v, 80.0f);
    ASSERT_LE(r.snap.battery.state_of_charge_pct, 100.0f);
    ASSERT_LE(r.snap.laser.beam_count, marca::hal::LaserScan::kMaxBeams);
  }
  const auto& m = r.hal.master().counters();
  EXPECT_GT(m.rejected_format + m.rejected_length + m.rejected_unknown_id + m.rejected_unexpected_node +
                m.rejected_unexpected + m.rejected_value,
            1000u);
  // Random frames on the drives' ids may well cost the trust: then it must quick-stop.
  if (!r.trusted()) r.expect_quick_stop_next();
  EXPECT_FALSE(r.hal.reason().empty());
}

TEST(CanHal, ClassicLaserProfileOnAClassicBus) {
  DeviceLayout l = DeviceLayout::wheelchair();
  l.laser = dev::LaserConfig::nominal_classic();
  Rig r(l, /*fd=*/false);
  ASSERT_TRUE(r.enable()) << r.hal.reason();
  r.cycles(30);
  EXPECT_GT(r.hal.counters().laser_scans, 0u);
  EXPECT_EQ(r.snap.laser.beam_count, 136);
  EXPECT_TRUE(r.snap.alive[static_cast<std::size_t>(Device::kLaser)]);
}

TEST(CanHal, FdLaserOnAClassicPortIsRefusedAtInit) {
  Rig r(DeviceLayout::wheelchair(), /*fd=*/false);
  const auto i = r.hal.init();
  EXPECT_FALSE(i.ok);
  EXPECT_TRUE(contains(i.reason, "FD")) << i.reason;
}

TEST(CanHal, InvalidLayoutIsRefusedWithTheField) {
  DeviceLayout l = DeviceLayout::wheelchair();
  l.node(Device::kBms).id = 1;  // clashes with the left drive
  Rig r(l);
  const auto i = r.hal.init();
  EXPECT_FALSE(i.ok);
  EXPECT_TRUE(contains(i.reason, "used twice")) << i.reason;
}

TEST(CanHal, DeactivateLeavesDrivesQuickStoppedDisabledAndPreOperational) {
  Rig r;
  ASSERT_TRUE(r.enable());
  r.cmd.wheels[0].velocity_rad_s = 2.0f;
  r.cmd.wheels[1].velocity_rad_s = 2.0f;
  r.cycles(10);
  const auto d = r.hal.deactivate();
  EXPECT_TRUE(d.ok) << d.reason;
  EXPECT_TRUE(contains(d.reason, "quick-stopped and disabled")) << d.reason;
  EXPECT_TRUE(contains(d.reason, "confirmed by every node")) << d.reason;
  EXPECT_EQ(r.bench.left.state, PowerState::kSwitchOnDisabled);
  EXPECT_EQ(r.bench.right.state, PowerState::kSwitchOnDisabled);
  EXPECT_EQ(r.bench.left.last_cw, kQuickStopCw);
  EXPECT_EQ(r.bench.left.nmt(), co::NmtState::kPreOperational);
  EXPECT_EQ(r.bench.laser.nmt(), co::NmtState::kPreOperational);
  EXPECT_EQ(r.hal.state(), LifecycleState::kInactive);
}

TEST(CanHal, DeactivateOnADeadBusIsBoundedAndSaysSo) {
  Rig r;
  ASSERT_TRUE(r.enable());
  r.bench.frozen = true;
  const std::int64_t t0 = r.bench.clock.now_ns();
  const auto d = r.hal.deactivate();
  EXPECT_FALSE(d.ok);
  EXPECT_TRUE(contains(d.reason, "did not confirm")) << d.reason;
  EXPECT_LE(r.bench.clock.now_ns() - t0, 1'400 * kMs);  // 1000 ms quick stop + 300 ms NMT confirmation
}

// ---------------------------------------------------------------------------
// Human channel (hal/hmi on node 5): 0x285 replies and 0x385 commands in,
// 0x205 prompts out.

namespace hmi = marca::hal::hmi;
using marca::hal::kHumanPerCycle;
using hmi::ReplyKind;
using hmi::UserCommandKind;

// Every frame the port took, in order (the FrameTap sees them as flush_tx sends).
class TxLog final : public marca::hal::canhal::FrameTap {
 public:
  void on_rx(const CanFrame& /*f*/) noexcept override {}
  void on_tx(const CanFrame& f) noexcept override {
    if (count < frames.size()) frames[count] = f;
    ++count;
  }
  std::vector<CanFrame> of(std::uint32_t id) const {
    std::vector<CanFrame> v;
    for (std::size_t i = 0; i < count && i < frames.size(); ++i) {
      if (frames[i].id == id) v.push_back(frames[i]);
    }
    return v;
  }
  std::array<CanFrame, 4096> frames{};
  std::size_t count = 0;
};

// Replies and commands as the agents saw them, snapshot after snapshot.
struct HumanLog {
  std::vector<hmi::Reply> replies;
  std::vector<hmi::UserCommand> commands;
  std::vector<int> per_cycle;  // reply_count + command_count of each snapshot
  void take(const SensorSnapshot& s) {
    for (std::size_t i = 0; i < s.human.reply_count; ++i) replies.push_back(s.human.replies[i]);
    for (std::size_t i = 0; i < s.human.command_count; ++i) commands.push_back(s.human.commands[i]);
    per_cycle.push_back(s.human.reply_count + s.human.command_count);
  }
};

hmi::Reply reply(std::uint16_t seq, ReplyKind k, std::uint8_t choice = 0) {
  return hmi::Reply{seq, k, choice};
}
hmi::UserCommand command(std::uint16_t seq, UserCommandKind k, std::uint16_t place = hmi::kNoPlace) {
  return hmi::UserCommand{seq, k, place};
}
hmi::Prompt prompt(std::uint16_t seq, hmi::PromptKind k, std::uint16_t param, std::uint8_t timeout_s = 0) {
  return hmi::Prompt{seq, k, param, timeout_s};
}

TEST(CanHalHuman, RepliesAndCommandsReachTheSnapshotInOrder) {
  Rig r;
  ASSERT_TRUE(r.enable());
  r.cycles(5);
  EXPECT_EQ(r.snap.human.reply_count, 0);
  EXPECT_EQ(r.snap.human.command_count, 0);
  FakeJoystick& m = r.bench.joystick;
  const auto unexpected0 = r.hal.master().counters().rejected_unexpected;
  ASSERT_TRUE(m.reply(10, ReplyKind::kAck));
  ASSERT_TRUE(m.command(UserCommandKind::kGoTo, 7));
  ASSERT_TRUE(m.reply(11, ReplyKind::kPicked, 2));
  ASSERT_TRUE(m.command(UserCommandKind::kStop));
  ASSERT_TRUE(m.reply(12, ReplyKind::kDone));
  HumanLog log;
  for (int i = 0; i < 4; ++i) {
    r.cycle();
    log.take(r.snap);
  }
  const std::vector<hmi::Reply> want_r = {reply(10, ReplyKind::kAck), reply(11, ReplyKind::kPicked, 2),
                                          reply(12, ReplyKind::kDone)};
  const std::vector<hmi::UserCommand> want_c = {command(1, UserCommandKind::kGoTo, 7),
                                                command(2, UserCommandKind::kStop)};
  EXPECT_EQ(log.replies, want_r);
  EXPECT_EQ(log.commands, want_c);
  // All five landed in one snapshot (they crossed the bus in one cycle), and
  // the counts went back to 0 on the reads after it.
  EXPECT_EQ(std::count(log.per_cycle.begin(), log.per_cycle.end(), 5), 1);
  EXPECT_EQ(log.per_cycle.back(), 0);
  EXPECT_EQ(r.snap.human.deferred, 0u);
  EXPECT_EQ(r.snap.human.rejected, 0u);
  EXPECT_EQ(r.hal.counters().human_replies, 3u);
  EXPECT_EQ(r.hal.counters().human_commands, 2u);
  EXPECT_EQ(r.hal.human().commands_lost(), 0u);
  // Node 5's TPDO2/TPDO3 are the human channel's, not unknown frames for the Master.
  EXPECT_EQ(r.hal.master().counters().rejected_unexpected, unexpected0);
  EXPECT_EQ(r.read_status, HalStatus::kOk) << r.hal.reason();
  EXPECT_TRUE(r.snap.alive[static_cast<std::size_t>(Device::kJoystick)]);
}

TEST(CanHalHuman, FifthMessageOfACycleArrivesNextCycle) {
  Rig r;
  ASSERT_TRUE(r.enable());
  r.cycles(5);
  FakeJoystick& m = r.bench.joystick;
  for (std::uint16_t k = 1; k <= 6; ++k) ASSERT_TRUE(m.reply(k, ReplyKind::kAck));
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(m.command(UserCommandKind::kGoTo, static_cast<std::uint16_t>(100 + k)));
  ASSERT_TRUE(r.cycle_until([&] { return r.snap.human.reply_count > 0; }, 5));
  // First snapshot: the first kHumanPerCycle of each, in order.
  ASSERT_EQ(r.snap.human.reply_count, kHumanPerCycle);
  ASSERT_EQ(r.snap.human.command_count, kHumanPerCycle);
  for (std::size_t i = 0; i < kHumanPerCycle; ++i) {
    EXPECT_EQ(r.snap.human.replies[i].prompt_seq, i + 1);
    EXPECT_EQ(r.snap.human.commands[i].seq, i + 1);
    EXPECT_EQ(r.snap.human.commands[i].place, 100 + i);
  }
  EXPECT_EQ(r.snap.human.deferred, 3u);  // replies 5, 6 and command 5
  EXPECT_EQ(r.hal.human_waiting(), 3u);
  // Next snapshot: the rest, still in order; each message counted as deferred once.
  r.cycle();
  ASSERT_EQ(r.snap.human.reply_count, 2);
  ASSERT_EQ(r.snap.human.command_count, 1);
  EXPECT_EQ(r.snap.human.replies[0].prompt_seq, 5);
  EXPECT_EQ(r.snap.human.replies[1].prompt_seq, 6);
  EXPECT_EQ(r.snap.human.commands[0].seq, 5);
  EXPECT_EQ(r.snap.human.commands[0].place, 104);
  EXPECT_EQ(r.snap.human.deferred, 3u);
  EXPECT_EQ(r.hal.human_waiting(), 0u);
  // The unused slots are cleared, not left over from the cycle before.
  EXPECT_EQ(r.snap.human.replies[2], hmi::Reply{});
  EXPECT_EQ(r.snap.human.commands[1], hmi::UserCommand{});
  r.cycle();
  EXPECT_EQ(r.snap.human.reply_count, 0);
  EXPECT_EQ(r.snap.human.command_count, 0);
  EXPECT_EQ(r.hal.counters().human_deferred, 3u);
  EXPECT_EQ(r.snap.human.dropped, 0u);
}

TEST(CanHalHuman, MalformedAndRepeatedFramesAreCountedNotDelivered) {
  Rig r;
  ASSERT_TRUE(r.enable());
  r.cycles(5);
  FakeJoystick& m = r.bench.joystick;
  const std::uint64_t device_frames0 = r.hal.counters().device_frames;
  CanFrame short_reply{};
  ASSERT_TRUE(hmi::encode(reply(1, ReplyKind::kAck), short_reply));
  short_reply.len = 3;
  CanFrame bad_kind{};
  ASSERT_TRUE(hmi::encode(reply(2, ReplyKind::kAck), bad_kind));
  bad_kind.data[2] = 9;
  CanFrame fd_reply{};
  ASSERT_TRUE(hmi::encode(reply(3, ReplyKind::kAck), fd_reply));
  fd_reply.flags = CanFrame::kFd;
  CanFrame long_command{};
  ASSERT_TRUE(hmi::encode(command(40, UserCommandKind::kStop), long_command));
  long_command.len = 8;
  CanFrame go{};
  ASSERT_TRUE(hmi::encode(command(41, UserCommandKind::kGoTo, 3), go));
  for (const CanFrame& f : {short_reply, bad_kind, fd_reply, long_command, go, go}) m.send(f);
  HumanLog log;
  for (int i = 0; i < 3; ++i) {
    r.cycle();
    log.take(r.snap);
  }
  // Only the first "go to" got through; its replay did not (a go-to never runs twice).
  EXPECT_TRUE(log.replies.empty());
  ASSERT_EQ(log.commands.size(), 1u);
  EXPECT_EQ(log.commands[0], command(41, UserCommandKind::kGoTo, 3));
  EXPECT_EQ(r.snap.human.rejected, 5u);
  EXPECT_EQ(r.hal.counters().human_rejected, 5u);
  EXPECT_GE(r.hal.counters().device_frames - device_frames0, 6u);
  const auto& rej = r.hal.human().rejects();
  EXPECT_EQ(rej.count(dev::Reject::kWrongDlc), 2u);
  EXPECT_EQ(rej.count(dev::Reject::kOutOfRange), 1u);
  EXPECT_EQ(rej.count(dev::Reject::kWrongFormat), 1u);
  EXPECT_EQ(rej.count(dev::Reject::kStuckCounter), 1u);
  EXPECT_TRUE(contains(r.hal.last_reject(), "human channel frame len 6")) << r.hal.last_reject();
  EXPECT_TRUE(contains(r.hal.last_reject(), "0x385 command")) << r.hal.last_reject();
  EXPECT_TRUE(contains(r.hal.last_reject(), "rolling counter stuck")) << r.hal.last_reject();
  // Bad frames on the human channel are not a reason to distrust the drives.
  EXPECT_TRUE(r.snap.drives_trusted);
  // The decoder is not left in a bad state: the next good messages get through.
  ASSERT_TRUE(m.reply(5, ReplyKind::kRefused));
  ASSERT_TRUE(r.cycle_until([&] { return r.snap.human.reply_count > 0; }, 5));
  EXPECT_EQ(r.snap.human.replies[0], reply(5, ReplyKind::kRefused));
}

TEST(CanHalHuman, PromptsGoOutOn0x205WithTheirBytes) {
  Rig r;
  static TxLog tx;  // large: off the stack
  tx.count = 0;
  r.hal.set_tap(&tx);
  ASSERT_TRUE(r.enable());
  r.cycles(3);
  ASSERT_TRUE(r.cmd.human.push(prompt(1, hmi::PromptKind::kGuide, 12, 30)));
  ASSERT_TRUE(r.cmd.human.push(prompt(2, hmi::PromptKind::kPickRoute, 3)));
  ASSERT_TRUE(r.cmd.human.push(prompt(0x1234, hmi::PromptKind::kInfo, 0xBEEF, 5)));
  ASSERT_TRUE(r.cmd.human.push(prompt(0x1235, hmi::PromptKind::kCancelPrompt, 2)));
  EXPECT_FALSE(r.cmd.human.push(prompt(9, hmi::PromptKind::kInfo, 0)));  // kHumanPerCycle per cycle
  r.cycle();
  r.cmd.human = {};
  r.cycles(3);
  const std::vector<CanFrame> sent = tx.of(0x205);
  ASSERT_EQ(sent.size(), 4u);
  const std::array<std::array<std::uint8_t, 8>, 4> want = {{
      {0x01, 0x00, 0x01, 0x0C, 0x00, 0x1E, 0x00, 0x00},
      {0x02, 0x00, 0x05, 0x03, 0x00, 0x00, 0x00, 0x00},
      {0x34, 0x12, 0x06, 0xEF, 0xBE, 0x05, 0x00, 0x00},
      {0x35, 0x12, 0x07, 0x02, 0x00, 0x00, 0x00, 0x00},
  }};
  for (std::size_t i = 0; i < sent.size(); ++i) {
    EXPECT_EQ(sent[i].len, 8) << i;
    EXPECT_FALSE(sent[i].is_extended());
    EXPECT_FALSE(sent[i].is_fd());
    for (std::size_t b = 0; b < 8; ++b) EXPECT_EQ(sent[i].data[b], want[i][b]) << "prompt " << i << " byte " << b;
  }
  // The module received them in order, each once.
  FakeJoystick& m = r.bench.joystick;
  ASSERT_EQ(m.prompts_seen, 4u);
  EXPECT_EQ(m.prompt_at(0), prompt(1, hmi::PromptKind::kGuide, 12, 30));
  EXPECT_EQ(m.prompt_at(2), prompt(0x1234, hmi::PromptKind::kInfo, 0xBEEF, 5));
  EXPECT_EQ(m.prompt_decoder.rejects().total, 0u);
  EXPECT_EQ(r.hal.counters().prompts_queued, 4u);
  EXPECT_EQ(r.hal.counters().prompts_sent, 4u);
  EXPECT_EQ(r.hal.counters().prompts_refused, 0u);
  EXPECT_EQ(r.hal.tx_backlog(), 0u);
  r.hal.set_tap(nullptr);
}

TEST(CanHalHuman, PromptsAreSentWhileQuickStoppedAfterTheStopFrames) {
  Rig r;
  static TxLog tx;
  tx.count = 0;
  r.hal.set_tap(&tx);
  ASSERT_TRUE(r.enable());
  r.cmd.quick_stop = true;
  r.cycles(3);
  // The person is told why the chair stopped, while it stays stopped.
  tx.count = 0;
  ASSERT_TRUE(r.cmd.human.push(prompt(7, hmi::PromptKind::kInfo, 3)));
  r.cycle();
  r.cmd.human = {};
  ASSERT_GE(tx.count, 3u);
  // In the cycle's frames, both drives' quick-stop RPDO1s precede the prompt.
  std::size_t at_prompt = tx.count, at_left = tx.count, at_right = tx.count;
  for (std::size_t i = 0; i < tx.count; ++i) {
    if (tx.frames[i].id == 0x205 && at_prompt == tx.count) at_prompt = i;
    if (tx.frames[i].id == 0x201 && at_left == tx.count) at_left = i;
    if (tx.frames[i].id == 0x202 && at_right == tx.count) at_right = i;
  }
  ASSERT_LT(at_prompt, tx.count) << "no prompt sent while quick-stopped";
  EXPECT_LT(at_left, at_prompt);
  EXPECT_LT(at_right, at_prompt);
  r.expect_quick_stop_next(3);
  EXPECT_EQ(r.bench.joystick.prompts_seen, 1u);
  EXPECT_EQ(r.bench.joystick.prompt_at(0), prompt(7, hmi::PromptKind::kInfo, 3));
  EXPECT_EQ(r.bench.left.target, 0);
  r.hal.set_tap(nullptr);
}

TEST(CanHalHuman, RefusedPromptsAreCountedWithAReasonAndNotSent) {
  Rig r;
  ASSERT_TRUE(r.enable());
  ASSERT_TRUE(r.cmd.human.push(prompt(1, hmi::PromptKind::kPickRoute, 9)));  // 2..8 routes
  ASSERT_TRUE(r.cmd.human.push(prompt(2, static_cast<hmi::PromptKind>(42), 0)));
  ASSERT_TRUE(r.cmd.human.push(prompt(3, hmi::PromptKind::kInfo, 1)));
  r.cycle();
  EXPECT_EQ(r.hal.counters().prompts_refused, 2u);
  EXPECT_TRUE(contains(r.hal.last_reject(), "prompt seq 2 kind 42")) << r.hal.last_reject();
  EXPECT_TRUE(contains(r.hal.last_reject(), "prompt kind not 1..7")) << r.hal.last_reject();
  // A count written past push() sends only what the array holds, and says so.
  r.cmd.human = {};
  r.cmd.human.prompts[0] = prompt(4, hmi::PromptKind::kInfo, 2);
  r.cmd.human.prompts[1] = prompt(5, hmi::PromptKind::kInfo, 3);
  r.cmd.human.prompts[2] = prompt(6, hmi::PromptKind::kInfo, 4);
  r.cmd.human.prompts[3] = prompt(7, hmi::PromptKind::kInfo, 5);
  r.cmd.human.prompt_count = 9;
  r.cycle();
  EXPECT_EQ(r.hal.counters().prompts_refused, 2u + 5u);
  EXPECT_TRUE(contains(r.hal.last_reject(), "prompt_count 9 beyond 4")) << r.hal.last_reject();
  r.cmd.human = {};
  r.cycles(3);
  FakeJoystick& m = r.bench.joystick;
  ASSERT_EQ(m.prompts_seen, 5u);
  EXPECT_EQ(m.prompt_at(0).seq, 3);
  EXPECT_EQ(m.prompt_at(4).seq, 7);
  EXPECT_EQ(m.prompt_decoder.rejects().total, 0u);
}

TEST(CanHalHuman, PromptsWaitInAFullBacklogBehindSafetyFramesAndOverflowIsCounted) {
  Rig r;
  static TxLog tx;
  tx.count = 0;
  r.hal.set_tap(&tx);
  ASSERT_TRUE(r.enable());
  // The wire stops: the port's queue fills, then the backlog, prompt by prompt.
  r.bench.frozen = true;
  std::uint16_t seq = 0;
  const int kCycles = 40;
  for (int i = 0; i < kCycles; ++i) {
    r.cmd.human = {};
    for (std::size_t k = 0; k < kHumanPerCycle; ++k) {
      ++seq;
      ASSERT_TRUE(r.cmd.human.push(prompt(seq, hmi::PromptKind::kInfo, seq)));
    }
    const std::int64_t now = r.bench.clock.now_ns();
    r.read_status = r.hal.read(now, r.snap);
    r.write_status = r.hal.write(now, r.cmd);
    r.bench.clock.advance_by(10 * kMs);
  }
  const auto& c = r.hal.counters();
  EXPECT_EQ(r.hal.tx_backlog(), marca::hal::canhal::kTxBacklogDepth);
  EXPECT_GT(c.prompts_dropped, 0u);
  EXPECT_GT(c.tx_backlog_overflow, 0u);
  EXPECT_TRUE(contains(r.hal.last_reject(), "TX backlog full")) << r.hal.last_reject();
  EXPECT_TRUE(contains(r.hal.last_reject(), "prompt seq")) << r.hal.last_reject();
  EXPECT_FALSE(r.trusted());  // no TPDOs for 400 ms: the Master quick-stops
  r.bench.frozen = false;
  r.cmd.human = {};
  tx.count = 0;
  // First cycle: the port's own queue drains on the wire. Second: the backlog
  // goes out, the drives' quick-stop RPDO1s before the prompts waiting there.
  r.cycles(2);
  std::size_t at_prompt = tx.count, at_left = tx.count, at_right = tx.count;
  for (std::size_t i = 0; i < tx.count && i < tx.frames.size(); ++i) {
    if (tx.frames[i].id == 0x205 && at_prompt == tx.count) at_prompt = i;
    if (tx.frames[i].id == 0x201 && at_left == tx.count) at_left = i;
    if (tx.frames[i].id == 0x202 && at_right == tx.count) at_right = i;
  }
  ASSERT_LT(at_prompt, tx.count);
  EXPECT_LT(at_left, at_prompt);
  EXPECT_LT(at_right, at_prompt);
  r.expect_quick_stop_next(5);
  EXPECT_EQ(r.hal.tx_backlog(), 0u);
  // Every prompt is accounted for: on the wire or dropped with a reason.
  EXPECT_EQ(c.prompts_sent + c.prompts_dropped, static_cast<std::uint64_t>(kCycles) * kHumanPerCycle);
  FakeJoystick& m = r.bench.joystick;
  EXPECT_EQ(m.prompts_seen, c.prompts_sent);
  EXPECT_EQ(m.prompt_decoder.rejects().total, 0u);  // no repeats
  ASSERT_LE(m.prompts_seen, FakeJoystick::kPromptLog);
  for (std::uint64_t k = 1; k < m.prompts_seen; ++k) {
    EXPECT_LT(m.prompt_at(k - 1).seq, m.prompt_at(k).seq) << "prompts out of order at " << k;
  }
  r.hal.set_tap(nullptr);
}

TEST(CanHalHuman, FullHumanQueueDropsTheNewestWithAReason) {
  Rig r;
  ASSERT_TRUE(r.enable());
  r.cycles(3);
  FakeJoystick& m = r.bench.joystick;
  // A babbling module: 20 replies per cycle, 4 per cycle reach the agents.
  std::uint16_t seq = 0;
  HumanLog log;
  for (int i = 0; i < 6; ++i) {
    for (int k = 0; k < 20; ++k) ASSERT_TRUE(m.reply(++seq, ReplyKind::kAck));
    if (i == 3) {
      ASSERT_TRUE(m.command(UserCommandKind::kStop));  // the person, amid the flood
    }
    r.cycle();
    log.take(r.snap);
  }
  for (int i = 0; i < 20; ++i) {
    r.cycle();
    log.take(r.snap);
  }
  const auto& c = r.hal.counters();
  EXPECT_GT(c.human_dropped, 0u);
  EXPECT_EQ(r.snap.human.dropped, c.human_dropped);
  EXPECT_TRUE(contains(r.hal.last_reject(), "human channel reply queue full")) << r.hal.last_reject();
  EXPECT_TRUE(contains(r.hal.last_reject(), "dropped")) << r.hal.last_reject();
  EXPECT_EQ(log.replies.size() + c.human_dropped, static_cast<std::size_t>(seq));
  for (std::size_t k = 1; k < log.replies.size(); ++k) {
    EXPECT_LT(log.replies[k - 1].prompt_seq, log.replies[k].prompt_seq) << k;
  }
  for (int n : log.per_cycle) EXPECT_LE(n, static_cast<int>(2 * kHumanPerCycle));
  // Replies and commands queue apart: the flood of replies did not cost the stop.
  ASSERT_EQ(log.commands.size(), 1u);
  EXPECT_EQ(log.commands[0].kind, UserCommandKind::kStop);
  EXPECT_EQ(r.hal.human_waiting(), 0u);
  EXPECT_TRUE(r.snap.drives_trusted);
}

TEST(CanHalHuman, MessagesFromBeforeActivateAreDiscardedAsStale) {
  Rig r;
  // A module that talks before it is started: the frames arrive during configure().
  ASSERT_TRUE(r.bench.joystick.command(UserCommandKind::kGoTo, 5));
  ASSERT_TRUE(r.bench.joystick.reply(1, ReplyKind::kDone));
  ASSERT_TRUE(r.hal.init().ok);
  ASSERT_TRUE(r.hal.configure().ok);
  EXPECT_EQ(r.hal.human_waiting(), 2u);
  // A "go to" from before the start must not start a drive now.
  ASSERT_TRUE(r.hal.activate().ok);
  EXPECT_EQ(r.hal.human_waiting(), 0u);
  EXPECT_EQ(r.hal.counters().human_dropped, 2u);
  EXPECT_TRUE(contains(r.hal.last_reject(), "2 messages received before activate()")) << r.hal.last_reject();
  r.cycle();
  EXPECT_EQ(r.snap.human.command_count, 0);
  EXPECT_EQ(r.snap.human.reply_count, 0);
  EXPECT_EQ(r.snap.human.dropped, 2u);
}

}  // namespace
