// libFuzzer harness for CanHal's receive path: the input is a stream of frames
// (id, flags, len, data) delivered to a running CanHal between cycles, with the
// fake devices on the bus. The snapshot must stay bounded, and whenever the
// HAL no longer trusts the drives, the next RPDO1s must command quick stop.
// Flag bit 0x80 puts a frame on the human channel (0x285/0x385), bit 0x40 also
// turns its bytes into a prompt for the next write: every reply and command
// delivered must pass hmi::check, at most kHumanPerCycle of each per cycle.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>

#include "fake_devices.hpp"
#include "marca/hal/canhal/can_hal.hpp"

namespace {
using namespace canhal_test;

struct World {
  World() : bench(), hal(bench.port(), bench.clock) {
    rogue.attach(bench.bus, true);
    if (!hal.init().ok || !hal.configure().ok || !hal.activate().ok) std::abort();
  }
  Bench bench;
  marca::hal::canhal::CanHal hal;
  FakeNode rogue{9, 100};
  marca::hal::SensorSnapshot snap{};
  marca::hal::ActuatorCommand cmd{};
  void cycle() {
    const std::int64_t now = bench.clock.now_ns();
    (void)hal.read(now, snap);
    const marca::hal::HumanInbox& h = snap.human;
    if (h.reply_count > marca::hal::kHumanPerCycle || h.command_count > marca::hal::kHumanPerCycle) {
      std::abort();
    }
    for (std::size_t i = 0; i < h.reply_count; ++i) {
      if (marca::hal::hmi::check(h.replies[i]) != marca::hal::hmi::Reject::kNone) std::abort();
    }
    for (std::size_t i = 0; i < h.command_count; ++i) {
      if (marca::hal::hmi::check(h.commands[i]) != marca::hal::hmi::Reject::kNone) std::abort();
    }
    (void)hal.write(now, cmd);
    cmd.human = {};
    rogue.step(now);
    bench.sleep_ms(10);
  }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto w = std::make_unique<World>();
  w->cmd.enable = true;
  for (int i = 0; i < 30; ++i) w->cycle();
  std::size_t pos = 0;
  int in_cycle = 0;
  while (pos + 4 <= size) {
    CanFrame f{};
    f.id = (static_cast<std::uint32_t>(data[pos]) << 8 | data[pos + 1]) & 0x7FF;
    const std::uint8_t control = data[pos + 2];
    f.flags = control & (CanFrame::kExtended | CanFrame::kRtr | CanFrame::kFd);
    if ((control & 0x80u) != 0) f.id = (data[pos] & 1u) != 0 ? 0x385 : 0x285;
    if (f.is_fd()) f.flags &= static_cast<std::uint8_t>(~CanFrame::kRtr);
    const std::uint8_t want = data[pos + 3];
    pos += 4;
    f.len = f.is_fd() ? marca::hal::fd_len_for(static_cast<std::uint8_t>(want % 65))
                      : static_cast<std::uint8_t>(want % 9);
    for (std::uint8_t i = 0; i < f.len && pos < size; ++i) f.data[i] = data[pos++];
    w->rogue.send(f);
    if ((control & 0x40u) != 0) {
      marca::hal::hmi::Prompt p{};
      p.seq = static_cast<std::uint16_t>(f.data[0] | f.data[1] << 8);
      p.kind = static_cast<marca::hal::hmi::PromptKind>(f.data[2]);
      p.param = static_cast<std::uint16_t>(f.data[3] | f.data[4] << 8);
      p.timeout_s = f.data[5];
      (void)w->cmd.human.push(p);  // refused by check() or sent: never a crash
    }
    if (++in_cycle == 16) {
      in_cycle = 0;
      w->cycle();
    }
  }
  for (int i = 0; i < 5; ++i) w->cycle();
  for (const auto& wheel : w->snap.wheels) {
    if (!std::isfinite(wheel.velocity_rad_s) || std::fabs(wheel.velocity_rad_s) > 40.0f) std::abort();
  }
  if (std::fabs(w->snap.joystick.x) > 1.0f || std::fabs(w->snap.joystick.y) > 1.0f) std::abort();
  if (!w->snap.drives_trusted) {
    const std::uint64_t from = w->bench.right.rpdo_count;
    for (int i = 0; i < 3; ++i) w->cycle();
    for (std::uint64_t k = from; k < w->bench.right.rpdo_count; ++k) {
      if (w->bench.right.controlword_at(k) != co::cia402::kCmdQuickStop) std::abort();
    }
  }
  return 0;
}
