// CanGateway: joins the simulator's VirtualBus to a real CAN interface for
// `marca chair` (SITL). One VirtualBus node sits where the controller's node
// sits in `marca sim`; each 1 ms simulator step, pump() moves the frames the
// interface received onto that node (they reach the emulated devices at the
// next bus step) and the devices' frames the node received out to the
// interface. Both sides are hal::CanPort (a SocketCanPort and a VirtualBus
// node in `marca chair`, fakes in the tests).
//
// Bounded and allocation-free: at most max_frames_per_step each way per
// pump. A frame the node refuses (TX queue full) waits for the next pump, in
// order; one the interface refuses with a full TX queue is retried at the next
// pumps, tx_retries times at most, then dropped and counted. On a classic
// interface the devices' CAN FD frames are dropped and counted (fd_dropped):
// the host warns once.
//
// BusStats counts what crossed, by CANopen service (CiA 301 predefined
// connection set) and COB-ID, frames per second, and watches the controller's
// heartbeat (0x700 + its node id, 0x77F by default).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "marca/hal/can_port.hpp"
#include "marca/simrun/bridge_port.hpp"

namespace marca::simrun {

enum class CanService : std::uint8_t {
  kNmt,
  kSync,
  kEmcy,
  kTime,
  kTpdo1,
  kTpdo2,
  kTpdo3,
  kTpdo4,
  kRpdo1,
  kRpdo2,
  kRpdo3,
  kRpdo4,
  kSdoTx,      // server -> client (0x580 + node)
  kSdoRx,      // client -> server (0x600 + node)
  kHeartbeat,  // NMT error control (0x700 + node): boot-up and heartbeat
  kHuman,      // the human channel of the user-input module (docs/hmi.md: 0x205, 0x285, 0x385)
  kOther,      // anything else (extended ids, unassigned standard ids)
};
inline constexpr std::size_t kCanServiceCount = 17;
[[nodiscard]] const char* to_string(CanService s) noexcept;
// `human_node`: the user-input module's node id (its RPDO1/TPDO2/TPDO3 carry the human channel).
[[nodiscard]] CanService classify(const hal::CanFrame& f, std::uint8_t human_node = 5) noexcept;

// Which way a frame crossed the gateway.
enum class Direction : std::uint8_t {
  kToChair,    // interface -> virtual bus: the controller's frames
  kFromChair,  // virtual bus -> interface: the devices' frames
};

class BusStats {
 public:
  static constexpr std::size_t kStandardIds = 0x800;

  explicit BusStats(std::uint8_t controller_id = 127,
                    std::int64_t heartbeat_timeout_ns = 300'000'000) noexcept
      : heartbeat_id_(0x700u + controller_id), heartbeat_timeout_ns_(heartbeat_timeout_ns) {}

  void count(const hal::CanFrame& f, Direction d, std::int64_t now_ns) noexcept;
  // Advances the heartbeat watch and the frames-per-second window.
  void tick(std::int64_t now_ns) noexcept;

  [[nodiscard]] std::uint64_t frames() const noexcept { return frames_[0] + frames_[1]; }
  [[nodiscard]] std::uint64_t frames(Direction d) const noexcept {
    return frames_[static_cast<std::size_t>(d)];
  }
  [[nodiscard]] std::uint64_t service(CanService s, Direction d) const noexcept {
    return services_[static_cast<std::size_t>(s)][static_cast<std::size_t>(d)];
  }
  // Frames with this standard id (both ways); extended ids count in extended().
  [[nodiscard]] std::uint64_t by_id(std::uint32_t id) const noexcept {
    return id < kStandardIds ? by_id_[id] : 0;
  }
  [[nodiscard]] std::uint64_t extended() const noexcept { return extended_; }
  [[nodiscard]] std::uint64_t peak_frames_per_s() const noexcept { return peak_per_s_; }
  [[nodiscard]] std::uint64_t last_second_frames() const noexcept { return last_second_; }

  // ---- the controller's heartbeat (frames from the interface with its id)
  [[nodiscard]] std::uint32_t heartbeat_id() const noexcept { return heartbeat_id_; }
  [[nodiscard]] std::int64_t heartbeat_timeout_ns() const noexcept { return heartbeat_timeout_ns_; }
  [[nodiscard]] std::uint64_t heartbeats() const noexcept { return heartbeats_; }
  [[nodiscard]] bool heartbeat_seen() const noexcept { return heartbeats_ > 0; }
  // Seen before, and none for longer than the timeout.
  [[nodiscard]] bool heartbeat_lost() const noexcept { return lost_; }
  [[nodiscard]] std::uint64_t heartbeat_losses() const noexcept { return losses_; }
  [[nodiscard]] std::int64_t first_heartbeat_ns() const noexcept { return first_hb_ns_; }
  [[nodiscard]] std::int64_t last_heartbeat_ns() const noexcept { return last_hb_ns_; }
  [[nodiscard]] std::int64_t lost_since_ns() const noexcept { return lost_since_ns_; }

 private:
  std::uint32_t heartbeat_id_;
  std::int64_t heartbeat_timeout_ns_;
  std::array<std::array<std::uint64_t, 2>, kCanServiceCount> services_{};
  std::array<std::uint64_t, kStandardIds> by_id_{};
  std::uint64_t extended_{0};
  std::array<std::uint64_t, 2> frames_{};
  std::int64_t window_start_ns_{-1};
  std::uint64_t window_frames_{0};
  std::uint64_t last_second_{0};
  std::uint64_t peak_per_s_{0};
  std::uint64_t heartbeats_{0};
  std::int64_t first_hb_ns_{-1};
  std::int64_t last_hb_ns_{-1};
  std::int64_t lost_since_ns_{-1};
  std::uint64_t losses_{0};
  bool lost_{false};
};

struct GatewayConfig {
  std::size_t max_frames_per_step{256};  // each way, per pump
  std::uint32_t tx_retries{20};  // pumps a frame the interface refused (TX queue full) is retried
};

struct GatewayCounters {
  std::uint64_t to_chair{0};          // interface -> node
  std::uint64_t from_chair{0};        // node -> interface
  std::uint64_t dropped_to_chair{0};  // the node refused them (bus-off, not sendable)
  std::uint64_t dropped_from_chair{
      0};  // the interface refused them, or still had no room after the retries
  std::uint64_t fd_dropped{0};      // CAN FD frames from the devices on a classic interface
  std::uint64_t interface_full{0};  // kQueueFull answers of the interface (each retried)
  std::uint64_t node_full{0};       // the node's TX queue was full (the frame waited)
  std::uint64_t rx_errors{0};       // the interface's receive() errors
  std::uint64_t budget_hits{0};     // a pump moved max_frames_per_step one way (the rest waited)
  [[nodiscard]] std::uint64_t dropped() const noexcept {
    return dropped_to_chair + dropped_from_chair + fd_dropped;
  }
};

class CanGateway {
 public:
  // `iface`: the real interface (its fd_enabled() says whether FD frames may
  // go out); `node`: the VirtualBus node. Both must outlive the gateway.
  CanGateway(hal::CanPort& iface, hal::CanPort& node, const GatewayConfig& cfg = {}) noexcept
      : iface_(iface), node_(node), cfg_(cfg) {}

  // Moves frames both ways (interface -> node first); records what crossed
  // (stamped now_ns) and counts it. Returns the frames moved.
  std::size_t pump(std::int64_t now_ns, FrameRecorder* rec = nullptr,
                   BusStats* stats = nullptr) noexcept;

  [[nodiscard]] const GatewayCounters& counters() const noexcept { return counters_; }

 private:
  hal::CanPort& iface_;
  hal::CanPort& node_;
  GatewayConfig cfg_;
  GatewayCounters counters_{};
  hal::CanFrame held_to_chair_{};
  bool have_to_chair_{false};
  hal::CanFrame held_from_chair_{};
  bool have_from_chair_{false};
  std::uint32_t tries_{0};
};

// The bus side of a `marca chair` run, for bus.json and the printed summary.
struct BusReport {
  std::string interface;
  bool fd{false};
  int mtu{0};
  double duration_s{0.0};
  double mission_start_s{-1.0};  // -1: the drives were never enabled
  GatewayCounters gateway{};
  hal::CanCounters interface_counters{};
  std::uint64_t node_overflow{0};  // the gateway node's receive queue overflowed (frames lost)
  std::uint64_t late_steps{0};     // simulator steps that woke more than 1 ms late
  double max_late_ms{0.0};
  std::uint64_t slips{0};  // times the simulator fell 100 ms behind and gave the time up
};

[[nodiscard]] std::string format_bus_json(const BusReport& r, const BusStats& s);
[[nodiscard]] std::string format_bus_text(const BusReport& r, const BusStats& s);

}  // namespace marca::simrun
