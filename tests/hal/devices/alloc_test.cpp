// The controller-side decoders run on the real-time path: after construction
// they must not allocate. Every heap allocation in this test binary is counted.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"  // replaces operator new/delete and malloc in this binary

#include <cstdint>
#include <memory>
#include <vector>

#include "marca/hal/devices/bms.hpp"
#include "marca/hal/devices/joystick.hpp"
#include "marca/hal/devices/laser.hpp"

namespace md = marca::hal::devices;
using marca::hal::CanFrame;

TEST(DevicesRealTime, DecodersDoNotAllocate) {
  const auto cfg = md::LaserConfig::nominal_fd();
  std::vector<float> ranges(cfg.beam_count, 3.0f);
  std::vector<std::vector<CanFrame>> scans;
  for (std::uint32_t seq = 0; seq < 4; ++seq) {
    std::vector<CanFrame> f(md::laser::kMaxFramesPerScan);
    f.resize(md::LaserEncoder(cfg).encode(ranges, seq, 0, f));
    scans.push_back(f);
  }
  scans[2].erase(scans[2].begin() + 3);  // a torn scan takes the reject path too
  md::JoystickEncoder jenc;
  md::BmsEncoder benc;
  std::vector<CanFrame> joy(50), bms(50);
  for (auto& f : joy) ASSERT_TRUE(jenc.encode({0.1f, 0.2f, 0, true}, f));
  for (auto& f : bms) ASSERT_TRUE(benc.encode_status({48, 1, 50, 20, 0}, f));

  auto laser = std::make_unique<md::LaserReassembler>(cfg);
  md::JoystickDecoder jdec;
  md::BmsDecoder bdec;
  marca::hal::JoystickState js{};
  marca::hal::BatteryStatus bs{};

  const std::uint64_t allocs_before = alloc_count::allocs();
  int complete = 0;
  for (const auto& scan : scans) {
    for (const CanFrame& f : scan) {
      complete += laser->feed(f) == md::LaserReassembler::Feed::kScanComplete ? 1 : 0;
    }
  }
  for (const CanFrame& f : joy) (void)jdec.decode(f, js);
  for (const CanFrame& f : bms) (void)bdec.decode(f, bs);
  (void)jdec.decode(joy.back(), js);  // stuck counter: reject path
  laser->expire(1'000'000'000, 1);
  EXPECT_EQ(alloc_count::allocs() - allocs_before, 0u);
  EXPECT_EQ(complete, 3);
  EXPECT_EQ(jdec.accepted(), 50u);
}
