// CanHal: routing received frames to the Master or a device decoder, the
// snapshot, the command edges (enable, quick stop), the human channel (inbox
// queue, prompts out), the bounded TX backlog, and the bounded start-up/shut-down loops.
#include "marca/hal/canhal/can_hal.hpp"

#include <cmath>

#include "marca/hal/canopen/drive_pdo.hpp"
#include "marca/hal/canopen/protocol.hpp"

namespace marca::hal::canhal {

namespace co = canopen;
using co::cia402::PowerState;

namespace {

constexpr std::int64_t kNsPerMs = 1'000'000;
constexpr std::uint32_t kNoId = 0xFFFFFFFFu;
// Long enough for every node's next heartbeat (100 ms) to confirm pre-operational.
constexpr std::uint32_t kPreOperationalWaitMs = 300;

constexpr std::int64_t ms(std::uint32_t v) { return static_cast<std::int64_t>(v) * kNsPerMs; }

DriveState to_drive_state(PowerState s) noexcept {
  switch (s) {
    case PowerState::kNotReadyToSwitchOn: return DriveState::kNotReadyToSwitchOn;
    case PowerState::kSwitchOnDisabled: return DriveState::kSwitchOnDisabled;
    case PowerState::kReadyToSwitchOn: return DriveState::kReadyToSwitchOn;
    case PowerState::kSwitchedOn: return DriveState::kSwitchedOn;
    case PowerState::kOperationEnabled: return DriveState::kOperationEnabled;
    case PowerState::kQuickStopActive: return DriveState::kQuickStopActive;
    case PowerState::kFaultReactionActive: return DriveState::kFaultReactionActive;
    case PowerState::kFault: return DriveState::kFault;
    case PowerState::kUnknown: break;
  }
  return DriveState::kUnknown;
}

// No torque: what shutdown waits for.
bool torque_off(PowerState s) noexcept {
  return s == PowerState::kSwitchOnDisabled || s == PowerState::kReadyToSwitchOn ||
         s == PowerState::kSwitchedOn || s == PowerState::kFault ||
         s == PowerState::kNotReadyToSwitchOn;
}

// Moves up to kHumanPerCycle messages from the head of q into out/n (n set,
// unused slots cleared); returns how many of those left behind are newly deferred.
template <typename Fifo, typename T>
std::size_t take_human(Fifo& q, std::array<T, kHumanPerCycle>& out, std::uint8_t& n) noexcept {
  const std::size_t d = q.count < kHumanPerCycle ? q.count : kHumanPerCycle;
  for (std::size_t i = 0; i < kHumanPerCycle; ++i) out[i] = i < d ? q.items[i] : T{};
  n = static_cast<std::uint8_t>(d);
  for (std::size_t i = d; i < q.count; ++i) q.items[i - d] = q.items[i];
  q.count -= d;
  q.counted = q.counted > d ? q.counted - d : 0;
  const std::size_t fresh = q.count - q.counted;
  q.counted = q.count;
  return fresh;
}

constexpr std::size_t kDriveDevice[kWheelCount] = {static_cast<std::size_t>(Device::kLeftDrive),
                                                   static_cast<std::size_t>(Device::kRightDrive)};

}  // namespace

const char* hal_cause_name(HalCause c) noexcept {
  switch (c) {
    case HalCause::kNone: return "ok";
    case HalCause::kNotActive: return "not active";
    case HalCause::kBusOff: return "bus-off";
    case HalCause::kConfigFailed: return "configuration failed";
    case HalCause::kDrivesUntrusted: return "drives not trusted";
    case HalCause::kErrorPassive: return "error-passive";
    case HalCause::kDeviceDead: return "device not alive";
    case HalCause::kRxFlood: return "receive flood";
    case HalCause::kTxBacklog: return "transmit backlog";
  }
  return "?";
}

CanHal::CanHal(CanPort& port, rt::Clock& clock, const DeviceLayout& layout) noexcept
    : port_(port),
      clock_(clock),
      layout_(layout),
      master_(layout_.master_config()),
      laser_(layout_.laser_config()),
      bms_(layout_.node(Device::kBms).id),
      joystick_(layout_.node(Device::kJoystick).id),
      human_(layout_.node(Device::kJoystick).id) {
  co::Reason why;
  layout_ok_ = layout_.validate(why);
  lifecycle_reason_.format("bus layout: %s", why.c_str());
  rx_budget_ = layout_.rx_budget_frames == 0 || layout_.rx_budget_frames > kMaxRxBudget
                   ? kDefaultRxBudget
                   : layout_.rx_budget_frames;
  int slot = 0;
  for (std::size_t i = 0; i < kDeviceCount; ++i) {
    slot_[i] = layout_.nodes[i].present ? slot++ : -1;
  }
  const devices::LaserConfig lc = layout_.laser_config();
  const bool laser = layout_.node(Device::kLaser).present;
  const bool bms = layout_.node(Device::kBms).present;
  const std::uint8_t bms_id = layout_.node(Device::kBms).id;
  device_ids_ = {laser ? lc.header_id() : kNoId, laser ? lc.segment_id() : kNoId,
                 bms ? co::cob_id(co::Function::kTpdo1, bms_id) : kNoId,
                 bms ? co::cob_id(co::Function::kTpdo2, bms_id) : kNoId};
  joystick_id_ = layout_.node(Device::kJoystick).present
                     ? co::cob_id(co::Function::kTpdo1, layout_.node(Device::kJoystick).id)
                     : kNoId;
  // The user-input module is the joystick's node: no joystick, no human channel.
  module_node_ = layout_.node(Device::kJoystick).id;
  module_present_ = layout_.node(Device::kJoystick).present;
  reply_id_ = module_present_ ? hmi::reply_id(module_node_) : kNoId;
  command_id_ = module_present_ ? hmi::command_id(module_node_) : kNoId;
  prompt_id_ = module_present_ ? hmi::prompt_id(module_node_) : kNoId;
  reason_.format("not active");
}

// ---------------------------------------------------------------------------
// Lifecycle (off the real-time path)

LifecycleResult CanHal::init() {
  if (!layout_ok_) return {false, lifecycle_reason_.view()};
  if (!master_.config_ok()) {
    lifecycle_reason_.format("bus layout: %s", master_.reason().c_str());
    return {false, lifecycle_reason_.view()};
  }
  if (layout_.laser.profile == devices::LaserProfile::kFd && layout_.node(Device::kLaser).present &&
      !port_.fd_enabled()) {
    lifecycle_reason_.format("laser profile is CAN FD but the port is classic: use the classic "
                             "laser profile or enable FD on the interface");
    return {false, lifecycle_reason_.view()};
  }
  initialised_ = true;
  lifecycle_reason_.format("layout ok: %zu nodes, controller node %u", master_.node_count(),
                           static_cast<unsigned>(layout_.controller_id));
  return {true, lifecycle_reason_.view()};
}

template <typename Done>
bool CanHal::poll_until(Done done, std::uint32_t timeout_ms) noexcept {
  const std::int64_t period = static_cast<std::int64_t>(layout_.poll_period_us) * 1000;
  const std::int64_t start = clock_.now_ns();
  const std::int64_t deadline = start + ms(timeout_ms);
  const std::uint64_t max_iterations =
      static_cast<std::uint64_t>(timeout_ms) * 1000u / layout_.poll_period_us + 2u;
  std::int64_t next = start;
  for (std::uint64_t i = 0; i < max_iterations; ++i) {
    const std::int64_t now = clock_.now_ns();
    watch_bus(now);
    pump_rx(now, rx_budget_);
    run_master(now);
    if (done()) return true;
    if (now >= deadline) return false;
    next += period;
    if (next <= now) next = now + period;
    (void)clock_.sleep_until(next);
  }
  return done();
}

LifecycleResult CanHal::configure() {
  if (!initialised_) {
    ++counters_.calls_in_wrong_state;
    return {false, "configure: init() first"};
  }
  if (state_ != LifecycleState::kUnconfigured) {
    ++counters_.calls_in_wrong_state;
    return {false, "configure: already configured (construct a new CanHal to start over)"};
  }
  const co::Result r = master_.configure(clock_.now_ns());
  if (r != co::Result::kOk) {
    lifecycle_reason_.format("configure refused: %s", co::result_name(r));
    return {false, lifecycle_reason_.view()};
  }
  (void)poll_until([this] { return master_.phase() != co::MasterPhase::kConfiguring; },
                   layout_.configure_timeout_ms);
  switch (master_.phase()) {
    case co::MasterPhase::kConfigured:
      state_ = LifecycleState::kInactive;
      lifecycle_reason_.format("%zu nodes booted, %zu drives configured", master_.node_count(),
                               master_.drive_count());
      return {true, lifecycle_reason_.view()};
    case co::MasterPhase::kFailed:
      cause_ = HalCause::kConfigFailed;
      lifecycle_reason_.format("configuration failed: %s", master_.reason().c_str());
      reason_.format("%s", lifecycle_reason_.c_str());
      return {false, lifecycle_reason_.view()};
    default:
      cause_ = HalCause::kConfigFailed;
      lifecycle_reason_.format("configuration did not finish within %u ms (phase %s)",
                               static_cast<unsigned>(layout_.configure_timeout_ms),
                               co::master_phase_name(master_.phase()));
      reason_.format("%s", lifecycle_reason_.c_str());
      return {false, lifecycle_reason_.view()};
  }
}

LifecycleResult CanHal::activate() {
  if (state_ != LifecycleState::kInactive) {
    ++counters_.calls_in_wrong_state;
    return {false, "activate: configure() first"};
  }
  const std::int64_t now = clock_.now_ns();
  const co::Result r = master_.start(now);
  if (r != co::Result::kOk) {
    lifecycle_reason_.format("NMT start refused: %s", co::result_name(r));
    return {false, lifecycle_reason_.view()};
  }
  // Start quick-stopped: the drives stay without torque until the controller's
  // enable edge. (It also gives each drive's step timer a start time: Master::start
  // leaves the Disabled goal's timer at 0, which on a clock far from 0 fails the
  // drives at once.)
  master_.quick_stop_all(now);
  quick_stop_latched_ = false;
  run_master(now);
  active_since_ns_ = now;
  if (human_waiting() > 0) {
    // Sent before the chair was started (a module talking while pre-operational,
    // during configure()): a "go to" from then must not start a drive now.
    counters_.human_dropped += human_waiting();
    last_reject_.format("human channel: %zu messages received before activate() discarded as stale",
                        human_waiting());
    reply_q_ = {};
    command_q_ = {};
  }
  enable_requested_ = false;
  quick_stop_latched_ = false;
  state_ = LifecycleState::kActive;
  set_cause(HalCause::kNone, now);
  lifecycle_reason_.format("NMT start sent; drives may be enabled");
  return {true, lifecycle_reason_.view()};
}

LifecycleResult CanHal::deactivate() {
  if (state_ == LifecycleState::kInactive) return {true, "already inactive"};
  if (state_ != LifecycleState::kActive) {
    ++counters_.calls_in_wrong_state;
    return {false, "deactivate: not active"};
  }
  // Quick stop (0x605A option 2: ramp down, then Switch on disabled): the drives
  // end without torque whatever the controller did last.
  master_.quick_stop_all(clock_.now_ns());
  quick_stop_latched_ = true;
  enable_requested_ = false;
  const bool stopped = poll_until(
      [this] {
        for (std::size_t i = 0; i < master_.drive_count(); ++i) {
          if (!torque_off(master_.drive(i).state)) return false;
        }
        return true;
      },
      layout_.deactivate_timeout_ms);
  // Pre-operational: no PDO moves a drive any more, SDO stays up for diagnostics.
  (void)master_.send_nmt(co::NmtCommand::kEnterPreOperational, 0);
  const bool preop = poll_until(
      [this] {
        if (backlog_count_ != 0) return false;
        for (std::size_t i = 0; i < master_.node_count(); ++i) {
          if (master_.node(i).nmt_state != static_cast<std::uint8_t>(co::NmtState::kPreOperational)) {
            return false;
          }
        }
        return true;
      },
      kPreOperationalWaitMs);
  state_ = LifecycleState::kInactive;
  const co::DriveView l = master_.drive(0);
  const co::DriveView r = master_.drive(1);
  if (stopped) {
    lifecycle_reason_.format("drives quick-stopped and disabled (%s: %s, %s: %s); NMT "
                             "pre-operational %s",
                             l.name, co::cia402::power_state_name(l.state), r.name,
                             co::cia402::power_state_name(r.state),
                             preop ? "confirmed by every node" : "sent, not confirmed by every node");
  } else {
    lifecycle_reason_.format("drives did not confirm the quick stop within %u ms (%s: %s, %s: %s); "
                             "they stop on their own controller-heartbeat timeout",
                             static_cast<unsigned>(layout_.deactivate_timeout_ms), l.name,
                             co::cia402::power_state_name(l.state), r.name,
                             co::cia402::power_state_name(r.state));
  }
  set_cause(HalCause::kNotActive, clock_.now_ns());
  return {stopped, lifecycle_reason_.view()};
}

// ---------------------------------------------------------------------------
// Receive path

void CanHal::watch_bus(std::int64_t now_ns) noexcept {
  const BusState s = port_.bus_state();
  if (s == BusState::kBusOff && bus_state_ != BusState::kBusOff) {
    ++counters_.bus_off_events;
    master_.on_bus_off(now_ns);
  }
  bus_state_ = s;
}

void CanHal::pump_rx(std::int64_t now_ns, std::uint32_t budget) noexcept {
  flooded_ = false;
  std::uint32_t n = 0;
  if (have_holdover_) {
    have_holdover_ = false;
    handle_frame(holdover_, now_ns);
    ++n;
  }
  CanFrame f{};
  while (n < budget) {
    const RecvResult r = port_.receive(f);
    if (r == RecvResult::kEmpty) return;
    ++n;
    if (r == RecvResult::kError) {
      ++counters_.rx_errors;
      continue;
    }
    handle_frame(f, now_ns);
  }
  // Budget spent: one more frame tells whether the port still holds some. It is
  // kept, not lost, and goes first next cycle.
  if (port_.receive(holdover_) == RecvResult::kFrame) {
    have_holdover_ = true;
    flooded_ = true;
    ++counters_.rx_budget_hits;
  }
}

void CanHal::handle_frame(const CanFrame& f, std::int64_t now_ns) noexcept {
  ++counters_.rx_frames;
  if (tap_ != nullptr) tap_->on_rx(f);
  if (f.is_error()) {
    // Bus state comes from the port (watch_bus); error frames are counted here.
    ++counters_.error_frames;
    return;
  }
  if (!f.is_extended()) {
    if (f.id == device_ids_[0] || f.id == device_ids_[1]) {
      ++counters_.device_frames;
      // Our clock, not the kernel's CLOCK_REALTIME stamp: scan age and the
      // reassembler's expiry are judged on the loop's timeline.
      CanFrame g = f;
      g.timestamp_ns = now_ns;
      const devices::LaserReassembler::Feed r = laser_.feed(g);
      if (r == devices::LaserReassembler::Feed::kScanComplete) {
        have_scan_ = true;
        last_scan_ns_ = now_ns;
        ++counters_.laser_scans;
      } else if (r == devices::LaserReassembler::Feed::kRejected) {
        const std::string_view why = devices::to_string(laser_.last_reject());
        last_reject_.format("laser frame 0x%03X len %u: %.*s", static_cast<unsigned>(f.id),
                            static_cast<unsigned>(f.len), static_cast<int>(why.size()),
                            why.data());
      }
      return;
    }
    if (f.id == device_ids_[2] || f.id == device_ids_[3]) {
      ++counters_.device_frames;
      const devices::Reject r = bms_.decode(f, battery_);
      if (r == devices::Reject::kNone) {
        if (f.id == device_ids_[2]) {
          have_bms_ = true;
          last_bms_ns_ = now_ns;
        }
      } else {
        const std::string_view why = devices::to_string(r);
        last_reject_.format("BMS frame 0x%03X len %u: %.*s", static_cast<unsigned>(f.id),
                            static_cast<unsigned>(f.len), static_cast<int>(why.size()),
                            why.data());
      }
      return;
    }
    if (f.id == reply_id_ || f.id == command_id_) {
      ++counters_.device_frames;
      on_human_frame(f);
      return;
    }
    if (f.id == joystick_id_) {
      ++counters_.device_frames;
      JoystickState js = joystick_state_;
      const devices::Reject r = joystick_.decode(f, js);
      if (r == devices::Reject::kNone) {
        joystick_state_ = js;
        have_joystick_ = true;
        last_joystick_ns_ = now_ns;
      } else {
        const std::string_view why = devices::to_string(r);
        last_reject_.format("joystick frame 0x%03X len %u: %.*s", static_cast<unsigned>(f.id),
                            static_cast<unsigned>(f.len), static_cast<int>(why.size()),
                            why.data());
      }
      return;
    }
    // The drives' EMCY code goes into the snapshot; the Master keeps the text.
    const co::CobId c = co::classify(f);
    if (c.function == co::Function::kEmcy) {
      for (std::size_t i = 0; i < kWheelCount; ++i) {
        if (c.node != layout_.nodes[kDriveDevice[i]].id) continue;
        co::Emcy e{};
        if (co::decode_emcy(f, e) == co::FrameError::kNone) emcy_code_[i] = e.code;
      }
    }
  }
  master_.on_frame(f, now_ns);
}

void CanHal::on_human_frame(const CanFrame& f) noexcept {
  hmi::Message kind = hmi::Message::kNone;
  hmi::Reply reply{};
  hmi::UserCommand command{};
  const devices::Reject r = human_.decode(f, kind, reply, command);
  if (r != devices::Reject::kNone) {
    // Bad DLC, a field out of range, a repeated command seq: never delivered.
    ++counters_.human_rejected;
    last_reject_.format("human channel frame len %u: %s", static_cast<unsigned>(f.len),
                        human_.last_reject().c_str());
    return;
  }
  // A full queue drops the newest: the ones queued earlier are already promised
  // to the agents in order.
  if (kind == hmi::Message::kReply) {
    ++counters_.human_replies;
    if (reply_q_.count < kHumanQueueDepth) {
      reply_q_.items[reply_q_.count++] = reply;
      return;
    }
    ++counters_.human_dropped;
    last_reject_.format("human channel reply queue full (%zu waiting): reply %s to prompt %u dropped",
                        kHumanQueueDepth, hmi::to_string(reply.kind),
                        static_cast<unsigned>(reply.prompt_seq));
  } else if (kind == hmi::Message::kCommand) {
    ++counters_.human_commands;
    if (command_q_.count < kHumanQueueDepth) {
      command_q_.items[command_q_.count++] = command;
      return;
    }
    ++counters_.human_dropped;
    last_reject_.format("human channel command queue full (%zu waiting): command %s seq %u dropped",
                        kHumanQueueDepth, hmi::to_string(command.kind),
                        static_cast<unsigned>(command.seq));
  }
}

void CanHal::deliver_human(HumanInbox& out) noexcept {
  counters_.human_deferred += take_human(reply_q_, out.replies, out.reply_count);
  counters_.human_deferred += take_human(command_q_, out.commands, out.command_count);
  // Running totals; uint32 in the snapshot wraps after 4e9 messages.
  out.deferred = static_cast<std::uint32_t>(counters_.human_deferred);
  out.rejected = static_cast<std::uint32_t>(counters_.human_rejected);
  out.dropped = static_cast<std::uint32_t>(counters_.human_dropped);
}

bool CanHal::device_alive(Device d, std::int64_t now_ns) const noexcept {
  const int slot = slot_[static_cast<std::size_t>(d)];
  if (slot < 0) return false;
  switch (d) {
    case Device::kLeftDrive: return master_.drive(0).alive;
    case Device::kRightDrive: return master_.drive(1).alive;
    default: break;
  }
  if (!master_.node(static_cast<std::size_t>(slot)).alive) return false;
  switch (d) {
    case Device::kLaser: return have_scan_ && now_ns - last_scan_ns_ <= ms(layout_.laser_timeout_ms);
    case Device::kBms: return have_bms_ && now_ns - last_bms_ns_ <= ms(layout_.bms_timeout_ms);
    case Device::kJoystick:
      return have_joystick_ && now_ns - last_joystick_ns_ <= ms(layout_.joystick_timeout_ms);
    default: return false;
  }
}

void CanHal::fill_snapshot(std::int64_t now_ns, SensorSnapshot& out) noexcept {
  out.stamp_ns = now_ns;
  const bool running = master_.phase() == co::MasterPhase::kRunning;
  for (std::size_t i = 0; i < kWheelCount; ++i) {
    const co::DriveView dv = master_.drive(i);
    const co::NodeView nv = master_.node(static_cast<std::size_t>(slot_[kDriveDevice[i]]));
    const double sign = layout_.drive_inverted[i] ? -1.0 : 1.0;
    WheelState& w = out.wheels[i];
    w.velocity_rad_s = static_cast<float>(sign * dv.velocity_rad_s);
    w.position_rad = sign * dv.position_rad;
    w.state = to_drive_state(dv.state);
    w.statusword = dv.statusword;
    w.last_emcy_code = emcy_code_[i];
    std::uint32_t flags = 0;
    if (dv.state == PowerState::kFault || dv.state == PowerState::kFaultReactionActive) {
      flags |= kDriveFaultState;
    }
    if (nv.emcy_active) flags |= kDriveFaultEmcy;
    if (!nv.alive || nv.fault) flags |= kDriveFaultHeartbeat;
    if (running && nv.alive && !dv.alive) flags |= kDriveFaultStalePdo;
    if (!dv.configured && master_.phase() == co::MasterPhase::kFailed) flags |= kDriveFaultConfig;
    if (dv.progress == co::DriveProgress::kFailed || (dv.failure != nullptr && !dv.failure->empty())) {
      flags |= kDriveFaultEnable;
    }
    w.fault_flags = flags;
  }
  if (have_scan_) {
    out.laser = laser_.scan();
  } else {
    out.laser = LaserScan{};
  }
  out.battery = battery_;
  if (device_alive(Device::kJoystick, now_ns)) {
    out.joystick = joystick_state_;
  } else {
    out.joystick = JoystickState{};  // neutral, deadman released
  }
  for (std::size_t i = 0; i < kDeviceCount; ++i) {
    out.alive[i] = device_alive(static_cast<Device>(i), now_ns);
  }
  out.bus_ok = bus_state_ == BusState::kErrorActive || bus_state_ == BusState::kErrorWarning;
  out.drives_trusted = master_.trust_drives() && running;
  deliver_human(out.human);
}

void CanHal::set_cause(HalCause c, std::int64_t now_ns) noexcept {
  if (c == cause_ && c != HalCause::kDeviceDead) return;
  switch (c) {
    case HalCause::kNone: reason_.format("ok"); break;
    case HalCause::kNotActive: reason_.format("not active"); break;
    case HalCause::kBusOff:
      reason_.format("CAN bus-off: nothing is sent or received; drives quick-stop once the bus is back");
      break;
    case HalCause::kConfigFailed: reason_.format("configuration failed: %s", master_.reason().c_str()); break;
    case HalCause::kDrivesUntrusted:
      if (master_.trust_drives()) {
        reason_.format("drives not trusted: master %s", co::master_phase_name(master_.phase()));
      } else {
        reason_.format("drives not trusted: %s", master_.trust_reason().c_str());
      }
      break;
    case HalCause::kErrorPassive:
      reason_.format("CAN error-passive: frames are being lost (TEC or REC >= 128)");
      break;
    case HalCause::kDeviceDead:
      for (std::size_t i = 0; i < kDeviceCount; ++i) {
        const auto d = static_cast<Device>(i);
        if (!layout_.nodes[i].present || device_alive(d, now_ns)) continue;
        const int slot = slot_[i];
        const bool hb = master_.node(static_cast<std::size_t>(slot)).alive;
        reason_.format("%s (node %u) not alive: %s", layout_.nodes[i].name.data(),
                       static_cast<unsigned>(layout_.nodes[i].id),
                       hb ? "heartbeat ok but its data is stale" : "no heartbeat");
        break;
      }
      break;
    case HalCause::kRxFlood:
      reason_.format("receive flood: more than %u frames waiting in one cycle; the rest is read next cycle",
                     static_cast<unsigned>(rx_budget_));
      break;
    case HalCause::kTxBacklog:
      reason_.format("transmit backlog: %zu frames waiting for the port", backlog_count_);
      break;
  }
  cause_ = c;
}

HalStatus CanHal::read(std::int64_t now_ns, SensorSnapshot& out) {
  ++counters_.reads;
  if (state_ != LifecycleState::kActive) {
    ++counters_.calls_in_wrong_state;
    out = SensorSnapshot{};
    out.stamp_ns = now_ns;
    return HalStatus::kError;
  }
  watch_bus(now_ns);
  pump_rx(now_ns, rx_budget_);
  laser_.expire(now_ns, ms(layout_.laser_timeout_ms));
  drain_events();
  fill_snapshot(now_ns, out);

  bool all_alive = true;
  for (std::size_t i = 0; i < kDeviceCount; ++i) {
    if (layout_.nodes[i].present && !out.alive[i]) all_alive = false;
  }
  HalCause c = HalCause::kNone;
  if (bus_state_ == BusState::kBusOff) {
    c = HalCause::kBusOff;
  } else if (master_.phase() == co::MasterPhase::kFailed) {
    c = HalCause::kConfigFailed;
  } else if (!out.drives_trusted) {
    c = HalCause::kDrivesUntrusted;
  } else if (bus_state_ == BusState::kErrorPassive) {
    c = HalCause::kErrorPassive;
  } else if (!all_alive && now_ns - active_since_ns_ > ms(layout_.laser_timeout_ms)) {
    c = HalCause::kDeviceDead;
  } else if (flooded_) {
    c = HalCause::kRxFlood;
  } else if (backlog_count_ > 0) {
    c = HalCause::kTxBacklog;
  }
  set_cause(c, now_ns);
  if (trusted_ && !master_.trust_drives()) trusted_ = false;
  if (master_.trust_drives()) trusted_ = true;
  switch (c) {
    case HalCause::kNone: return HalStatus::kOk;
    case HalCause::kBusOff:
    case HalCause::kConfigFailed:
    case HalCause::kNotActive: return HalStatus::kError;
    default: return HalStatus::kDegraded;
  }
}

void CanHal::drain_events() noexcept {
  co::Event e{};
  for (std::size_t i = 0; i < co::kEventQueueDepth && master_.poll_event(e); ++i) {
    if (e.kind == co::EventKind::kTrustLost) ++counters_.trust_losses;
    if (!events_.try_push(e)) ++counters_.events_dropped;
  }
}

// ---------------------------------------------------------------------------
// Transmit path

bool CanHal::is_safety_frame(const CanFrame& f) const noexcept {
  if (f.is_extended()) return false;
  if (f.id == co::cob_id(co::Function::kNmt, 0)) return true;
  if (f.id == co::cob_id(co::Function::kHeartbeat, layout_.controller_id)) return true;
  for (std::size_t i = 0; i < kWheelCount; ++i) {
    if (f.id == co::cob_id(co::Function::kRpdo1, layout_.nodes[kDriveDevice[i]].id) && f.len >= 2) {
      const std::uint16_t cw = co::get_u16(&f.data[0]);
      // Quick stop and Disable voltage both clear bit 2.
      return (cw & co::cia402::kCwQuickStop) == 0;
    }
  }
  return false;
}

bool CanHal::supersedes(const CanFrame& f) const noexcept {
  if (f.is_extended()) return false;
  if (f.id == co::cob_id(co::Function::kSync, 0)) return true;
  if (f.id == co::cob_id(co::Function::kHeartbeat, layout_.controller_id)) return true;
  for (std::size_t i = 0; i < kWheelCount; ++i) {
    if (f.id == co::cob_id(co::Function::kRpdo1, layout_.nodes[kDriveDevice[i]].id)) return true;
  }
  return false;
}

bool CanHal::queue_tx(const CanFrame& f) noexcept {
  const bool safety = is_safety_frame(f);
  if (supersedes(f)) {
    for (std::size_t i = 0; i < backlog_count_; ++i) {
      if (backlog_[i].frame.id == f.id && !backlog_[i].frame.is_extended()) {
        backlog_[i].frame = f;
        backlog_[i].safety = safety;
        ++counters_.tx_superseded;
        return true;
      }
    }
  }
  if (backlog_count_ < kTxBacklogDepth) {
    backlog_[backlog_count_++] = Pending{f, safety, cycle_};
    return true;
  }
  ++counters_.tx_backlog_overflow;
  if (safety) {
    // Make room by giving up the oldest non-safety frame: a quick stop never waits
    // behind an SDO.
    for (std::size_t i = 0; i < backlog_count_; ++i) {
      if (backlog_[i].safety) continue;
      last_reject_.format("TX backlog full (%zu): gave up frame 0x%03X for safety frame 0x%03X",
                          kTxBacklogDepth, static_cast<unsigned>(backlog_[i].frame.id),
                          static_cast<unsigned>(f.id));
      if (backlog_[i].frame.id == prompt_id_ && !backlog_[i].frame.is_extended()) {
        ++counters_.prompts_dropped;
      }
      for (std::size_t j = i + 1; j < backlog_count_; ++j) backlog_[j - 1] = backlog_[j];
      backlog_[backlog_count_ - 1] = Pending{f, safety, cycle_};
      return true;
    }
  }
  last_reject_.format("TX backlog full (%zu): frame 0x%03X not queued", kTxBacklogDepth,
                      static_cast<unsigned>(f.id));
  return false;
}

void CanHal::queue_prompts(const HumanOutbox& h) noexcept {
  std::size_t n = h.prompt_count;
  if (n > h.prompts.size()) {
    // Written past push(): the array holds only prompts.size(); the rest never existed.
    counters_.prompts_refused += n - h.prompts.size();
    last_reject_.format("prompt_count %zu beyond %zu: the extra prompts are not sent", n,
                        h.prompts.size());
    n = h.prompts.size();
  }
  for (std::size_t i = 0; i < n; ++i) {
    const hmi::Prompt& p = h.prompts[i];
    if (!module_present_) {
      ++counters_.prompts_refused;
      last_reject_.format("prompt seq %u not sent: no user-input module in the bus layout",
                          static_cast<unsigned>(p.seq));
      continue;
    }
    const char* what = nullptr;
    const devices::Reject r = hmi::check(p, &what);
    CanFrame f{};
    if (r != devices::Reject::kNone || !hmi::encode(p, f, module_node_)) {
      ++counters_.prompts_refused;
      const std::string_view why = devices::to_string(r);
      last_reject_.format("prompt seq %u kind %u param %u refused: %.*s (%s)",
                          static_cast<unsigned>(p.seq), static_cast<unsigned>(p.kind),
                          static_cast<unsigned>(p.param), static_cast<int>(why.size()), why.data(),
                          what != nullptr ? what : "encoder refused");
      continue;
    }
    if (!queue_tx(f)) {
      ++counters_.prompts_dropped;
      last_reject_.format("TX backlog full (%zu): prompt seq %u (%s) not sent", kTxBacklogDepth,
                          static_cast<unsigned>(p.seq), hmi::to_string(p.kind));
      continue;
    }
    ++counters_.prompts_queued;
  }
}

void CanHal::flush_tx() noexcept {
  std::array<bool, kTxBacklogDepth> done{};
  bool blocked = false;
  for (int pass = 0; pass < 2 && !blocked; ++pass) {
    const bool want_safety = pass == 0;
    for (std::size_t i = 0; i < backlog_count_; ++i) {
      Pending& p = backlog_[i];
      if (done[i] || p.safety != want_safety) continue;
      const SendResult r = port_.send(p.frame);
      if (r == SendResult::kOk) {
        done[i] = true;
        ++counters_.tx_frames;
        if (p.cycle < cycle_) ++counters_.tx_retried;
        if (p.frame.id == prompt_id_ && !p.frame.is_extended()) ++counters_.prompts_sent;
        if (tap_ != nullptr) tap_->on_tx(p.frame);
      } else if (r == SendResult::kQueueFull) {
        ++counters_.tx_queue_full;
        blocked = true;
        break;
      } else if (r == SendResult::kBusOff) {
        ++counters_.tx_bus_off;
        blocked = true;
        break;
      } else {
        done[i] = true;  // retrying an unsendable frame cannot help
        ++counters_.tx_errors;
        last_reject_.format("port refused frame 0x%03X len %u: %s", static_cast<unsigned>(p.frame.id),
                            static_cast<unsigned>(p.frame.len), to_string(r));
      }
    }
  }
  std::size_t kept = 0;
  for (std::size_t i = 0; i < backlog_count_; ++i) {
    if (!done[i]) backlog_[kept++] = backlog_[i];
  }
  backlog_count_ = kept;
}

void CanHal::run_master(std::int64_t now_ns, const HumanOutbox* prompts) noexcept {
  co::FrameOutput out(tick_buf_);
  const co::TickResult tr = master_.tick(now_ns, out);
  counters_.tick_refused += tr.refused;
  // A frame the backlog cannot hold is counted and explained inside queue_tx;
  // the Master sends its cyclic frames again next tick.
  for (const CanFrame& f : out.frames()) (void)queue_tx(f);
  // After the drives' frames: a prompt never delays a SYNC or an RPDO1.
  if (prompts != nullptr) queue_prompts(*prompts);
  flush_tx();
  drain_events();
  ++cycle_;
}

void CanHal::apply_command(std::int64_t now_ns, const ActuatorCommand& cmd) noexcept {
  if (cmd.quick_stop) {
    if (!quick_stop_latched_) master_.quick_stop_all(now_ns);
    quick_stop_latched_ = true;
    enable_requested_ = false;
  } else {
    quick_stop_latched_ = false;
    if (cmd.enable && !enable_requested_) {
      // A rising enable edge is the controller's explicit reset: it clears a trust
      // loss only if every cause is gone, else the enable is refused.
      if (!master_.trust_drives()) (void)master_.acknowledge_trust_loss(now_ns);
      const co::Result r = master_.enable_drives(now_ns);
      if (r != co::Result::kOk) {
        ++counters_.enable_refused;
        last_reject_.format("enable refused: %s%s%s", co::result_name(r),
                            master_.trust_drives() ? "" : ": ", master_.trust_reason().c_str());
      }
    } else if (!cmd.enable && enable_requested_) {
      (void)master_.disable_drives(now_ns);
    }
    enable_requested_ = cmd.enable;
  }

  std::array<double, kWheelCount> v{0.0, 0.0};
  if (enable_requested_) {
    bool ok = true;
    for (std::size_t i = 0; i < kWheelCount; ++i) {
      const double c = static_cast<double>(cmd.wheels[i].velocity_rad_s);
      if (!std::isfinite(c) || std::fabs(c) > layout_.drive.max_velocity_rad_s) ok = false;
      v[i] = layout_.drive_inverted[i] ? -c : c;
    }
    if (!ok) {
      // One wheel alone would spin the chair: refuse the pair.
      ++counters_.velocity_rejected;
      last_reject_.format("wheel command (%.3f, %.3f) rad/s not finite or beyond %.1f rad/s: both wheels 0",
                          static_cast<double>(cmd.wheels[0].velocity_rad_s),
                          static_cast<double>(cmd.wheels[1].velocity_rad_s),
                          layout_.drive.max_velocity_rad_s);
      v = {0.0, 0.0};
    }
  }
  for (std::size_t i = 0; i < kWheelCount; ++i) {
    if (master_.set_velocity(i, v[i]) != co::Result::kOk) {
      ++counters_.velocity_rejected;
      for (std::size_t j = 0; j < kWheelCount; ++j) (void)master_.set_velocity(j, 0.0);
      break;
    }
  }
}

HalStatus CanHal::write(std::int64_t now_ns, const ActuatorCommand& cmd) {
  ++counters_.writes;
  if (state_ != LifecycleState::kActive) {
    ++counters_.calls_in_wrong_state;
    return HalStatus::kError;
  }
  apply_command(now_ns, cmd);
  // Prompts go out whatever the command: a person whose chair just stopped is told why.
  run_master(now_ns, &cmd.human);
  if (bus_state_ == BusState::kBusOff) return HalStatus::kError;
  return backlog_count_ == 0 ? HalStatus::kOk : HalStatus::kDegraded;
}

}  // namespace marca::hal::canhal
