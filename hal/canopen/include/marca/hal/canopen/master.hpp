// Master: the CANopen master for the wheelchair bus as one passive engine (the
// lely-core model). It owns the NMT master, SYNC and heartbeat producers,
// heartbeat and EMCY consumers, the SDO clients, the drive configuration
// sequence and the CiA 402 state machines. The caller feeds on_frame() with
// received frames and calls tick() once per cycle with the time; tick() writes
// the frames due into the caller's FrameOutput. No heap, no clock, no threads.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "marca/hal/can_frame.hpp"
#include "marca/hal/canopen/drive402.hpp"
#include "marca/hal/canopen/drive_pdo.hpp"
#include "marca/hal/canopen/frame_output.hpp"
#include "marca/hal/canopen/protocol.hpp"
#include "marca/hal/canopen/sdo_client.hpp"
#include "marca/hal/canopen/text.hpp"
#include "marca/rt/ring.hpp"

namespace marca::hal::canopen {

inline constexpr std::size_t kMaxNodes = 8;
inline constexpr std::size_t kMaxDrives = 4;
inline constexpr std::size_t kMaxConfigSteps = 32;
inline constexpr std::size_t kNmtQueueDepth = 4;
inline constexpr std::size_t kEventQueueDepth = 32;  // power of two (rt::Ring)
// An output buffer of this many frames never overflows in one tick.
inline constexpr std::size_t kMaxFramesPerTick = 2 + kNmtQueueDepth + kMaxDrives + kMaxNodes;

enum class NodeRole : std::uint8_t {
  kDrive,   // CiA 402 wheel drive: configured by SDO, RPDO1/TPDO1/TPDO2 handled here
  kDevice,  // another CANopen node (laser, BMS, joystick): NMT + heartbeat + EMCY only;
            // its PDOs are left to the device codecs
};

struct NodeConfig {
  NodeId id{0};
  const char* name{"node"};  // not copied: must outlive the Master (reasons print it)
  NodeRole role{NodeRole::kDevice};
  std::uint32_t boot_timeout_ms{2000};
  std::uint32_t heartbeat_timeout_ms{300};  // consumer limit for this node's heartbeat
};

struct DriveSettings {
  std::int8_t mode{3};                       // 0x6060: 3 profile velocity, 9 cyclic sync velocity
  std::int16_t quick_stop_option{2};         // 0x605A: 2 = quick-stop ramp, then Switch on disabled
  std::uint16_t producer_heartbeat_ms{100};  // 0x1017 written to each drive
  std::uint16_t controller_timeout_ms{300};  // 0x1016:01, drive's limit for our heartbeat
  std::uint8_t rpdo_transmission_type{1};    // 0x1400:02: 1 = apply at the next SYNC
  std::uint8_t tpdo_transmission_type{1};    // 0x1800:02 / 0x1801:02: 1 = every SYNC
  drive_pdo::Scaling scaling{};
  double max_velocity_rad_s{20.0};        // commands beyond are refused
  double plausible_velocity_rad_s{40.0};  // TPDO1 velocities beyond are rejected as bad frames
  std::uint32_t step_timeout_ms{500};     // each CiA 402 transition
  std::uint32_t tpdo_timeout_ms{100};     // TPDO1 older than this while running = stale
  std::uint32_t sdo_timeout_ms{200};
};

struct MasterConfig {
  std::array<NodeConfig, kMaxNodes> nodes{};
  std::size_t node_count{0};
  NodeId controller_id{127};
  std::uint32_t sync_period_us{10'000};    // 0 = no SYNC (RPDOs then go out every tick)
  std::uint32_t heartbeat_period_ms{100};  // our producer heartbeat, 0 = off
  bool reset_nodes_on_configure{true};     // NMT reset communication so every node boots
  std::uint8_t bad_frame_limit{5};         // consecutive bad PDOs from a drive = no trust (>= 1)
  DriveSettings drive{};

  // The default bus: 1 left drive, 2 right drive, 3 laser, 4 BMS, 5 joystick, us at 127.
  [[nodiscard]] static MasterConfig wheelchair() noexcept;
};

// Checks ids (valid, unique, not ours), roles (1..kMaxDrives drives), timings and scaling.
[[nodiscard]] bool validate(const MasterConfig& cfg, Reason& why) noexcept;

// One SDO of the drive configuration sequence (docs/canopen.md lists them).
struct ConfigStep {
  SdoOp op{SdoOp::kDownload};
  std::uint16_t index{0};
  std::uint8_t subindex{0};
  std::uint8_t size{0};    // bytes written (1, 2, 4); 0 for uploads
  std::uint32_t value{0};  // written value, or for uploads the value expected back
};
struct ConfigSequence {
  std::array<ConfigStep, kMaxConfigSteps> steps{};
  std::size_t count{0};
};
[[nodiscard]] ConfigSequence drive_config_sequence(const DriveSettings& s, NodeId node,
                                                   NodeId controller) noexcept;

// A drive whose configuration SDO exchange fails for a transport reason (no
// response, a malformed or out-of-sequence answer: a frame lost or a node that
// rebooted mid-transfer) is configured again from its first step, this many
// times in all, before the bring-up fails. A server abort or a wrong value
// read back is the drive saying no: never retried.
inline constexpr std::uint8_t kConfigAttempts = 3;

enum class MasterPhase : std::uint8_t {
  kIdle,         // constructed, nothing sent
  kConfiguring,  // waiting for boot-ups, configuring drives by SDO
  kConfigured,   // every node booted and every drive configured (pre-operational)
  kRunning,      // NMT start sent; PDOs flow
  kFailed,       // configuration failed; reason()
};
[[nodiscard]] const char* master_phase_name(MasterPhase p) noexcept;

enum class Result : std::uint8_t {
  kOk,
  kWrongPhase,  // e.g. start() before configured
  kNoTrust,     // enable refused while trust is lost
  kOutOfRange,  // velocity beyond max_velocity_rad_s or not finite
  kUnknownDrive,
  kQueueFull,
  kBadConfig,
};
[[nodiscard]] const char* result_name(Result r) noexcept;

enum class EventKind : std::uint8_t {
  kBoot,
  kBootTimeout,
  kHeartbeatLost,
  kHeartbeatResumed,
  kUnexpectedState,
  kEmcy,
  kConfigured,
  kConfigFailed,
  kDriveFailed,
  kTrustLost,
  kBadFrame,
};

struct Event {
  std::int64_t time_ns{0};
  NodeId node{0};  // 0 when not about one node
  EventKind kind{EventKind::kBadFrame};
  Reason text{};
};

struct NodeView {
  NodeId id{0};
  const char* name{""};
  NodeRole role{NodeRole::kDevice};
  bool seen{false};   // any heartbeat/boot-up since configure()
  bool alive{false};  // seen and heartbeat within the limit
  std::uint8_t nmt_state{0};
  std::uint32_t boot_count{0};
  bool fault{false};  // latched: boot timeout, heartbeat loss, unexpected state/reboot
  const Reason* fault_reason{nullptr};
  std::uint32_t emcy_count{0};
  bool emcy_active{false};  // last EMCY was not an error reset
  const EmcyText* last_emcy{nullptr};
};

struct DriveView {
  NodeId node{0};
  const char* name{""};
  cia402::PowerState state{cia402::PowerState::kUnknown};
  std::uint16_t statusword{0};
  std::uint16_t controlword{0};  // last sent
  DriveGoal goal{DriveGoal::kDisabled};
  DriveProgress progress{DriveProgress::kInProgress};
  double velocity_rad_s{0.0};
  std::int32_t position_units{0};
  double position_rad{0.0};
  double commanded_rad_s{0.0};   // what the caller asked
  std::int32_t target_units{0};  // what went out in the last RPDO1
  bool fault{false};             // statusword fault bit
  bool warning{false};           // statusword warning bit
  bool configured{false};
  bool alive{false};  // heartbeat alive and TPDO1 fresh (when running)
  const EmcyText* last_emcy{nullptr};
  const Reason* failure{nullptr};  // last CiA 402 failure (kept until the next enable), or empty
};

struct MasterCounters {
  std::uint64_t frames_rx{0};
  std::uint64_t frames_tx{0};
  std::uint32_t rejected_format{0};           // extended/RTR/FD where CANopen expected
  std::uint32_t rejected_length{0};           // wrong DLC
  std::uint32_t rejected_value{0};            // out-of-range / undefined values
  std::uint32_t rejected_unknown_id{0};       // COB-ID not in the predefined set
  std::uint32_t rejected_unexpected_node{0};  // node id not configured
  std::uint32_t rejected_unexpected{0};       // right id, wrong moment or direction
  std::uint32_t foreign_pdos{0};              // device PDOs, left to the device codecs
  std::uint32_t error_frames{0};
  std::uint32_t bus_off{0};
  std::uint32_t emcy_rx{0};
  std::uint32_t heartbeat_rx{0};
  std::uint32_t sync_tx{0};
  std::uint32_t sync_overruns{0};  // tick came later than one period
  std::uint32_t output_full{0};    // frames that did not fit the output this tick
  std::uint32_t sdo_failures{0};
  std::uint32_t config_retries{
      0};  // configuration sequences started again after a transport failure
  std::uint32_t events_dropped{0};
};

struct TickResult {
  std::size_t frames{0};
  std::uint32_t refused{0};  // did not fit; retried next tick where that makes sense
};

class Master {
 public:
  explicit Master(const MasterConfig& cfg) noexcept;

  // False when the configuration was invalid; every call then returns kBadConfig.
  [[nodiscard]] bool config_ok() const noexcept { return config_ok_; }

  // Lifecycle (ros2_control style): configure -> start -> enable.
  [[nodiscard]] Result configure(std::int64_t now_ns) noexcept;
  [[nodiscard]] Result start(std::int64_t now_ns) noexcept;
  [[nodiscard]] Result enable_drives(std::int64_t now_ns) noexcept;
  [[nodiscard]] Result disable_drives(std::int64_t now_ns) noexcept;
  void quick_stop_all(std::int64_t now_ns) noexcept;
  // Velocity at the wheel for drive slot (0 = first drive in the config).
  [[nodiscard]] Result set_velocity(std::size_t drive, double rad_s) noexcept;
  // Queues an NMT command (target 0 = all nodes); supervision then expects the
  // commanded state (and, after a reset, a boot-up).
  [[nodiscard]] Result send_nmt(NmtCommand cmd, NodeId target) noexcept;
  // Clears a trust loss once every cause is gone; drives stay in quick stop until enabled.
  [[nodiscard]] Result acknowledge_trust_loss(std::int64_t now_ns) noexcept;
  // The transport reports bus-off out of band (SocketCAN error frames also do it).
  void on_bus_off(std::int64_t now_ns) noexcept;

  void on_frame(const CanFrame& f, std::int64_t now_ns) noexcept;
  TickResult tick(std::int64_t now_ns, FrameOutput& out) noexcept;

  // State view.
  [[nodiscard]] MasterPhase phase() const noexcept { return phase_; }
  [[nodiscard]] const Reason& reason() const noexcept { return phase_reason_; }
  [[nodiscard]] bool trust_drives() const noexcept { return trust_; }
  [[nodiscard]] const Reason& trust_reason() const noexcept { return trust_reason_; }
  [[nodiscard]] std::size_t node_count() const noexcept { return node_count_; }
  [[nodiscard]] std::size_t drive_count() const noexcept { return drive_count_; }
  [[nodiscard]] NodeView node(std::size_t slot) const noexcept;
  [[nodiscard]] DriveView drive(std::size_t slot) const noexcept;
  [[nodiscard]] const MasterCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const Reason& last_reject() const noexcept { return last_reject_; }
  [[nodiscard]] bool poll_event(Event& out) noexcept { return events_.try_pop(out); }
  // The SDO channel of a node (for the caller's own transfers once configured).
  [[nodiscard]] SdoClient* sdo(NodeId id) noexcept;
  [[nodiscard]] const MasterConfig& config() const noexcept { return cfg_; }

 private:
  struct NodeRt {
    NodeConfig cfg{};
    int drive{-1};
    bool seen{false};
    bool alive{false};
    std::uint8_t nmt_state{0};
    std::int64_t last_hb_ns{0};
    std::uint32_t boot_count{0};
    NmtState expected{NmtState::kPreOperational};
    std::int64_t expected_since_ns{0};
    std::uint8_t reported_state{0xFF};  // last unexpected state reported, to say it once
    bool expect_boot{false};            // a reset was commanded through send_nmt()
    bool fault{false};
    Reason fault_reason{};
    std::uint32_t emcy_count{0};
    bool emcy_active{false};
    EmcyText last_emcy{};
    SdoClient sdo{};
  };
  struct DriveRt {
    std::size_t node_slot{0};
    Drive402 sm{};
    std::size_t config_step{0};
    std::uint8_t config_attempts{0};  // configuration sequences started (kConfigAttempts at most)
    bool config_waiting{false};
    bool configured{false};
    bool config_failed{false};
    bool tpdo1_seen{false};
    bool tpdo_fresh{false};  // as of the last tick
    std::int64_t last_tpdo1_ns{0};
    std::int32_t velocity_units{0};
    std::int32_t position_units{0};
    double commanded_rad_s{0.0};
    std::int32_t commanded_units{0};
    std::int32_t target_units{0};
    std::uint8_t bad_in_row{0};
    bool reported_failure{false};
    Reason last_failure{};  // latched until the next enable: a trust loss changes the goal
  };

  [[nodiscard]] NodeRt* find(NodeId id) noexcept;
  void reject(FrameError e, const CanFrame& f, const char* what, NodeRt* n) noexcept;
  void note_bad_drive_frame(NodeRt& n, std::int64_t now_ns) noexcept;
  void post(std::int64_t now_ns, NodeId node, EventKind kind, const Reason& text) noexcept;
  void node_fault(NodeRt& n, std::int64_t now_ns, EventKind kind, const Reason& why) noexcept;
  void lose_trust(std::int64_t now_ns, const Reason& why) noexcept;
  void fail_phase(std::int64_t now_ns, NodeId node, const Reason& why) noexcept;

  void on_heartbeat(const CanFrame& f, NodeRt& n, std::int64_t now_ns) noexcept;
  void on_emcy(const CanFrame& f, NodeRt& n, std::int64_t now_ns) noexcept;
  void on_tpdo1(const CanFrame& f, NodeRt& n, std::int64_t now_ns) noexcept;
  void on_tpdo2(const CanFrame& f, NodeRt& n, std::int64_t now_ns) noexcept;
  void on_error_frame(const CanFrame& f, std::int64_t now_ns) noexcept;

  void supervise(std::int64_t now_ns) noexcept;
  void run_configuration(std::int64_t now_ns) noexcept;
  void set_expected(NmtState s, std::int64_t now_ns) noexcept;

  MasterConfig cfg_{};
  bool config_ok_{false};
  MasterPhase phase_{MasterPhase::kIdle};
  Reason phase_reason_{};
  std::int64_t configure_ns_{0};
  std::int64_t last_now_ns_{0};  // for calls that take no time (send_nmt)
  std::int64_t start_ns_{0};

  std::array<NodeRt, kMaxNodes> nodes_{};
  std::size_t node_count_{0};
  std::array<DriveRt, kMaxDrives> drives_{};
  std::size_t drive_count_{0};
  std::array<ConfigSequence, kMaxDrives> sequences_{};

  bool trust_{true};
  Reason trust_reason_{};
  bool bus_off_{false};
  bool drives_enabled_{false};

  std::array<NmtMessage, kNmtQueueDepth> nmt_queue_{};
  std::size_t nmt_count_{0};

  bool heartbeat_started_{false};
  bool bootup_sent_{false};
  std::int64_t next_heartbeat_ns_{0};
  std::int64_t next_sync_ns_{0};
  bool sync_started_{false};
  bool heartbeat_phase_set_{false};

  MasterCounters counters_{};
  Reason last_reject_{};
  rt::Ring<Event, kEventQueueDepth> events_{};
};

}  // namespace marca::hal::canopen
