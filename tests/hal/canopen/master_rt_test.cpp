// Real-time properties of the master: no heap allocation inside on_frame() and
// tick() once constructed, and random garbage on the bus never crashes it, is
// always accounted for, and never disturbs enabled drives unless it imitates them.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"  // replaces operator new/delete and malloc in this binary

#include <cstdint>
#include <memory>
#include <random>

#include "fake_bus.hpp"

using namespace canopen_test;

namespace {

// The Bus of fake_bus.hpp, counting only what the master's calls allocate (the
// fakes are test code and allocate freely); adds that to `allocs`.
void counted_step(Bus& bus, std::uint64_t& allocs) {
  bus.now_ns += bus.step_ns;
  std::array<CanFrame, co::kMaxFramesPerTick> buf{};
  co::FrameOutput out(buf);
  std::uint64_t a0 = alloc_count::allocs();
  (void)bus.master.tick(bus.now_ns, out);
  allocs += alloc_count::allocs() - a0;
  std::vector<CanFrame> replies;
  for (const CanFrame& f : out.frames()) {
    for (FakeNode* n : bus.nodes()) n->on_frame(f, bus.now_ns, replies);
  }
  for (FakeNode* n : bus.nodes()) n->on_time(bus.now_ns, replies);
  co::Event e{};
  a0 = alloc_count::allocs();
  for (const CanFrame& f : replies) bus.master.on_frame(f, bus.now_ns);
  while (bus.master.poll_event(e)) {
  }
  allocs += alloc_count::allocs() - a0;
}

}  // namespace

TEST(CanopenMasterRt, NoHeapAllocationFromConfigureToQuickStop) {
  auto bus = std::make_unique<Bus>();
  // The counter itself works (the store through volatile keeps the new from being elided).
  std::uint64_t a0 = alloc_count::allocs();
  int* volatile probe = new int(1);
  const std::uint64_t probe_allocs = alloc_count::allocs() - a0;
  delete probe;
  ASSERT_EQ(probe_allocs, 1u);
  std::uint64_t allocs = 0;
  a0 = alloc_count::allocs();
  const co::Result configured = bus->master.configure(bus->now_ns);
  allocs += alloc_count::allocs() - a0;
  ASSERT_EQ(configured, co::Result::kOk);
  for (int i = 0; i < 100 && bus->master.phase() == co::MasterPhase::kConfiguring; ++i) {
    counted_step(*bus, allocs);
  }
  ASSERT_EQ(bus->master.phase(), co::MasterPhase::kConfigured);
  a0 = alloc_count::allocs();
  const co::Result started = bus->master.start(bus->now_ns);
  allocs += alloc_count::allocs() - a0;
  ASSERT_EQ(started, co::Result::kOk);
  for (int i = 0; i < 5; ++i) counted_step(*bus, allocs);
  a0 = alloc_count::allocs();
  const co::Result enabled = bus->master.enable_drives(bus->now_ns);
  const co::Result commanded = bus->master.set_velocity(0, 1.0);
  allocs += alloc_count::allocs() - a0;
  ASSERT_EQ(enabled, co::Result::kOk);
  ASSERT_EQ(commanded, co::Result::kOk);
  for (int i = 0; i < 100; ++i) counted_step(*bus, allocs);
  EXPECT_EQ(bus->master.drive(0).state, PowerState::kOperationEnabled);
  bus->drive2.mute = true;  // trust loss path, reasons formatted, events posted
  for (int i = 0; i < 50; ++i) counted_step(*bus, allocs);
  EXPECT_FALSE(bus->master.trust_drives());
  EXPECT_EQ(allocs, 0u);
}

TEST(CanopenMasterRt, RandomFramesAreAccountedForAndHarmless) {
  Bus bus;
  ASSERT_TRUE(bus.enable());
  ASSERT_EQ(bus.master.set_velocity(0, 1.0), co::Result::kOk);
  std::mt19937 rng(2026);
  std::uniform_int_distribution<unsigned> id(0, 0x7FF);
  std::uniform_int_distribution<unsigned> byte(0, 255);
  // The drives' own TPDO1/TPDO2/heartbeat ids are excluded: a frame that is a valid
  // imitation of a drive is indistinguishable from the drive by design.
  auto is_drive_id = [](unsigned i) {
    return i == 0x181 || i == 0x182 || i == 0x281 || i == 0x282 || i == 0x701 || i == 0x702;
  };
  std::uint64_t injected = 0;
  bus.tamper = [&](std::vector<CanFrame>& frames) {
    for (int k = 0; k < 20; ++k) {
      CanFrame f{};
      do {
        f.id = id(rng);
      } while (is_drive_id(f.id));
      f.len = static_cast<std::uint8_t>(byte(rng) % 9);
      f.flags = static_cast<std::uint8_t>(byte(rng) & (CanFrame::kExtended | CanFrame::kRtr));
      for (auto& b : f.data) b = static_cast<std::uint8_t>(byte(rng));
      frames.push_back(f);
      ++injected;
    }
  };
  const std::uint64_t rx0 = bus.master.counters().frames_rx;
  bus.run_ms(3000);
  const co::MasterCounters& c = bus.master.counters();
  EXPECT_GE(c.frames_rx - rx0, injected);
  EXPECT_GT(c.rejected_unknown_id + c.rejected_unexpected_node + c.rejected_unexpected +
                c.rejected_format + c.rejected_length + c.rejected_value,
            injected / 2);
  EXPECT_TRUE(bus.master.trust_drives()) << bus.master.trust_reason().c_str();
  EXPECT_EQ(bus.master.drive(0).state, PowerState::kOperationEnabled);
  EXPECT_EQ(bus.drive1.last_target, 1000);
}
