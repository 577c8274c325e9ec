// Scripted fake devices for the CanHal and Controller tests, each on its own
// node of a VirtualBus: a CiA 402 drive (NMT, expedited SDO server over a small
// fixed object dictionary, power state machine, TPDO1/TPDO2 on SYNC, EMCY), the
// laser (scans from the hal/devices encoder), the BMS and the user-input module
// (joystick plus the human channel: prompts in, replies and commands out). The
// Bench ties them to a SimClock: every sleep of the controller steps the bus
// and the devices, so a run is deterministic and replays exactly.
// Allocation-free on purpose: the allocation test runs them in the same process.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "marca/hal/can/virtual_bus.hpp"
#include "marca/hal/canhal/device_layout.hpp"
#include "marca/hal/canopen/drive_pdo.hpp"
#include "marca/hal/canopen/protocol.hpp"
#include "marca/hal/canopen/sdo_codec.hpp"
#include "marca/hal/devices/bms.hpp"
#include "marca/hal/devices/joystick.hpp"
#include "marca/hal/devices/laser.hpp"
#include "marca/hal/hmi/hmi.hpp"
#include "marca/rt/clock.hpp"

namespace canhal_test {

namespace co = marca::hal::canopen;
namespace dev = marca::hal::devices;
using marca::hal::CanFrame;
using marca::hal::SendResult;
using marca::hal::RecvResult;
using marca::hal::can::VirtualBus;
using co::cia402::PowerState;

constexpr std::int64_t kMs = 1'000'000;

// Outgoing frames the node could not queue yet (its TX queue is 32 deep).
template <std::size_t N>
class Outbox {
 public:
  bool push(const CanFrame& f) {
    if (count_ == N) {
      ++overflow;
      return false;
    }
    q_[(head_ + count_) % N] = f;
    ++count_;
    return true;
  }
  void pump(VirtualBus::Node& port) {
    while (count_ > 0 && port.send(q_[head_]) == SendResult::kOk) {
      head_ = (head_ + 1) % N;
      --count_;
    }
  }
  void clear() { head_ = count_ = 0; }
  std::size_t size() const { return count_; }
  std::uint64_t overflow{0};

 private:
  std::array<CanFrame, N> q_{};
  std::size_t head_{0};
  std::size_t count_{0};
};

class FakeNode {
 public:
  FakeNode(co::NodeId id, std::uint32_t heartbeat_ms) : id_(id), heartbeat_ms_(heartbeat_ms) {}
  virtual ~FakeNode() = default;

  void attach(VirtualBus& bus, bool fd) {
    marca::hal::can::VirtualNodeOptions o{};
    o.fd = fd;
    port_ = bus.attach(o);
  }
  VirtualBus::Node& port() { return *port_; }

  // Scripted behaviour.
  bool mute = false;          // sends nothing at all (and never boots)
  bool ignore_reset = false;  // never answers NMT reset with a boot-up
  bool heartbeat = true;      // false: boots, then its heartbeat stops
  co::NodeId id() const { return id_; }
  co::NmtState nmt() const { return nmt_; }
  bool operational() const { return booted_ && nmt_ == co::NmtState::kOperational; }

  void step(std::int64_t now_ns) {
    CanFrame f{};
    for (int i = 0; i < 256 && port_->receive(f) == RecvResult::kFrame; ++i) on_frame(f, now_ns);
    if (!mute && booted_ && heartbeat && now_ns >= next_hb_ns_) {
      (void)out_.push(co::encode_heartbeat(id_, nmt_));
      next_hb_ns_ = now_ns + static_cast<std::int64_t>(heartbeat_ms_) * kMs;
    }
    if (!mute) on_time(now_ns);
    if (mute) out_.clear();
    out_.pump(*port_);
  }
  void send(const CanFrame& f) { (void)out_.push(f); }
  // Reboots on its own (a power glitch): boot-up, pre-operational.
  void reboot(std::int64_t now_ns) { do_reset(now_ns); }

 protected:
  virtual void on_frame(const CanFrame& f, std::int64_t now_ns) {
    co::NmtMessage m{};
    if (co::decode_nmt(f, m) != co::FrameError::kNone || (m.target != 0 && m.target != id_)) return;
    switch (m.command) {
      case co::NmtCommand::kStart: nmt_ = co::NmtState::kOperational; break;
      case co::NmtCommand::kStop: nmt_ = co::NmtState::kStopped; break;
      case co::NmtCommand::kEnterPreOperational: nmt_ = co::NmtState::kPreOperational; break;
      case co::NmtCommand::kResetNode:
      case co::NmtCommand::kResetCommunication:
        if (!ignore_reset && !mute) do_reset(now_ns);
        break;
    }
  }
  virtual void on_time(std::int64_t /*now_ns*/) {}
  virtual void on_reset() {}

  void do_reset(std::int64_t now_ns) {
    on_reset();
    nmt_ = co::NmtState::kPreOperational;
    booted_ = true;
    (void)out_.push(co::encode_heartbeat(id_, co::NmtState::kBootUp));
    next_hb_ns_ = now_ns + static_cast<std::int64_t>(heartbeat_ms_) * kMs;
  }

  co::NodeId id_;
  std::uint32_t heartbeat_ms_;
  VirtualBus::Node* port_{nullptr};
  co::NmtState nmt_{co::NmtState::kPreOperational};
  bool booted_{false};
  std::int64_t next_hb_ns_{0};
  Outbox<256> out_;
};

class FakeDrive final : public FakeNode {
 public:
  explicit FakeDrive(co::NodeId id) : FakeNode(id, 100) { on_reset(); }

  // Scripted behaviour.
  bool answer_sdo = true;
  bool send_tpdo1 = true;
  bool ignore_controlword = false;
  std::uint16_t abort_index = 0;  // SDO download of this index is aborted with abort_code
  std::uint32_t abort_code = co::sdo_abort::kValueRange;
  std::uint16_t extra_status_bits = 0x0200;  // "remote"
  std::int32_t tpdo1_velocity_override = 0;  // != 0: reported instead of the real velocity
  std::uint8_t tpdo1_len = co::drive_pdo::kTpdo1Len;

  // Observations.
  PowerState state = PowerState::kSwitchOnDisabled;
  std::int32_t target = 0;
  double position_units = 0.0;
  std::uint64_t rpdo_count = 0;
  std::uint64_t sdo_requests = 0;
  std::array<std::uint16_t, 64> cw_ring{};
  std::uint16_t last_cw = 0;

  std::uint16_t controlword_at(std::uint64_t k) const { return cw_ring[k % cw_ring.size()]; }
  std::uint16_t statusword() const {
    return static_cast<std::uint16_t>(co::cia402::statusword_for(state) | extra_status_bits);
  }
  void inject_fault() { state = PowerState::kFault; }
  void emcy(std::uint16_t code, std::uint8_t reg) {
    co::Emcy e{};
    e.code = code;
    e.error_register = reg;
    send(co::encode_emcy(id_, e));
  }
  std::uint32_t od_value(std::uint16_t index, std::uint8_t sub) const {
    for (std::size_t i = 0; i < od_count_; ++i) {
      if (od_[i].index == index && od_[i].sub == sub) return od_[i].value;
    }
    return 0xFFFFFFFFu;
  }

 protected:
  void on_frame(const CanFrame& f, std::int64_t now_ns) override {
    FakeNode::on_frame(f, now_ns);
    if (mute || !booted_) return;
    const co::CobId c = co::classify(f);
    if (c.function == co::Function::kSdoRx && c.node == id_) {
      ++sdo_requests;
      if (answer_sdo) serve_sdo(f);
    } else if (c.function == co::Function::kRpdo1 && c.node == id_ && operational()) {
      co::drive_pdo::Rpdo1 p{};
      if (co::drive_pdo::decode_rpdo1(f, p) == co::FrameError::kNone) {
        cw_ring[rpdo_count % cw_ring.size()] = p.controlword;
        ++rpdo_count;
        target = p.target_velocity;
        apply_controlword(p.controlword);
      }
    } else if (c.function == co::Function::kSync && operational()) {
      const double dt = last_sync_ns_ == 0 ? 0.0 : static_cast<double>(now_ns - last_sync_ns_) * 1e-9;
      last_sync_ns_ = now_ns;
      velocity_ = state == PowerState::kOperationEnabled ? target : 0;
      position_units += static_cast<double>(velocity_) * dt;  // units/s * s (1000 units/rad both)
      if (state == PowerState::kQuickStopActive) state = PowerState::kSwitchOnDisabled;
      if (send_tpdo1) {
        CanFrame t = co::drive_pdo::encode_tpdo1(
            id_, {statusword(), tpdo1_velocity_override != 0 ? tpdo1_velocity_override : velocity_});
        t.len = tpdo1_len;
        send(t);
      }
      send(co::drive_pdo::encode_tpdo2(id_, {static_cast<std::int32_t>(std::lround(position_units))}));
    }
  }

 private:
  struct Entry {
    std::uint16_t index;
    std::uint8_t sub;
    std::uint32_t value;
  };

  void on_reset() override {
    od_count_ = 0;
    state = PowerState::kSwitchOnDisabled;
    last_cw = 0;
    last_sync_ns_ = 0;
    put(0x6060, 0, 1);
  }
  void put(std::uint16_t index, std::uint8_t sub, std::uint32_t v) {
    for (std::size_t i = 0; i < od_count_; ++i) {
      if (od_[i].index == index && od_[i].sub == sub) {
        od_[i].value = v;
        return;
      }
    }
    if (od_count_ < od_.size()) od_[od_count_++] = Entry{index, sub, v};
  }

  void apply_controlword(std::uint16_t cw) {
    const bool reset_edge = (cw & 0x80) != 0 && (last_cw & 0x80) == 0;
    last_cw = cw;
    if (ignore_controlword) return;
    if (state == PowerState::kFault) {
      if (reset_edge) state = PowerState::kSwitchOnDisabled;
      return;
    }
    if ((cw & 0x02) == 0) {
      state = PowerState::kSwitchOnDisabled;
      return;
    }
    const bool quick_stop = (cw & 0x04) == 0;
    const unsigned low = cw & 0x0F;
    switch (state) {
      case PowerState::kSwitchOnDisabled:
        if (!quick_stop && (low & 0x7) == 0x6) state = PowerState::kReadyToSwitchOn;
        break;
      case PowerState::kReadyToSwitchOn:
        if (quick_stop) state = PowerState::kSwitchOnDisabled;
        else if ((low & 0x7) == 0x7) state = PowerState::kSwitchedOn;
        break;
      case PowerState::kSwitchedOn:
        if (quick_stop) state = PowerState::kSwitchOnDisabled;
        else if (low == 0xF) state = PowerState::kOperationEnabled;
        else if (low == 0x6) state = PowerState::kReadyToSwitchOn;
        break;
      case PowerState::kOperationEnabled:
        if (quick_stop) state = PowerState::kQuickStopActive;
        else if (low == 0x7) state = PowerState::kSwitchedOn;
        else if (low == 0x6) state = PowerState::kReadyToSwitchOn;
        break;
      default: break;
    }
  }

  void serve_sdo(const CanFrame& f) {
    namespace sdo = co::sdo;
    sdo::Message m{};
    if (sdo::decode_request(f, m) != co::FrameError::kNone) return;
    if (m.kind == sdo::Kind::kInitiateDownload) {
      if (abort_index != 0 && m.index == abort_index) {
        send(sdo::abort_response(id_, m.index, m.subindex, abort_code));
        return;
      }
      std::uint32_t v = 0;
      for (std::uint8_t i = 0; i < m.len && i < 4; ++i) v |= static_cast<std::uint32_t>(m.data[i]) << (8 * i);
      put(m.index, m.subindex, v);
      send(sdo::initiate_download_response(id_, m.index, m.subindex));
    } else if (m.kind == sdo::Kind::kInitiateUpload) {
      const std::uint16_t index = m.index == 0x6061 ? 0x6060 : m.index;
      const std::uint32_t v = od_value(index, m.subindex);
      if (v == 0xFFFFFFFFu) {
        send(sdo::abort_response(id_, m.index, m.subindex, co::sdo_abort::kNoObject));
        return;
      }
      const std::uint8_t b[4] = {static_cast<std::uint8_t>(v), static_cast<std::uint8_t>(v >> 8),
                                 static_cast<std::uint8_t>(v >> 16), static_cast<std::uint8_t>(v >> 24)};
      send(sdo::initiate_upload_response_expedited(id_, m.index, m.subindex, b, m.index == 0x6061 ? 1 : 4));
    }
  }

  std::array<Entry, 40> od_{};
  std::size_t od_count_{0};
  std::int32_t velocity_{0};
  std::int64_t last_sync_ns_{0};
};

class FakeLaser final : public FakeNode {
 public:
  explicit FakeLaser(const dev::LaserConfig& cfg) : FakeNode(cfg.node, 100), enc_(cfg), cfg_(cfg) {
    for (std::size_t i = 0; i < cfg.beam_count; ++i) ranges_[i] = 5.0f;
  }
  bool scanning = true;
  bool drop_one_segment = false;  // next scan: segment 1 is not sent (a torn scan)
  bool frozen = false;            // scans keep coming with identical ranges (stuck laser)
  std::uint32_t seq = 0;
  std::uint64_t scans_sent = 0;

 protected:
  void on_time(std::int64_t now_ns) override {
    if (!operational() || !scanning || now_ns < next_scan_ns_) return;
    next_scan_ns_ = now_ns + 1'000'000'000 / cfg_.rate_hz;
    std::array<CanFrame, dev::laser::kMaxFramesPerScan> frames{};
    // A real scanner's ranges jitter by a millimetre or so from scan to scan;
    // identical scans while moving mean a frozen laser (SafetyMonitor checks it).
    if (!frozen) ranges_[0] = (seq % 2 == 0) ? 5.0f : 5.001f;
    const std::size_t n = enc_.encode({ranges_.data(), cfg_.beam_count}, seq++,
                                      static_cast<std::uint32_t>(now_ns / 1000), frames);
    for (std::size_t i = 0; i < n; ++i) {
      if (drop_one_segment && i == 2) continue;
      send(frames[i]);
    }
    drop_one_segment = false;
    ++scans_sent;
  }

 private:
  dev::LaserEncoder enc_;
  dev::LaserConfig cfg_;
  std::array<float, dev::laser::kMaxBeams> ranges_{};
  std::int64_t next_scan_ns_{0};
};

class FakeBms final : public FakeNode {
 public:
  explicit FakeBms(co::NodeId id) : FakeNode(id, 100), enc_(id) {
    status.voltage_v = 25.2f;
    status.current_a = 3.0f;
    status.state_of_charge_pct = 80.0f;
    status.temperature_c = 30.0f;
  }
  marca::hal::BatteryStatus status{};
  std::uint32_t alarms = 0;

 protected:
  void on_time(std::int64_t now_ns) override {
    if (!operational()) return;
    if (now_ns >= next_ns_) {
      next_ns_ = now_ns + 100 * kMs;
      CanFrame f{};
      if (enc_.encode_status(status, f)) send(f);
    }
    if (enc_.alarm_due(now_ns / kMs, alarms)) {
      CanFrame f{};
      if (enc_.encode_alarm(alarms, f)) send(f);
    }
  }

 private:
  dev::BmsEncoder enc_;
  std::int64_t next_ns_{0};
};

class FakeJoystick final : public FakeNode {
 public:
  static constexpr std::size_t kPromptLog = 256;  // a ring: the newest kPromptLog prompts

  explicit FakeJoystick(co::NodeId id) : FakeNode(id, 100), prompt_decoder(id), enc_(id) {
    state.deadman = true;
  }
  marca::hal::JoystickState state{};
  bool sending = true;

  // Human channel, module side.
  marca::hal::hmi::PromptDecoder prompt_decoder;
  std::uint64_t prompts_seen = 0;  // accepted prompts (the ring below holds the newest)
  std::array<marca::hal::hmi::Prompt, kPromptLog> prompts{};
  std::uint16_t command_seq = 0;

  const marca::hal::hmi::Prompt& prompt_at(std::uint64_t k) const { return prompts[k % kPromptLog]; }
  bool reply(std::uint16_t prompt_seq, marca::hal::hmi::ReplyKind kind, std::uint8_t choice = 0) {
    marca::hal::hmi::Reply r{};
    r.prompt_seq = prompt_seq;
    r.kind = kind;
    r.choice = choice;
    CanFrame f{};
    if (!marca::hal::hmi::encode(r, f, id_)) return false;
    send(f);
    return true;
  }
  // Numbers commands itself, like the real module (+1 per command).
  bool command(marca::hal::hmi::UserCommandKind kind, std::uint16_t place = marca::hal::hmi::kNoPlace) {
    marca::hal::hmi::UserCommand c{};
    c.seq = static_cast<std::uint16_t>(command_seq + 1u);
    c.kind = kind;
    c.place = place;
    CanFrame f{};
    if (!marca::hal::hmi::encode(c, f, id_)) return false;
    command_seq = c.seq;
    send(f);
    return true;
  }

 protected:
  void on_frame(const CanFrame& f, std::int64_t now_ns) override {
    FakeNode::on_frame(f, now_ns);
    if (!f.is_extended() && f.id == 0x080 && f.len == 0 && operational() && sending) {
      CanFrame out{};
      if (enc_.encode(state, out)) send(out);
    }
    if (!f.is_extended() && f.id == marca::hal::hmi::prompt_id(id_)) {
      marca::hal::hmi::Prompt p{};
      if (prompt_decoder.decode(f, p) == marca::hal::hmi::Reject::kNone) {
        prompts[prompts_seen % kPromptLog] = p;
        ++prompts_seen;
      }
    }
  }

 private:
  dev::JoystickEncoder enc_;
};

// The whole chair on a VirtualBus. port() is the controller's CanPort.
class Bench {
 public:
  explicit Bench(const marca::hal::canhal::DeviceLayout& layout = marca::hal::canhal::DeviceLayout::wheelchair(),
                 bool fd = true)
      : left(layout.node(marca::hal::Device::kLeftDrive).id),
        right(layout.node(marca::hal::Device::kRightDrive).id),
        laser(layout.laser_config()),
        bms(layout.node(marca::hal::Device::kBms).id),
        joystick(layout.node(marca::hal::Device::kJoystick).id) {
    marca::hal::can::VirtualNodeOptions o{};
    o.fd = fd;
    port_ = bus.attach(o);
    for (FakeNode* n : nodes()) n->attach(bus, fd);
    clock.set_sleep_hook(&Bench::hook, this);
  }
  Bench(const Bench&) = delete;
  Bench& operator=(const Bench&) = delete;

  VirtualBus bus{7};
  FakeDrive left;
  FakeDrive right;
  FakeLaser laser;
  FakeBms bms;
  FakeJoystick joystick;
  marca::rt::SimClock clock{1'000'000'000};  // start at 1 s: 0 means "never" in places
  bool frozen = false;  // devices stop reacting (the bus still runs)

  VirtualBus::Node& port() { return *port_; }
  std::array<FakeNode*, 5> nodes() { return {&left, &right, &laser, &bms, &joystick}; }

  // Steps the bus and the devices up to now_ns (in 1 ms steps).
  void advance(std::int64_t from_ns, std::int64_t to_ns) {
    std::int64_t t = from_ns;
    do {
      t = std::min(to_ns, t + kMs);
      bus.step(t);
      if (!frozen) {
        for (FakeNode* n : nodes()) n->step(t);
      }
      bus.step(t);
    } while (t < to_ns);
  }
  // Moves time without a controller (the test plays the loop).
  void sleep_ms(std::int64_t ms) { (void)clock.sleep_until(clock.now_ns() + ms * kMs); }

 private:
  static void hook(void* ctx, std::int64_t from, std::int64_t to) noexcept {
    static_cast<Bench*>(ctx)->advance(from, to);
  }
  VirtualBus::Node* port_{nullptr};
};

}  // namespace canhal_test
