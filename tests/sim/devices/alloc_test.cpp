// After construction the emulators never touch the heap: a whole bring-up
// with the real master, a minute of running, every device fault and the
// person's prompt handling run with the global allocator counted.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"  // replaces operator new/delete and malloc in this binary

#include <cstdint>
#include <vector>

#include "marca/hal/hmi/hmi.hpp"
#include "marca/sim/human/person.hpp"
#include "rig.hpp"

namespace simdev_test {
namespace {

TEST(EmulatorAllocations, TheCounterSeesAnAllocation) {
  const std::uint64_t allocs_before = alloc_count::allocs();
  auto* volatile v = new std::vector<int>(10);  // volatile: the pair may not be elided
  EXPECT_GE(alloc_count::allocs() - allocs_before, 1u);
  delete v;
}

TEST(EmulatorAllocations, DeviceStepsNeverAllocate) {
  Rig rig;
  rig.log().reserve(2'000'000);  // the rig's own log is test code: grow it up front
  std::vector<marca::sim::FaultInjection> faults(3);
  faults[0].kind = marca::sim::FaultKind::kLaserGarbage;
  faults[0].at_s = 3.0;
  faults[0].duration_s = 1.0;
  faults[1].kind = marca::sim::FaultKind::kBmsCritical;
  faults[1].at_s = 4.0;
  faults[1].soc_pct = 9.0;
  faults[2].kind = marca::sim::FaultKind::kDriveFault;
  faults[2].at_s = 5.0;
  faults[2].target = marca::sim::FaultTarget::kBothDrives;
  faults[2].emcy_code = 0x2310;
  ASSERT_EQ(rig.devices().schedule(faults), 3u);
  marca::hal::LaserScan scan{};
  scan.beam_count = 541;
  for (std::size_t i = 0; i < 541; ++i) scan.ranges_m[i] = 3.0f;
  rig.each_ms = [&](std::int64_t now) {
    auto& laser = rig.devices().laser();
    if (laser.scan_due(now)) (void)laser.publish(scan, now);
    rig.devices().bms().set_motor_power_w(150.0);
  };
  ASSERT_TRUE(rig.bring_up());  // warms up the master and the rig (std::function, log)
  ASSERT_EQ(rig.master().set_velocity(0, 1.0), co::Result::kOk);

  marca::sim::human::PersonConfig pc{};
  pc.commands = {{2.0, marca::hal::hmi::UserCommandKind::kGoTo, 3, "go to 3"},
                 {6.0, marca::hal::hmi::UserCommandKind::kStop, marca::hal::hmi::kNoPlace, "stop"}};
  marca::sim::human::Person person(pc, rig.devices().user_input());
  int doors = 0;
  person.set_door_opener([&doors](std::uint16_t) { return ++doors > 0; });
  person.set_guide_path({{5.0, 0.0}});
  std::uint16_t seq = 0;
  auto prompt = [&](marca::hal::hmi::PromptKind k, std::uint16_t param) {
    CanFrame f{};
    ASSERT_TRUE(marca::hal::hmi::encode(marca::hal::hmi::Prompt{++seq, k, param, 0}, f));
    rig.send(f);
  };
  prompt(marca::hal::hmi::PromptKind::kGuide, 0);
  prompt(marca::hal::hmi::PromptKind::kOpenDoor, 1);
  prompt(marca::hal::hmi::PromptKind::kPickRoute, 3);

  const std::size_t before = rig.log().size();
  std::uint64_t allocs = 0;
  for (int i = 0; i < 8000; ++i) {
    const std::int64_t now = rig.now() + kMs;
    const std::uint64_t allocs_before = alloc_count::allocs();
    person.step(now);
    rig.devices().step(now);  // the device side and the person, counted
    allocs += alloc_count::allocs() - allocs_before;
    rig.step_ms();  // advances the clock, master and bus (steps the devices again: harmless)
  }
  EXPECT_EQ(allocs, 0u);
  EXPECT_GT(rig.log().size(), before + 1000);
  EXPECT_EQ(rig.devices().faults_applied(), 3u);
  EXPECT_EQ(person.counters().commands_sent, 2u);
  EXPECT_GE(person.counters().replies_sent, 4u);
  EXPECT_EQ(doors, 1);
}

}  // namespace
}  // namespace simdev_test
