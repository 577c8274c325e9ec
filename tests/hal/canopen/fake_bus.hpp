// Test doubles for the CANopen master: a scripted drive (SDO server over a map
// object dictionary, CiA 402 state machine, TPDOs on SYNC), plain devices that
// only boot and send heartbeats, and a lockstep bus driven by a fake clock.
// Test code: allocation and std::map are fine here.
// Not sim/devices' DriveEmulator: hal/ tests do not link sim/ (dependencies point
// sim -> hal, and hal/canopen tests build without MARCA_WITH_SIM), and this fake
// misbehaves on purpose where a faithful emulator does not (wrong SDO toggle,
// aborts per object, frozen state machine, wrong mode read-back, no TPDO1). The
// master against the emulator is tested in tests/sim/devices/drive_test.cpp.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <vector>

#include "marca/hal/canopen/drive_pdo.hpp"
#include "marca/hal/canopen/master.hpp"
#include "marca/hal/canopen/protocol.hpp"
#include "marca/hal/canopen/sdo_codec.hpp"

namespace canopen_test {

namespace co = marca::hal::canopen;
using marca::hal::CanFrame;
using co::cia402::PowerState;

constexpr std::int64_t kMs = 1'000'000;

inline std::uint32_t key(std::uint16_t index, std::uint8_t sub) {
  return (static_cast<std::uint32_t>(index) << 8) | sub;
}

class FakeNode {
 public:
  FakeNode(co::NodeId id, std::uint32_t heartbeat_ms) : id_(id), heartbeat_ms_(heartbeat_ms) {}
  virtual ~FakeNode() = default;

  co::NodeId id() const { return id_; }
  co::NmtState nmt() const { return nmt_; }
  bool mute = false;         // sends nothing at all
  bool ignore_reset = false;  // does not answer NMT reset with a boot-up
  std::uint32_t heartbeat_ms() const { return heartbeat_ms_; }

  virtual void on_frame(const CanFrame& f, std::int64_t now_ns, std::vector<CanFrame>& out) {
    co::NmtMessage m{};
    if (co::decode_nmt(f, m) == co::FrameError::kNone && (m.target == 0 || m.target == id_)) {
      on_nmt(m.command, now_ns, out);
    }
  }
  virtual void on_time(std::int64_t now_ns, std::vector<CanFrame>& out) {
    if (mute || !booted_) return;
    if (now_ns >= next_hb_ns_) {
      out.push_back(co::encode_heartbeat(id_, nmt_));
      next_hb_ns_ = now_ns + static_cast<std::int64_t>(heartbeat_ms_) * kMs;
    }
  }
  void set_nmt(co::NmtState s) { nmt_ = s; }

 protected:
  virtual void on_nmt(co::NmtCommand c, std::int64_t now_ns, std::vector<CanFrame>& out) {
    switch (c) {
      case co::NmtCommand::kStart: nmt_ = co::NmtState::kOperational; break;
      case co::NmtCommand::kStop: nmt_ = co::NmtState::kStopped; break;
      case co::NmtCommand::kEnterPreOperational: nmt_ = co::NmtState::kPreOperational; break;
      case co::NmtCommand::kResetNode:
      case co::NmtCommand::kResetCommunication:
        if (ignore_reset) break;
        on_reset();
        nmt_ = co::NmtState::kPreOperational;
        booted_ = true;
        if (!mute) out.push_back(co::encode_heartbeat(id_, co::NmtState::kBootUp));
        next_hb_ns_ = now_ns + static_cast<std::int64_t>(heartbeat_ms_) * kMs;
        break;
    }
  }
  virtual void on_reset() {}

  co::NodeId id_;
  std::uint32_t heartbeat_ms_;
  co::NmtState nmt_{co::NmtState::kPreOperational};
  bool booted_{false};
  std::int64_t next_hb_ns_{0};
};

class FakeDrive : public FakeNode {
 public:
  explicit FakeDrive(co::NodeId id) : FakeNode(id, 100) { on_reset(); }

  // Scripted behaviour.
  bool answer_sdo = true;
  bool break_toggle = false;           // answers segments with the wrong toggle
  bool ignore_controlword = false;     // 402 state machine frozen
  bool fault_reset_works = true;
  bool send_tpdo1 = true;
  std::optional<std::int8_t> mode_display_override;
  std::map<std::uint32_t, std::uint32_t> abort_on_write;  // key -> abort code
  std::uint16_t extra_status_bits = 0x0200;             // "remote"

  // Observations.
  std::vector<CanFrame> sdo_requests;
  std::vector<std::uint16_t> controlwords;
  std::int32_t last_target = 0;
  std::map<std::uint32_t, std::vector<std::uint8_t>> od;

  PowerState state = PowerState::kSwitchOnDisabled;
  std::int32_t velocity = 0;
  std::int32_t position = 0;

  std::uint16_t statusword() const {
    return static_cast<std::uint16_t>(co::cia402::statusword_for(state) | extra_status_bits);
  }
  void inject_fault() { state = PowerState::kFault; }

  void on_frame(const CanFrame& f, std::int64_t now_ns, std::vector<CanFrame>& out) override {
    FakeNode::on_frame(f, now_ns, out);
    if (mute) return;
    const co::CobId c = co::classify(f);
    if (c.node != id_ && c.function != co::Function::kSync) return;
    if (c.function == co::Function::kSdoRx) {
      sdo_requests.push_back(f);
      if (answer_sdo) serve_sdo(f, out);
    } else if (c.function == co::Function::kRpdo1 && nmt_ == co::NmtState::kOperational) {
      co::drive_pdo::Rpdo1 p{};
      if (co::drive_pdo::decode_rpdo1(f, p) == co::FrameError::kNone) {
        controlwords.push_back(p.controlword);
        last_target = p.target_velocity;
        apply_controlword(p.controlword);
      }
    } else if (c.function == co::Function::kSync && nmt_ == co::NmtState::kOperational) {
      velocity = state == PowerState::kOperationEnabled ? last_target : 0;
      position += velocity / 100;
      if (state == PowerState::kQuickStopActive) state = PowerState::kSwitchOnDisabled;
      if (send_tpdo1) out.push_back(co::drive_pdo::encode_tpdo1(id_, {statusword(), velocity}));
      out.push_back(co::drive_pdo::encode_tpdo2(id_, {position}));
    }
  }

 private:
  void on_reset() override {
    od.clear();
    od[key(0x1017, 0)] = {0, 0};
    od[key(0x1016, 1)] = {0, 0, 0, 0};
    od[key(0x6060, 0)] = {1};
    od[key(0x1008, 0)] = {'F', 'a', 'k', 'e', ' ', 'd', 'r', 'i', 'v', 'e', ' ', '4', '0', '2'};
    state = PowerState::kSwitchOnDisabled;
    last_cw_ = 0;
  }

  void apply_controlword(std::uint16_t cw) {
    const bool reset_edge = (cw & 0x80) != 0 && (last_cw_ & 0x80) == 0;
    last_cw_ = cw;
    if (ignore_controlword) return;
    if (state == PowerState::kFault) {
      if (reset_edge && fault_reset_works) state = PowerState::kSwitchOnDisabled;
      return;
    }
    if ((cw & 0x02) == 0) {  // disable voltage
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

  void serve_sdo(const CanFrame& f, std::vector<CanFrame>& out) {
    namespace sdo = co::sdo;
    sdo::Message m{};
    if (sdo::decode_request(f, m) != co::FrameError::kNone) return;
    switch (m.kind) {
      case sdo::Kind::kInitiateDownload: {
        const std::uint32_t k = key(m.index, m.subindex);
        if (auto it = abort_on_write.find(k); it != abort_on_write.end()) {
          out.push_back(sdo::abort_response(id_, m.index, m.subindex, it->second));
          return;
        }
        // CiA 301: a mapping may change only while its PDO is disabled.
        if ((m.index & 0xFE00) == 0x1600 || (m.index & 0xFE00) == 0x1A00) {
          const std::uint16_t comm = static_cast<std::uint16_t>(m.index - 0x200);
          auto it = od.find(key(comm, 1));
          if (it != od.end() && it->second.size() == 4 && (it->second[3] & 0x80) == 0) {
            out.push_back(sdo::abort_response(id_, m.index, m.subindex,
                                              co::sdo_abort::kUnsupportedAccess));
            return;
          }
        }
        if (m.expedited) {
          od[k] = std::vector<std::uint8_t>(m.data.begin(), m.data.begin() + m.len);
        } else {
          rx_key_ = k;
          rx_.clear();
          toggle_ = false;
        }
        out.push_back(sdo::initiate_download_response(id_, m.index, m.subindex));
        return;
      }
      case sdo::Kind::kDownloadSegment: {
        rx_.insert(rx_.end(), m.data.begin(), m.data.begin() + m.len);
        if (m.last) od[rx_key_] = rx_;
        out.push_back(sdo::download_segment_response(id_, break_toggle ? !m.toggle : m.toggle));
        return;
      }
      case sdo::Kind::kInitiateUpload: {
        std::vector<std::uint8_t> v;
        if (m.index == 0x6061 && m.subindex == 0) {
          const auto mode = mode_display_override
                                ? static_cast<std::uint8_t>(*mode_display_override)
                                : od[key(0x6060, 0)].at(0);
          v = {mode};
        } else if (auto it = od.find(key(m.index, m.subindex)); it != od.end()) {
          v = it->second;
        } else {
          out.push_back(sdo::abort_response(id_, m.index, m.subindex, co::sdo_abort::kNoObject));
          return;
        }
        if (v.size() <= 4) {
          out.push_back(sdo::initiate_upload_response_expedited(
              id_, m.index, m.subindex, v.data(), static_cast<std::uint8_t>(v.size())));
        } else {
          tx_ = v;
          tx_off_ = 0;
          out.push_back(sdo::initiate_upload_response_segmented(
              id_, m.index, m.subindex, static_cast<std::uint32_t>(v.size())));
        }
        return;
      }
      case sdo::Kind::kUploadSegment: {
        const std::size_t n = std::min<std::size_t>(7, tx_.size() - tx_off_);
        const bool last = tx_off_ + n >= tx_.size();
        out.push_back(sdo::upload_segment_response(id_, break_toggle ? !m.toggle : m.toggle,
                                                   tx_.data() + tx_off_,
                                                   static_cast<std::uint8_t>(n), last));
        tx_off_ += n;
        return;
      }
      case sdo::Kind::kAbort: aborts_received.push_back(m.abort_code); return;
      case sdo::Kind::kBlock: return;
    }
  }

 public:
  std::vector<std::uint32_t> aborts_received;

 private:
  std::uint16_t last_cw_ = 0;
  std::uint32_t rx_key_ = 0;
  std::vector<std::uint8_t> rx_;
  bool toggle_ = false;
  std::vector<std::uint8_t> tx_;
  std::size_t tx_off_ = 0;
};

// Lockstep bus: each step advances the fake clock, ticks the master, delivers its
// frames to every fake, then delivers the fakes' frames back to the master.
class Bus {
 public:
  explicit Bus(const co::MasterConfig& cfg = co::MasterConfig::wheelchair())
      : master(cfg), drive1(1), drive2(2), laser(3, 100), bms(4, 100), joystick(5, 100) {}

  co::Master master;
  FakeDrive drive1;
  FakeDrive drive2;
  FakeNode laser;
  FakeNode bms;
  FakeNode joystick;
  std::int64_t now_ns = 0;
  std::int64_t step_ns = 10 * kMs;
  std::vector<CanFrame> sent;  // everything the master emitted
  std::vector<co::Event> events;
  std::function<void(std::vector<CanFrame>&)> tamper;  // edit the fakes' frames in flight

  std::vector<FakeNode*> nodes() { return {&drive1, &drive2, &laser, &bms, &joystick}; }

  void step() {
    now_ns += step_ns;
    std::array<CanFrame, co::kMaxFramesPerTick> buf{};
    co::FrameOutput out(buf);
    (void)master.tick(now_ns, out);
    std::vector<CanFrame> replies;
    for (const CanFrame& f : out.frames()) {
      sent.push_back(f);
      for (FakeNode* n : nodes()) n->on_frame(f, now_ns, replies);
    }
    for (FakeNode* n : nodes()) n->on_time(now_ns, replies);
    if (tamper) tamper(replies);
    for (const CanFrame& f : replies) master.on_frame(f, now_ns);
    co::Event e{};
    while (master.poll_event(e)) events.push_back(e);
  }
  void run_ms(std::int64_t ms) {
    const std::int64_t end = now_ns + ms * kMs;
    while (now_ns < end) step();
  }
  // Steps until pred() or the time runs out; returns pred().
  template <typename Pred>
  bool run_until(Pred pred, std::int64_t max_ms = 5000) {
    const std::int64_t end = now_ns + max_ms * kMs;
    while (!pred() && now_ns < end) step();
    return pred();
  }
  bool configure() {
    if (master.configure(now_ns) != co::Result::kOk) return false;
    return run_until([&] { return master.phase() != co::MasterPhase::kConfiguring; });
  }
  bool start() {
    if (!configure() || master.phase() != co::MasterPhase::kConfigured) return false;
    if (master.start(now_ns) != co::Result::kOk) return false;
    run_ms(50);
    return master.phase() == co::MasterPhase::kRunning;
  }
  bool enable() {
    if (!start()) return false;
    if (master.enable_drives(now_ns) != co::Result::kOk) return false;
    return run_until([&] {
      return master.drive(0).state == PowerState::kOperationEnabled &&
             master.drive(1).state == PowerState::kOperationEnabled;
    });
  }
  bool has_event(co::EventKind k) const {
    for (const auto& e : events) {
      if (e.kind == k) return true;
    }
    return false;
  }
  // Controlwords of the RPDO1s the master sent to `node` from index `from` of sent.
  std::vector<std::uint16_t> controlwords_to(co::NodeId node, std::size_t from = 0) const {
    std::vector<std::uint16_t> cws;
    for (std::size_t i = from; i < sent.size(); ++i) {
      co::drive_pdo::Rpdo1 p{};
      if (sent[i].id == 0x200u + node &&
          co::drive_pdo::decode_rpdo1(sent[i], p) == co::FrameError::kNone) {
        cws.push_back(p.controlword);
      }
    }
    return cws;
  }
};

}  // namespace canopen_test
