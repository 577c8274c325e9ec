// The controller composition on CanHal with the fake devices (SimClock lockstep):
// joystick driving with limits, the deadman hold, each latched stop and its
// reset, supervision safe-stop, go-to-point missions, a 1 kHz run, and the
// controller over NullHal.
#include "marca/controller/controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "fake_devices.hpp"
#include "marca/hal/canhal/can_hal.hpp"
#include "marca/hal/null/null_hal.hpp"

namespace {

using namespace canhal_test;
using namespace marca::controller;
using marca::hal::Device;
using marca::hal::DriveState;
using marca::hal::canhal::CanHal;
using marca::hal::canhal::DeviceLayout;

bool contains(std::string_view hay, std::string_view needle) {
  return hay.find(needle) != std::string_view::npos;
}

struct Chair {
  explicit Chair(const ControllerConfig& c = {}, const DeviceLayout& l = DeviceLayout::wheelchair())
      : layout(l), bench(l), hal(bench.port(), bench.clock, l), ctl(hal, bench.clock, c) {}
  DeviceLayout layout;
  Bench bench;
  CanHal hal;
  Controller ctl;

  bool start() {
    const auto r = ctl.start();
    if (!r.ok) ADD_FAILURE() << r.reason;
    return r.ok;
  }
  void run(int n) {
    for (int i = 0; i < n; ++i) ASSERT_TRUE(ctl.run_cycle());
  }
  template <typename P>
  bool run_until(P p, int max) {
    for (int i = 0; i < max && !p(); ++i) (void)ctl.run_cycle();
    return p();
  }
  bool enabled() const {
    const auto& s = ctl.snapshot();
    return s.wheels[0].state == DriveState::kOperationEnabled &&
           s.wheels[1].state == DriveState::kOperationEnabled;
  }
  void expect_quick_stop_next(int cycles = 5) {
    const std::uint64_t l0 = bench.left.rpdo_count;
    run(cycles);
    ASSERT_GT(bench.left.rpdo_count, l0);
    for (std::uint64_t k = l0; k < bench.left.rpdo_count; ++k) {
      EXPECT_EQ(bench.left.controlword_at(k), co::cia402::kCmdQuickStop);
    }
  }
};

std::unique_ptr<Chair> started(const ControllerConfig& c = {}) {
  auto chair = std::make_unique<Chair>(c);
  EXPECT_TRUE(chair->start());
  EXPECT_TRUE(chair->run_until([&] { return chair->enabled(); }, 200)) << chair->hal.reason();
  return chair;
}

TEST(Controller, JoystickDrivesForwardWithinSpeedAndAccelerationLimits) {
  auto c = started();
  EXPECT_FALSE(c->ctl.safety().stopped()) << c->ctl.safety().reason();
  c->bench.joystick.state.y = 1.0f;
  c->run(50);  // 0.5 s at full stick
  const double v_half_s = c->ctl.commanded_twist().v_mps;
  EXPECT_LE(v_half_s, 0.6 * 0.5 + 1e-9);  // max_accel_mps2 * t
  EXPECT_GT(v_half_s, 0.2);
  c->run(300);
  EXPECT_NEAR(c->ctl.commanded_twist().v_mps, 1.2, 1e-9);  // max_forward_mps
  EXPECT_GT(c->ctl.pose().x_m, 2.0);
  EXPECT_NEAR(c->ctl.pose().y_m, 0.0, 0.01);
  const auto& cmd = c->ctl.command();
  EXPECT_TRUE(cmd.enable);
  EXPECT_FALSE(cmd.quick_stop);
  EXPECT_NEAR(cmd.wheels[0].velocity_rad_s, 1.2 / 0.165, 1e-3);
  EXPECT_NEAR(c->ctl.snapshot().wheels[1].velocity_rad_s, 1.2 / 0.165, 1e-2);  // the drive follows
  EXPECT_EQ(c->ctl.safety().counters().stops, 0u);
}

TEST(Controller, StickLeftTurnsCounterClockwise) {
  auto c = started();
  c->bench.joystick.state.x = 1.0f;  // full left
  c->run(200);
  EXPECT_GT(c->ctl.pose().theta_rad, 0.5);
  EXPECT_NEAR(c->ctl.pose().x_m, 0.0, 0.02);
}

TEST(Controller, DeadmanReleaseHoldsTheChairWithoutALatch) {
  auto c = started();
  c->bench.joystick.state.y = 1.0f;
  c->run(200);
  c->bench.joystick.state.deadman = false;
  c->run(120);  // 1.2 m/s at 1.2 m/s^2: stopped within 1 s
  EXPECT_EQ(c->ctl.commanded_twist().v_mps, 0.0);
  EXPECT_TRUE(c->ctl.safety().hold());
  EXPECT_FALSE(c->ctl.safety().stopped());
  EXPECT_TRUE(c->ctl.command().enable);
  EXPECT_FALSE(c->ctl.command().quick_stop);
  EXPECT_TRUE(c->enabled());
  c->bench.joystick.state.deadman = true;
  c->run(50);
  EXPECT_GT(c->ctl.commanded_twist().v_mps, 0.1);
}

TEST(Controller, LaserStaleLatchesAQuickStopUntilAnExplicitReset) {
  auto c = started();
  c->bench.joystick.state.y = 0.5f;
  c->run(100);
  c->bench.laser.scanning = false;
  ASSERT_TRUE(c->run_until([&] { return c->ctl.safety().stopped(); }, 60));
  EXPECT_NE(c->ctl.safety().latched() & kStopLaserStale, 0u);
  EXPECT_TRUE(contains(c->ctl.safety().reason(), "laser stale")) << c->ctl.safety().reason();
  EXPECT_TRUE(c->ctl.command().quick_stop);
  c->expect_quick_stop_next();
  c->bench.laser.scanning = true;
  c->run(100);
  EXPECT_TRUE(c->ctl.safety().stopped());  // latched: data back is not enough
  c->bench.joystick.state.y = 0.0f;        // a reset needs the stick centred
  c->ctl.request_reset();
  c->run(2);
  EXPECT_FALSE(c->ctl.safety().stopped()) << c->ctl.safety().reason();
  ASSERT_TRUE(c->run_until([&] { return c->enabled(); }, 100)) << c->hal.reason();
  c->bench.joystick.state.y = 0.5f;
  c->run(100);
  EXPECT_GT(c->ctl.commanded_twist().v_mps, 0.3);
  EXPECT_EQ(c->ctl.safety().counters().resets, 1u);
}

TEST(Controller, StuckLaserWhileMovingLatchesAQuickStop) {
  auto c = started();
  c->bench.joystick.state.y = 0.5f;
  c->run(100);
  ASSERT_FALSE(c->ctl.safety().stopped()) << c->ctl.safety().reason();
  c->bench.laser.frozen = true;  // valid, fresh scans with the same ranges
  ASSERT_TRUE(c->run_until([&] { return c->ctl.safety().stopped(); }, 300));
  EXPECT_NE(c->ctl.safety().latched() & kStopLaserStuck, 0u);
  EXPECT_TRUE(contains(c->ctl.safety().reason(), "laser stuck")) << c->ctl.safety().reason();
  c->expect_quick_stop_next();
}

TEST(Controller, IdenticalScansOfAParkedChairAreNotAFault) {
  auto c = started();
  c->bench.laser.frozen = true;  // parked: nothing to tell a stuck laser from a still scene
  c->run(400);
  EXPECT_EQ(c->ctl.safety().latched() & kStopLaserStuck, 0u) << c->ctl.safety().reason();
}

TEST(Controller, ResetIsRefusedWhileACauseRemains) {
  auto c = started();
  c->bench.laser.scanning = false;
  ASSERT_TRUE(c->run_until([&] { return c->ctl.safety().stopped(); }, 60));
  c->ctl.request_reset();
  c->run(2);
  EXPECT_TRUE(c->ctl.safety().stopped());
  EXPECT_EQ(c->ctl.safety().counters().resets_refused, 1u);
}

TEST(Controller, BatteryCriticalAlarmStops) {
  auto c = started();
  c->bench.bms.alarms = marca::hal::kBatteryAlarmOverTemperature;
  ASSERT_TRUE(c->run_until([&] { return c->ctl.safety().stopped(); }, 50));
  EXPECT_NE(c->ctl.safety().latched() & kStopBmsCritical, 0u);
  EXPECT_TRUE(contains(c->ctl.safety().reason(), "battery")) << c->ctl.safety().reason();
  c->expect_quick_stop_next();
}

TEST(Controller, LowSocAloneDoesNotStop) {
  auto c = started();
  c->bench.bms.alarms = marca::hal::kBatteryAlarmLowSoc;
  c->run(100);
  EXPECT_FALSE(c->ctl.safety().stopped());
}

TEST(Controller, StopButtonStopsAndConfirmWithCentredStickResets) {
  auto c = started();
  c->bench.joystick.state.buttons = marca::hal::kButtonStop;
  ASSERT_TRUE(c->run_until([&] { return c->ctl.safety().stopped(); }, 10));
  EXPECT_NE(c->ctl.safety().latched() & kStopButton, 0u);
  c->bench.joystick.state.buttons = 0;
  c->run(5);
  c->bench.joystick.state.buttons = marca::hal::kButtonConfirm;
  c->run(3);
  EXPECT_FALSE(c->ctl.safety().stopped()) << c->ctl.safety().reason();
  ASSERT_TRUE(c->run_until([&] { return c->enabled(); }, 100));
}

TEST(Controller, JoystickDeadStops) {
  auto c = started();
  c->bench.joystick.sending = false;
  ASSERT_TRUE(c->run_until([&] { return c->ctl.safety().stopped(); }, 60));
  EXPECT_NE(c->ctl.safety().latched() & kStopJoystickDead, 0u);
  c->expect_quick_stop_next();
}

TEST(Controller, DriveHeartbeatLossStopsAndResetReEnablesOnceItIsBack) {
  auto c = started();
  c->bench.joystick.state.y = 0.5f;
  c->run(50);
  c->bench.right.heartbeat = false;
  ASSERT_TRUE(c->run_until([&] { return c->ctl.safety().stopped(); }, 60));
  EXPECT_NE(c->ctl.safety().latched() & kStopDrivesUntrusted, 0u);
  EXPECT_TRUE(contains(c->hal.reason(), "heartbeat lost")) << c->hal.reason();
  c->expect_quick_stop_next();
  c->bench.right.heartbeat = true;
  c->bench.joystick.state.y = 0.0f;
  c->run(30);
  EXPECT_TRUE(c->ctl.safety().stopped());
  c->ctl.request_reset();
  ASSERT_TRUE(c->run_until([&] { return c->enabled(); }, 100)) << c->hal.reason();
  c->run(20);
  EXPECT_FALSE(c->ctl.safety().stopped()) << c->ctl.safety().reason();
  EXPECT_TRUE(c->ctl.snapshot().drives_trusted);
}

TEST(Controller, SupervisionExpiryForcesSafeStop) {
  auto c = started();
  c->bench.clock.set_wake_delay_ns(25 * kMs);  // every cycle overruns its deadline
  c->run(10);
  EXPECT_TRUE(c->ctl.executive().safe_stop_requested());
  EXPECT_GT(c->ctl.io().safe_stop_writes, 0u);
  EXPECT_TRUE(c->ctl.command().quick_stop);
  EXPECT_NE(c->ctl.safety().latched() & kStopSupervision, 0u);
  c->bench.clock.set_wake_delay_ns(0);
  c->run(10);
  c->ctl.request_reset();
  c->run(3);
  EXPECT_TRUE(c->ctl.safety().stopped());  // EXPIRED is latched in the executive until restart
}

// A filter that owns the laser checks (as the Team's Sentry does) and can
// report a fault of its own.
class LaserOwningFilter final : public MotionPlanner {
 public:
  bool fault{false};
  bool plan(const Pose2d&, const marca::hal::SensorSnapshot&, std::int64_t,
            Twist&) noexcept override {
    return false;
  }
  FilterVerdict filter(const Twist& wanted, const marca::hal::SensorSnapshot&, std::int64_t,
                       bool) noexcept override {
    FilterVerdict v{};
    v.twist = wanted;
    if (fault) {
      v.reflex_stop = true;
      v.quick_stop = true;
      v.reason = "Sentry: laser stale";
    }
    return v;
  }
  void emit(marca::hal::ActuatorCommand&) noexcept override {}
  bool owns_laser_checks() const noexcept override { return true; }
};

TEST(Controller, AFilterThatOwnsTheLaserChecksTakesThemFromTheSafetyMonitor) {
  auto c = started();
  LaserOwningFilter f;
  c->ctl.set_planner(&f);
  EXPECT_FALSE(c->ctl.safety().judges_laser());
  c->bench.joystick.state.y = 0.5f;
  c->run(100);
  // A stale laser is the filter's to judge: the monitor does not latch it twice.
  c->bench.laser.scanning = false;
  c->run(60);
  EXPECT_EQ(c->ctl.safety().latched() & kStopLaserStale, 0u) << c->ctl.safety().reason();
  // The filter's quick stop is latched in the cycle it is reported, with its reason.
  f.fault = true;
  c->run(1);
  EXPECT_TRUE(c->ctl.safety().stopped());
  EXPECT_NE(c->ctl.safety().latched() & kStopSentry, 0u);
  EXPECT_TRUE(contains(c->ctl.safety().reason(), "Sentry: laser stale"))
      << c->ctl.safety().reason();
  EXPECT_TRUE(c->ctl.command().quick_stop);
  EXPECT_FALSE(c->ctl.command().enable);
  c->expect_quick_stop_next();
  // The latch reached the event ring a thread off the loop logs.
  SafetyEvent e{};
  ASSERT_TRUE(c->ctl.poll_safety_event(e));
  EXPECT_TRUE(e.latched);
  EXPECT_STREQ(e.reason.data(), "Sentry: laser stale");
  EXPECT_FALSE(c->ctl.poll_safety_event(e));  // one latch, one event
  // Removing the filter gives the checks back to the monitor.
  c->ctl.set_planner(nullptr);
  EXPECT_TRUE(c->ctl.safety().judges_laser());
}

TEST(Controller, GoToPointMissionArrivesAndStops) {
  auto c = started();
  GoToPoint go;
  c->ctl.set_planner(&go);
  go.set_goal(2.0, 1.0);
  ASSERT_TRUE(c->run_until([&] { return go.arrived(); }, 3000));
  c->run(150);  // decelerate
  EXPECT_NEAR(c->ctl.pose().x_m, 2.0, 0.2);
  EXPECT_NEAR(c->ctl.pose().y_m, 1.0, 0.2);
  EXPECT_NEAR(c->ctl.commanded_twist().v_mps, 0.0, 1e-9);
  EXPECT_GT(c->ctl.drive_counters().planner_cycles, 100u);
  EXPECT_FALSE(c->ctl.safety().stopped());
  // The person's stick overrides the planner.
  go.set_goal(5.0, 0.0);
  c->bench.joystick.state.y = -0.5f;
  c->run(100);
  EXPECT_LT(c->ctl.commanded_twist().v_mps, 0.0);
}

TEST(Controller, RunsAtOneKilohertzForTenThousandCycles) {
  ControllerConfig cfg{};
  cfg.period_us = 1000;
  auto c = std::make_unique<Chair>(cfg);
  ASSERT_TRUE(c->start());
  c->bench.joystick.state.y = 0.5f;
  std::uint64_t ran = 0;
  for (int i = 0; i < 10'000; ++i) {
    if (i == 6000) c->bench.joystick.state.y = 0.0f;
    ran += c->ctl.run_cycle() ? 1u : 0u;
  }
  EXPECT_EQ(ran, 10'000u);
  EXPECT_EQ(c->ctl.executive().counters().cycles, 10'000u);
  EXPECT_EQ(c->ctl.executive().counters().overruns, 0u);
  EXPECT_EQ(c->ctl.safety().counters().stops, 0u) << c->ctl.safety().reason();
  EXPECT_TRUE(c->enabled());
  EXPECT_GT(c->ctl.pose().x_m, 2.0);  // ~0.6 m/s for ~5 s
  EXPECT_NEAR(c->ctl.commanded_twist().v_mps, 0.0, 1e-9);
  EXPECT_GE(c->hal.counters().laser_scans, 95u);  // 10 s of 10 Hz scans
  EXPECT_EQ(c->hal.counters().tx_backlog_overflow, 0u);
  const auto report = c->ctl.timing_report();
  EXPECT_EQ(report.period_ns, 1'000'000);
  EXPECT_EQ(report.task_count, Controller::kTaskCount);
  EXPECT_STREQ(report.tasks[Controller::kTaskAgents].name, "agents");
}

TEST(Controller, OverNullHalStaysStopped) {
  marca::hal::null::NullHal hal;
  marca::rt::SimClock clock;
  Controller ctl(hal, clock);
  ASSERT_TRUE(ctl.start().ok);
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(ctl.run_cycle());
  EXPECT_TRUE(ctl.safety().stopped());
  EXPECT_NE(ctl.safety().latched() & kStopHalError, 0u);
  EXPECT_TRUE(ctl.command().quick_stop);
  EXPECT_FALSE(ctl.command().enable);
  EXPECT_EQ(hal.counters().discarded_enables, 0u);
  EXPECT_EQ(hal.counters().writes, 100u);
}

TEST(Controller, InvalidConfigurationIsRefusedAtStart) {
  marca::hal::null::NullHal hal;
  marca::rt::SimClock clock;
  ControllerConfig cfg{};
  cfg.geometry.wheel_radius_m = -1.0;
  Controller ctl(hal, clock, cfg);
  const auto r = ctl.start();
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(contains(r.reason, "wheel_radius_m")) << r.reason;
  EXPECT_FALSE(ctl.run_cycle());
}

TEST(Controller, BringUpFailureIsReportedWithTheHalReason) {
  auto c = std::make_unique<Chair>();
  c->bench.left.answer_sdo = false;
  const auto r = c->ctl.start();
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(contains(r.reason, "HAL configure")) << r.reason;
  EXPECT_TRUE(contains(r.reason, "no SDO response")) << r.reason;
}

TEST(Controller, StopLeavesDrivesQuickStoppedAndDisabled) {
  auto c = started();
  c->bench.joystick.state.y = 1.0f;
  c->run(100);
  const auto r = c->ctl.stop();
  EXPECT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(c->bench.left.state, PowerState::kSwitchOnDisabled);
  EXPECT_EQ(c->bench.right.state, PowerState::kSwitchOnDisabled);
  EXPECT_FALSE(c->ctl.run_cycle());
}

}  // namespace
