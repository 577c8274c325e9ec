// CanHal: marca::hal::Hal over one CanPort. It owns the CANopen master and the
// device decoders (laser reassembler, BMS, joystick) and turns one control
// cycle into: read() = drain the port (bounded) -> decode -> SensorSnapshot;
// write() = ActuatorCommand -> Master -> frames out, with a bounded backlog that
// retries refused frames next cycle, safety frames first.
// The human channel (hal/hmi) rides along: replies and commands of the
// user-input module go into SensorSnapshot::human (at most kHumanPerCycle of
// each per cycle, the rest next cycle), ActuatorCommand::human's prompts go out
// as ordinary non-safety frames behind the drives' frames.
//
// Start-up and shut-down (configure, activate, deactivate) are off the
// real-time path: they poll the port in bounded loops paced by the Clock, so a
// SimClock in lockstep with a simulated bus runs them deterministically.
// read()/write() never allocate, block only in the port's non-blocking calls,
// and every loop is bounded by a compile-time or configured limit.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "marca/hal/can_port.hpp"
#include "marca/hal/canhal/device_layout.hpp"
#include "marca/hal/canopen/master.hpp"
#include "marca/hal/devices/bms.hpp"
#include "marca/hal/devices/joystick.hpp"
#include "marca/hal/devices/laser.hpp"
#include "marca/hal/hal.hpp"
#include "marca/hal/hmi/hmi.hpp"
#include "marca/rt/clock.hpp"
#include "marca/rt/ring.hpp"

namespace marca::hal::canhal {

// Frames that could not go out stay here for the next cycle. Cyclic frames
// (SYNC, RPDO1, our heartbeat) are superseded by their newer copy instead of
// queueing twice, so the backlog holds at most a few of those plus SDO/NMT.
inline constexpr std::size_t kTxBacklogDepth = 64;
inline constexpr std::size_t kEventDepth = 64;  // power of two (rt::Ring)
// Human-channel messages decoded but not yet handed to the agents, per kind
// (replies, commands: a flood of replies never crowds out the person's "stop").
// A person and a speech recogniser produce a few per minute; this holds four
// cycles' worth of a module gone babbling before it drops (counted, with a reason).
inline constexpr std::size_t kHumanQueueDepth = 16;

// Sees every frame the HAL received or sent (bus recording). Called on the
// real-time path: implementations must not block or allocate.
class FrameTap {
 public:
  virtual ~FrameTap() = default;
  virtual void on_rx(const CanFrame& f) noexcept = 0;
  virtual void on_tx(const CanFrame& f) noexcept = 0;
};

struct CanHalCounters {
  std::uint64_t reads{0};
  std::uint64_t writes{0};
  std::uint64_t rx_frames{0};
  std::uint64_t rx_errors{0};          // receive() -> kError
  std::uint64_t rx_budget_hits{0};     // reads that stopped at the budget with frames still queued
  std::uint64_t error_frames{0};       // controller error frames received
  std::uint64_t device_frames{0};      // frames routed to the device decoders
  std::uint64_t tx_frames{0};
  std::uint64_t tx_queue_full{0};      // send() -> kQueueFull (frame kept for the next cycle)
  std::uint64_t tx_bus_off{0};         // send() -> kBusOff (frame kept)
  std::uint64_t tx_errors{0};          // send() -> kError: unsendable, dropped with a reason
  std::uint64_t tx_retried{0};         // frames sent a cycle or more after they were produced
  std::uint64_t tx_superseded{0};      // backlog copies replaced by a newer frame of the same id
  std::uint64_t tx_backlog_overflow{0};  // frames the backlog could not hold (reason kept)
  std::uint64_t tick_refused{0};       // frames the Master's output buffer refused
  std::uint64_t bus_off_events{0};
  std::uint64_t velocity_rejected{0};  // wheel commands NaN/inf/beyond the limit: both wheels 0
  std::uint64_t enable_refused{0};     // enable requests the Master refused
  std::uint64_t trust_losses{0};
  std::uint64_t events_dropped{0};     // Master events the event ring could not hold
  std::uint64_t calls_in_wrong_state{0};
  std::uint64_t laser_scans{0};
  // Human channel (node 5's 0x285 replies, 0x385 commands, 0x205 prompts).
  std::uint64_t human_replies{0};    // replies accepted by the decoder
  std::uint64_t human_commands{0};   // commands accepted by the decoder
  std::uint64_t human_rejected{0};   // 0x285/0x385 frames the decoder refused (why: last_reject())
  std::uint64_t human_deferred{0};   // messages handed over a cycle or more after they arrived
  std::uint64_t human_dropped{0};    // messages lost: human queue full, or stale at activate()
  std::uint64_t prompts_queued{0};   // prompts encoded into the TX backlog
  std::uint64_t prompts_sent{0};     // prompt frames the port took
  std::uint64_t prompts_refused{0};  // prompts check() refused (or no module on the bus): not sent
  std::uint64_t prompts_dropped{0};  // prompts the full TX backlog could not hold or gave up
};

// Why the HAL is not fully healthy right now, most serious first.
enum class HalCause : std::uint8_t {
  kNone,
  kNotActive,
  kBusOff,
  kConfigFailed,
  kDrivesUntrusted,
  kErrorPassive,
  kDeviceDead,
  kRxFlood,
  kTxBacklog,
};
[[nodiscard]] const char* hal_cause_name(HalCause c) noexcept;

class CanHal final : public Hal {
 public:
  // The port is opened by the caller (or a factory); CanHal never closes it.
  CanHal(CanPort& port, rt::Clock& clock, const DeviceLayout& layout = DeviceLayout::wheelchair()) noexcept;
  CanHal(const CanHal&) = delete;
  CanHal& operator=(const CanHal&) = delete;

  LifecycleResult init() override;
  LifecycleResult configure() override;
  LifecycleResult activate() override;
  LifecycleResult deactivate() override;

  HalStatus read(std::int64_t now_ns, SensorSnapshot& out) override;
  HalStatus write(std::int64_t now_ns, const ActuatorCommand& cmd) override;

  [[nodiscard]] LifecycleState state() const override { return state_; }
  [[nodiscard]] std::string_view name() const override { return "canhal"; }

  // Optional bus recorder; nullptr removes it. Set before activate().
  void set_tap(FrameTap* tap) noexcept { tap_ = tap; }

  // --- diagnostics (any time; from the RT thread or between cycles) ---
  [[nodiscard]] const CanHalCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] HalCause cause() const noexcept { return cause_; }
  // One line: why the HAL is degraded (or "ok"); for drives not trusted it is the
  // Master's trust reason, e.g. "node 1 (left drive) heartbeat lost: ...".
  [[nodiscard]] std::string_view reason() const noexcept { return reason_.view(); }
  // The last frame or command the HAL refused and why.
  [[nodiscard]] std::string_view last_reject() const noexcept { return last_reject_.view(); }
  [[nodiscard]] const canopen::Master& master() const noexcept { return master_; }
  [[nodiscard]] const devices::LaserReassembler& laser() const noexcept { return laser_; }
  [[nodiscard]] const devices::BmsDecoder& bms() const noexcept { return bms_; }
  [[nodiscard]] const devices::JoystickDecoder& joystick() const noexcept { return joystick_; }
  // The human channel's decoder (rejects by reason, its last reject text, seq gaps).
  [[nodiscard]] const hmi::ModuleDecoder& human() const noexcept { return human_; }
  // Replies and commands decoded and waiting for a later snapshot.
  [[nodiscard]] std::size_t human_waiting() const noexcept {
    return reply_q_.count + command_q_.count;
  }
  [[nodiscard]] const DeviceLayout& layout() const noexcept { return layout_; }
  [[nodiscard]] std::size_t tx_backlog() const noexcept { return backlog_count_; }
  // Master events (boot, heartbeat lost, EMCY, trust lost...) for a logger. Single
  // consumer; the RT side pushes, a full ring counts events_dropped.
  [[nodiscard]] bool poll_event(canopen::Event& out) noexcept { return events_.try_pop(out); }

 private:
  struct Pending {
    CanFrame frame{};
    bool safety{false};
    std::uint64_t cycle{0};
  };
  // One kind's waiting messages in arrival order; the first `counted` of them
  // are already in human_deferred (each message is counted once).
  template <typename T>
  struct HumanFifo {
    std::array<T, kHumanQueueDepth> items{};
    std::size_t count{0};
    std::size_t counted{0};
  };

  void pump_rx(std::int64_t now_ns, std::uint32_t budget) noexcept;
  void handle_frame(const CanFrame& f, std::int64_t now_ns) noexcept;
  void watch_bus(std::int64_t now_ns) noexcept;
  // prompts: queued after the Master's frames of this tick, before the flush.
  void run_master(std::int64_t now_ns, const HumanOutbox* prompts = nullptr) noexcept;
  [[nodiscard]] bool queue_tx(const CanFrame& f) noexcept;
  void queue_prompts(const HumanOutbox& h) noexcept;
  void on_human_frame(const CanFrame& f) noexcept;
  void deliver_human(HumanInbox& out) noexcept;
  void flush_tx() noexcept;
  void drain_events() noexcept;
  void apply_command(std::int64_t now_ns, const ActuatorCommand& cmd) noexcept;
  void fill_snapshot(std::int64_t now_ns, SensorSnapshot& out) noexcept;
  [[nodiscard]] bool device_alive(Device d, std::int64_t now_ns) const noexcept;
  [[nodiscard]] bool is_safety_frame(const CanFrame& f) const noexcept;
  [[nodiscard]] bool supersedes(const CanFrame& f) const noexcept;
  void set_cause(HalCause c, std::int64_t now_ns) noexcept;
  // Off the RT path: one bounded loop of pump/tick/flush until done() or the deadline.
  template <typename Done>
  bool poll_until(Done done, std::uint32_t timeout_ms) noexcept;

  CanPort& port_;
  rt::Clock& clock_;
  DeviceLayout layout_;  // before master_: the Master's node names point into it
  canopen::Master master_;
  devices::LaserReassembler laser_;
  devices::BmsDecoder bms_;
  devices::JoystickDecoder joystick_;
  hmi::ModuleDecoder human_;

  LifecycleState state_{LifecycleState::kUnconfigured};
  bool initialised_{false};
  bool layout_ok_{false};
  HalCause cause_{HalCause::kNotActive};
  canopen::Reason reason_{};
  canopen::FixedText<256> lifecycle_reason_{};
  canopen::Reason last_reject_{};
  FrameTap* tap_{nullptr};

  // Receive side.
  std::uint32_t rx_budget_{kDefaultRxBudget};
  CanFrame holdover_{};  // the frame that showed the budget was hit: first next cycle
  bool have_holdover_{false};
  bool flooded_{false};  // this read hit the budget
  BusState bus_state_{BusState::kErrorActive};
  std::array<std::uint32_t, 4> device_ids_{};  // laser header, laser segment, BMS status, BMS alarm
  std::uint32_t joystick_id_{0};
  std::uint8_t module_node_{hmi::kNodeModule};  // the user-input module (the joystick's node)
  bool module_present_{false};
  std::uint32_t reply_id_{0};
  std::uint32_t command_id_{0};
  std::uint32_t prompt_id_{0};
  HumanFifo<hmi::Reply> reply_q_{};
  HumanFifo<hmi::UserCommand> command_q_{};
  std::array<int, kDeviceCount> slot_{};       // Master node slot per Device, -1 when absent
  BatteryStatus battery_{};
  JoystickState joystick_state_{};
  std::int64_t last_scan_ns_{0};
  std::int64_t last_bms_ns_{0};
  std::int64_t last_joystick_ns_{0};
  std::int64_t active_since_ns_{0};
  bool have_scan_{false};
  bool have_bms_{false};
  bool have_joystick_{false};
  std::array<std::uint16_t, kWheelCount> emcy_code_{};
  bool trusted_{true};

  // Transmit side.
  std::array<CanFrame, canopen::kMaxFramesPerTick> tick_buf_{};
  std::array<Pending, kTxBacklogDepth> backlog_{};
  std::size_t backlog_count_{0};
  std::uint64_t cycle_{0};
  bool enable_requested_{false};
  bool quick_stop_latched_{false};

  rt::Ring<canopen::Event, kEventDepth> events_{};
  CanHalCounters counters_{};
};

}  // namespace marca::hal::canhal
