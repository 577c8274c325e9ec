// Zero allocation after start: CanHal read/write under the Controller, on a
// VirtualBus with the fake devices, for thousands of cycles of driving, laser
// scans, a device fault and a recovery; and CanHal alone carrying the human
// channel (prompts out, replies and commands in, deferral, rejects, a full
// backlog, quick stop). Global allocation is counted.
#include "alloc_counter.hpp"

#include <gtest/gtest.h>

#include "fake_devices.hpp"
#include "marca/controller/controller.hpp"
#include "marca/hal/canhal/can_hal.hpp"

namespace {

using namespace canhal_test;
using marca::controller::Controller;
using marca::controller::ControllerConfig;
using marca::controller::GoToPoint;
using marca::hal::canhal::CanHal;
using marca::hal::canhal::DeviceLayout;
namespace hmi = marca::hal::hmi;

TEST(CanHalAlloc, ControllerOverCanHalAllocatesNothingAfterStart) {
  const DeviceLayout layout = DeviceLayout::wheelchair();
  static Bench bench(layout);  // large: keep it off the stack
  static CanHal hal(bench.port(), bench.clock, layout);
  ControllerConfig cfg{};
  static Controller controller(hal, bench.clock, cfg);
  static GoToPoint go;
  const auto s = controller.start();
  ASSERT_TRUE(s.ok) << s.reason;
  controller.set_planner(&go);
  bench.bus.set_bus_off_recovery_ns(100 * kMs);  // like `ip link ... restart-ms 100`
  go.set_goal(1.0, 0.5);

  const std::uint64_t a0 = alloc_count::allocs();
  const std::uint64_t f0 = alloc_count::frees();
  std::uint64_t ran = 0;
  for (int i = 0; i < 6000; ++i) {
    if (i == 1500) bench.joystick.state.y = 0.8f;   // the person drives
    if (i == 2500) bench.joystick.state.y = 0.0f;
    if (i == 3000) bench.laser.scanning = false;    // a fault: laser stale -> quick stop
    if (i == 3100) bench.laser.scanning = true;
    if (i == 3200) controller.request_reset();     // explicit reset, re-enable
    if (i == 4000) bench.laser.drop_one_segment = true;  // a torn scan
    if (i == 4200) bench.bus.force_bus_off(bench.port());  // bus-off: frames kept in the backlog
    if (i == 4250) bench.bus.recover(bench.port());
    if (i == 4400) controller.request_reset();
    if (i == 4600) bench.bus.set_corrupt_probability(0.3);  // error counters climb, frames lost
    if (i == 4700) bench.bus.set_corrupt_probability(0.0);
    if (i == 5200) controller.request_reset();
    ran += controller.run_cycle() ? 1u : 0u;
  }
  const std::uint64_t allocs = alloc_count::allocs() - a0;
  const std::uint64_t frees = alloc_count::frees() - f0;
  EXPECT_EQ(ran, 6000u);
  EXPECT_EQ(allocs, 0u);
  EXPECT_EQ(frees, 0u);
  // It really did the work, not an idle loop.
  EXPECT_GE(controller.safety().counters().stops, 1u);
  EXPECT_GE(controller.safety().counters().resets, 2u);
  EXPECT_GE(hal.counters().bus_off_events, 1u);
  EXPECT_GT(hal.counters().tx_retried, 0u);
  EXPECT_GT(hal.counters().laser_scans, 400u);
  EXPECT_GT(controller.odometry().distance_m(), 0.5);
  EXPECT_GT(bench.left.rpdo_count, 4000u);
  EXPECT_TRUE(controller.snapshot().drives_trusted);
}

TEST(CanHalAlloc, HumanChannelAllocatesNothingAfterStart) {
  const DeviceLayout layout = DeviceLayout::wheelchair();
  static Bench bench(layout);
  static CanHal hal(bench.port(), bench.clock, layout);
  static marca::hal::SensorSnapshot snap{};
  static marca::hal::ActuatorCommand cmd{};
  ASSERT_TRUE(hal.init().ok);
  ASSERT_TRUE(hal.configure().ok);
  ASSERT_TRUE(hal.activate().ok);
  FakeJoystick& module = bench.joystick;
  cmd.enable = true;

  const std::uint64_t a0 = alloc_count::allocs();
  const std::uint64_t f0 = alloc_count::frees();
  std::uint16_t prompt_seq = 0;
  std::uint64_t replies_seen = 0;
  std::uint64_t commands_seen = 0;
  for (int i = 0; i < 4000; ++i) {
    cmd.human = {};
    const bool frozen = i >= 3000 && i < 3040;  // the wire stops: the backlog fills with prompts
    if (i % 7 == 0 || frozen) {
      for (int k = 0; k < 3; ++k) {
        ++prompt_seq;
        (void)cmd.human.push({prompt_seq, hmi::PromptKind::kInfo, prompt_seq, 10});
      }
    }
    if (i % 50 == 0) (void)cmd.human.push({1, hmi::PromptKind::kPickRoute, 99, 0});  // refused
    if (i % 5 == 0) (void)module.reply(prompt_seq, hmi::ReplyKind::kAck);
    if (i % 40 == 0) (void)module.command(hmi::UserCommandKind::kStop);
    if (i % 300 == 0) {
      // A burst beyond kHumanPerCycle: deferred to the next cycles.
      for (int k = 0; k < 9; ++k) (void)module.reply(prompt_seq, hmi::ReplyKind::kDone);
    }
    if (i % 250 == 0) {
      CanFrame bad{};
      (void)hmi::encode(hmi::Reply{1, hmi::ReplyKind::kAck, 0}, bad);
      bad.len = 2;
      module.send(bad);  // rejected, with a reason text formatted on the RT path
    }
    if (i % 1000 == 600) {
      // A babbling module overflows the human queue.
      for (int k = 0; k < 60; ++k) (void)module.reply(prompt_seq, hmi::ReplyKind::kAck);
    }
    cmd.quick_stop = i >= 2000 && i < 2200;  // prompts keep going while stopped
    const std::int64_t now = bench.clock.now_ns();
    (void)hal.read(now, snap);
    replies_seen += snap.human.reply_count;
    commands_seen += snap.human.command_count;
    (void)hal.write(now, cmd);
    if (frozen) {
      bench.frozen = true;
      bench.clock.advance_by(10 * kMs);
    } else {
      bench.frozen = false;
      (void)bench.clock.sleep_until(now + 10 * kMs);
    }
  }
  const std::uint64_t allocs = alloc_count::allocs() - a0;
  const std::uint64_t frees = alloc_count::frees() - f0;
  EXPECT_EQ(allocs, 0u);
  EXPECT_EQ(frees, 0u);
  // It really carried the traffic, including every unhappy path.
  const auto& c = hal.counters();
  EXPECT_GT(replies_seen, 700u);
  EXPECT_GT(commands_seen, 90u);
  EXPECT_GT(c.prompts_sent, 1500u);
  EXPECT_GT(c.prompts_refused, 50u);
  EXPECT_GT(c.prompts_dropped, 0u);
  EXPECT_GT(c.human_deferred, 0u);
  EXPECT_GT(c.human_dropped, 0u);
  EXPECT_GT(c.human_rejected, 10u);
  EXPECT_GT(module.prompts_seen, 1500u);
}

}  // namespace
