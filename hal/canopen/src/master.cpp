// Master facade: NMT master, SYNC/heartbeat producers, heartbeat/EMCY consumers,
// drive configuration by SDO, drive PDOs and the trust decision that turns any
// doubt about the drives into a quick stop.
#include "marca/hal/canopen/master.hpp"

#include <cmath>

namespace marca::hal::canopen {

namespace {

constexpr std::int64_t kNsPerMs = 1'000'000;
constexpr std::int64_t kNsPerUs = 1'000;
constexpr std::uint32_t kPdoInvalid = 0x80000000u;  // COB-ID bit 31: PDO disabled
constexpr std::uint32_t kConfigTag = 0xC0F10000u;

constexpr std::int64_t ms(std::uint32_t v) {
  return static_cast<std::int64_t>(v) * kNsPerMs;
}
constexpr long long to_ms(std::int64_t ns) {
  return static_cast<long long>(ns / kNsPerMs);
}

}  // namespace

const char* master_phase_name(MasterPhase p) noexcept {
  switch (p) {
    case MasterPhase::kIdle:
      return "idle";
    case MasterPhase::kConfiguring:
      return "configuring";
    case MasterPhase::kConfigured:
      return "configured";
    case MasterPhase::kRunning:
      return "running";
    case MasterPhase::kFailed:
      return "failed";
  }
  return "unknown";
}

const char* result_name(Result r) noexcept {
  switch (r) {
    case Result::kOk:
      return "ok";
    case Result::kWrongPhase:
      return "wrong phase";
    case Result::kNoTrust:
      return "drives not trusted";
    case Result::kOutOfRange:
      return "out of range";
    case Result::kUnknownDrive:
      return "unknown drive";
    case Result::kQueueFull:
      return "queue full";
    case Result::kBadConfig:
      return "bad configuration";
  }
  return "unknown";
}

MasterConfig MasterConfig::wheelchair() noexcept {
  MasterConfig c{};
  c.nodes[0] = {1, "left drive", NodeRole::kDrive, 2000, 300};
  c.nodes[1] = {2, "right drive", NodeRole::kDrive, 2000, 300};
  c.nodes[2] = {3, "laser", NodeRole::kDevice, 2000, 300};
  c.nodes[3] = {4, "BMS", NodeRole::kDevice, 2000, 300};
  c.nodes[4] = {5, "joystick", NodeRole::kDevice, 2000, 300};
  c.node_count = 5;
  return c;
}

bool validate(const MasterConfig& cfg, Reason& why) noexcept {
  if (cfg.node_count == 0 || cfg.node_count > kMaxNodes) {
    why.format("node_count %zu: must be 1..%zu", cfg.node_count, kMaxNodes);
    return false;
  }
  if (!is_valid_node_id(cfg.controller_id)) {
    why.format("controller_id %u: must be 1..127", static_cast<unsigned>(cfg.controller_id));
    return false;
  }
  std::size_t drives = 0;
  for (std::size_t i = 0; i < cfg.node_count; ++i) {
    const NodeConfig& n = cfg.nodes[i];
    if (!is_valid_node_id(n.id) || n.id == cfg.controller_id) {
      why.format("nodes[%zu]: id %u must be 1..127 and not the controller's", i,
                 static_cast<unsigned>(n.id));
      return false;
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (cfg.nodes[j].id == n.id) {
        why.format("nodes[%zu]: id %u used twice", i, static_cast<unsigned>(n.id));
        return false;
      }
    }
    if (n.name == nullptr || n.boot_timeout_ms == 0 || n.heartbeat_timeout_ms == 0) {
      why.format("nodes[%zu] (id %u): needs a name and non-zero timeouts", i,
                 static_cast<unsigned>(n.id));
      return false;
    }
    if (n.role == NodeRole::kDrive) {
      ++drives;
      if (cfg.drive.producer_heartbeat_ms == 0 ||
          cfg.drive.producer_heartbeat_ms >= n.heartbeat_timeout_ms) {
        why.format("nodes[%zu] (id %u): drive heartbeat %u ms must be >0 and below the limit %u ms",
                   i, static_cast<unsigned>(n.id),
                   static_cast<unsigned>(cfg.drive.producer_heartbeat_ms),
                   static_cast<unsigned>(n.heartbeat_timeout_ms));
        return false;
      }
    }
  }
  if (drives > kMaxDrives) {
    why.format("%zu drives: at most %zu", drives, kMaxDrives);
    return false;
  }
  const DriveSettings& d = cfg.drive;
  if (drives > 0) {
    if (cfg.heartbeat_period_ms == 0 || cfg.heartbeat_period_ms >= d.controller_timeout_ms) {
      why.format("heartbeat_period_ms %u must be >0 and below the drives' limit %u ms",
                 static_cast<unsigned>(cfg.heartbeat_period_ms),
                 static_cast<unsigned>(d.controller_timeout_ms));
      return false;
    }
    if (d.mode != 3 && d.mode != 9) {
      why.format("drive.mode %d: must be 3 (profile velocity) or 9 (cyclic synchronous velocity)",
                 static_cast<int>(d.mode));
      return false;
    }
  }
  if (!d.scaling.valid()) {
    why.format("drive.scaling: factors must be finite and > 0");
    return false;
  }
  if (!(std::isfinite(d.max_velocity_rad_s) && d.max_velocity_rad_s > 0.0 &&
        std::isfinite(d.plausible_velocity_rad_s) &&
        d.plausible_velocity_rad_s >= d.max_velocity_rad_s)) {
    why.format("drive velocities: need 0 < max_velocity_rad_s <= plausible_velocity_rad_s");
    return false;
  }
  std::int32_t probe = 0;
  if (!d.scaling.velocity_units(d.plausible_velocity_rad_s, probe)) {
    why.format("drive.plausible_velocity_rad_s does not fit INTEGER32 drive units");
    return false;
  }
  if (cfg.bad_frame_limit == 0) {
    why.format("bad_frame_limit must be at least 1");
    return false;
  }
  if (d.step_timeout_ms == 0 || d.tpdo_timeout_ms == 0 || d.sdo_timeout_ms == 0) {
    why.format("drive timeouts must be non-zero");
    return false;
  }
  if (cfg.sync_period_us != 0 &&
      static_cast<std::uint64_t>(d.tpdo_timeout_ms) * 1000u <= cfg.sync_period_us) {
    why.format("drive.tpdo_timeout_ms %u must exceed the SYNC period %u us",
               static_cast<unsigned>(d.tpdo_timeout_ms), static_cast<unsigned>(cfg.sync_period_us));
    return false;
  }
  return true;
}

ConfigSequence drive_config_sequence(const DriveSettings& s, NodeId node,
                                     NodeId controller) noexcept {
  ConfigSequence q{};
  auto write = [&q](std::uint16_t index, std::uint8_t sub, std::uint8_t size, std::uint32_t v) {
    q.steps[q.count++] = ConfigStep{SdoOp::kDownload, index, sub, size, v};
  };
  const std::uint32_t rpdo1 = cob_id(Function::kRpdo1, node);
  const std::uint32_t tpdo1 = cob_id(Function::kTpdo1, node);
  const std::uint32_t tpdo2 = cob_id(Function::kTpdo2, node);

  write(0x1017, 0x00, 2, s.producer_heartbeat_ms);
  write(0x1016, 0x01, 4, (static_cast<std::uint32_t>(controller) << 16) | s.controller_timeout_ms);
  // Each PDO: disable, clear the mapping, map, set the count, transmission type, enable
  // (CiA 301 requires the PDO invalid and sub 0 = 0 while the mapping changes).
  write(0x1400, 0x01, 4, kPdoInvalid | rpdo1);
  write(0x1600, 0x00, 1, 0);
  write(0x1600, 0x01, 4, drive_pdo::kMapControlword);
  write(0x1600, 0x02, 4, drive_pdo::kMapTargetVelocity);
  write(0x1600, 0x00, 1, 2);
  write(0x1400, 0x02, 1, s.rpdo_transmission_type);
  write(0x1400, 0x01, 4, rpdo1);
  write(0x1800, 0x01, 4, kPdoInvalid | tpdo1);
  write(0x1A00, 0x00, 1, 0);
  write(0x1A00, 0x01, 4, drive_pdo::kMapStatusword);
  write(0x1A00, 0x02, 4, drive_pdo::kMapVelocityActual);
  write(0x1A00, 0x00, 1, 2);
  write(0x1800, 0x02, 1, s.tpdo_transmission_type);
  write(0x1800, 0x01, 4, tpdo1);
  write(0x1801, 0x01, 4, kPdoInvalid | tpdo2);
  write(0x1A01, 0x00, 1, 0);
  write(0x1A01, 0x01, 4, drive_pdo::kMapPositionActual);
  write(0x1A01, 0x00, 1, 1);
  write(0x1801, 0x02, 1, s.tpdo_transmission_type);
  write(0x1801, 0x01, 4, tpdo2);
  // TPDO3/4 off: their default mappings would arrive as frames nobody decodes.
  write(0x1802, 0x01, 4, kPdoInvalid | cob_id(Function::kTpdo3, node));
  write(0x1803, 0x01, 4, kPdoInvalid | cob_id(Function::kTpdo4, node));
  write(cia402::kIndexModesOfOperation, 0x00, 1, static_cast<std::uint8_t>(s.mode));
  write(cia402::kIndexQuickStopOption, 0x00, 2, static_cast<std::uint16_t>(s.quick_stop_option));
  q.steps[q.count++] = ConfigStep{SdoOp::kUpload, cia402::kIndexModesDisplay, 0x00, 0,
                                  static_cast<std::uint8_t>(s.mode)};
  return q;
}

// ---------------------------------------------------------------------------

Master::Master(const MasterConfig& cfg) noexcept : cfg_(cfg) {
  config_ok_ = validate(cfg_, phase_reason_);
  if (!config_ok_) {
    phase_ = MasterPhase::kFailed;
    return;
  }
  node_count_ = cfg_.node_count;
  for (std::size_t i = 0; i < node_count_; ++i) {
    NodeRt& n = nodes_[i];
    n.cfg = cfg_.nodes[i];
    n.sdo.bind(n.cfg.id);
    if (n.cfg.role == NodeRole::kDrive) {
      DriveRt& d = drives_[drive_count_];
      d.node_slot = i;
      d.sm = Drive402(n.cfg.id, n.cfg.name, ms(cfg_.drive.step_timeout_ms));
      sequences_[drive_count_] = drive_config_sequence(cfg_.drive, n.cfg.id, cfg_.controller_id);
      n.drive = static_cast<int>(drive_count_);
      ++drive_count_;
    }
  }
}

Master::NodeRt* Master::find(NodeId id) noexcept {
  for (std::size_t i = 0; i < node_count_; ++i) {
    if (nodes_[i].cfg.id == id) return &nodes_[i];
  }
  return nullptr;
}

SdoClient* Master::sdo(NodeId id) noexcept {
  NodeRt* n = find(id);
  return n != nullptr ? &n->sdo : nullptr;
}

void Master::post(std::int64_t now_ns, NodeId node, EventKind kind, const Reason& text) noexcept {
  Event e{};
  e.time_ns = now_ns;
  e.node = node;
  e.kind = kind;
  e.text = text;
  if (!events_.try_push(e)) ++counters_.events_dropped;
}

void Master::node_fault(NodeRt& n, std::int64_t now_ns, EventKind kind,
                        const Reason& why) noexcept {
  n.fault = true;
  n.fault_reason = why;
  post(now_ns, n.cfg.id, kind, why);
}

void Master::lose_trust(std::int64_t now_ns, const Reason& why) noexcept {
  if (!trust_) return;  // the first cause is the one worth reading
  trust_ = false;
  trust_reason_ = why;
  drives_enabled_ = false;
  for (std::size_t i = 0; i < drive_count_; ++i) {
    drives_[i].sm.set_goal(DriveGoal::kQuickStop, now_ns);
    drives_[i].reported_failure = false;
  }
  Reason r;
  r.format("quick stop, drives not trusted: %s", why.c_str());
  post(now_ns, 0, EventKind::kTrustLost, r);
}

void Master::fail_phase(std::int64_t now_ns, NodeId node, const Reason& why) noexcept {
  if (phase_ == MasterPhase::kConfiguring) {
    phase_ = MasterPhase::kFailed;
    phase_reason_ = why;
    post(now_ns, node, EventKind::kConfigFailed, why);
  }
}

void Master::set_expected(NmtState s, std::int64_t now_ns) noexcept {
  for (std::size_t i = 0; i < node_count_; ++i) {
    nodes_[i].expected = s;
    nodes_[i].expected_since_ns = now_ns;
    nodes_[i].reported_state = 0xFF;
  }
}

// ---------------------------------------------------------------------------
// Lifecycle

Result Master::configure(std::int64_t now_ns) noexcept {
  if (!config_ok_) return Result::kBadConfig;
  if (phase_ == MasterPhase::kRunning || phase_ == MasterPhase::kConfiguring) {
    return Result::kWrongPhase;
  }
  for (std::size_t i = 0; i < node_count_; ++i) {
    NodeRt& n = nodes_[i];
    n.seen = false;
    n.alive = false;
    n.nmt_state = 0;
    n.fault = false;
    n.fault_reason.clear();
    n.expect_boot = false;
    n.sdo.reset();
  }
  for (std::size_t i = 0; i < drive_count_; ++i) {
    DriveRt& d = drives_[i];
    d.config_step = 0;
    d.config_attempts = 0;
    d.config_waiting = false;
    d.configured = false;
    d.config_failed = false;
    d.tpdo1_seen = false;
    d.tpdo_fresh = false;
    d.bad_in_row = 0;
    d.commanded_rad_s = 0.0;
    d.commanded_units = 0;
    d.target_units = 0;
    d.sm.set_goal(DriveGoal::kDisabled, now_ns);
  }
  trust_ = true;
  trust_reason_.clear();
  drives_enabled_ = false;
  bus_off_ = false;
  phase_ = MasterPhase::kConfiguring;
  phase_reason_.clear();
  configure_ns_ = now_ns;
  nmt_count_ = 0;
  if (cfg_.reset_nodes_on_configure) {
    nmt_queue_[nmt_count_++] = NmtMessage{NmtCommand::kResetCommunication, 0};
  }
  set_expected(NmtState::kPreOperational, now_ns);
  heartbeat_started_ = true;
  next_heartbeat_ns_ = now_ns;
  next_sync_ns_ = now_ns;
  sync_started_ = false;
  heartbeat_phase_set_ = false;
  return Result::kOk;
}

Result Master::start(std::int64_t now_ns) noexcept {
  if (!config_ok_) return Result::kBadConfig;
  if (phase_ != MasterPhase::kConfigured) return Result::kWrongPhase;
  if (nmt_count_ >= kNmtQueueDepth) return Result::kQueueFull;
  nmt_queue_[nmt_count_++] = NmtMessage{NmtCommand::kStart, 0};
  phase_ = MasterPhase::kRunning;
  start_ns_ = now_ns;
  set_expected(NmtState::kOperational, now_ns);
  for (std::size_t i = 0; i < drive_count_; ++i) {
    DriveRt& d = drives_[i];
    const NodeRt& n = nodes_[d.node_slot];
    d.last_tpdo1_ns = now_ns;  // the staleness clock starts with the start command
    d.tpdo1_seen = false;
    d.tpdo_fresh = false;
    // Statuswords only flow once started: the step timeout starts now too.
    d.sm = Drive402(n.cfg.id, n.cfg.name, ms(cfg_.drive.step_timeout_ms));
    d.sm.set_goal(trust_ ? DriveGoal::kDisabled : DriveGoal::kQuickStop, now_ns);
    d.reported_failure = false;
  }
  return Result::kOk;
}

Result Master::enable_drives(std::int64_t now_ns) noexcept {
  if (!config_ok_) return Result::kBadConfig;
  if (phase_ != MasterPhase::kRunning) return Result::kWrongPhase;
  if (!trust_) return Result::kNoTrust;
  for (std::size_t i = 0; i < drive_count_; ++i) {
    drives_[i].sm.set_goal(DriveGoal::kEnabled, now_ns);
    drives_[i].reported_failure = false;
    drives_[i].last_failure.clear();
  }
  drives_enabled_ = true;
  return Result::kOk;
}

Result Master::disable_drives(std::int64_t now_ns) noexcept {
  if (!config_ok_) return Result::kBadConfig;
  drives_enabled_ = false;
  for (std::size_t i = 0; i < drive_count_; ++i) {
    // After a trust loss the drives stay in quick stop until enabled again.
    if (trust_) drives_[i].sm.set_goal(DriveGoal::kDisabled, now_ns);
    drives_[i].reported_failure = false;
    drives_[i].commanded_rad_s = 0.0;
    drives_[i].commanded_units = 0;
  }
  return Result::kOk;
}

void Master::quick_stop_all(std::int64_t now_ns) noexcept {
  drives_enabled_ = false;
  for (std::size_t i = 0; i < drive_count_; ++i) {
    drives_[i].sm.set_goal(DriveGoal::kQuickStop, now_ns);
    drives_[i].reported_failure = false;
    drives_[i].commanded_rad_s = 0.0;
    drives_[i].commanded_units = 0;
  }
}

Result Master::set_velocity(std::size_t drive, double rad_s) noexcept {
  if (!config_ok_) return Result::kBadConfig;
  if (drive >= drive_count_) return Result::kUnknownDrive;
  std::int32_t units = 0;
  if (!std::isfinite(rad_s) || std::fabs(rad_s) > cfg_.drive.max_velocity_rad_s ||
      !cfg_.drive.scaling.velocity_units(rad_s, units)) {
    return Result::kOutOfRange;  // the previous command stays in force
  }
  drives_[drive].commanded_rad_s = rad_s;
  drives_[drive].commanded_units = units;
  return Result::kOk;
}

Result Master::send_nmt(NmtCommand cmd, NodeId target) noexcept {
  if (!config_ok_) return Result::kBadConfig;
  if (target > kMaxNodeId) return Result::kOutOfRange;
  if (nmt_count_ >= kNmtQueueDepth) return Result::kQueueFull;
  nmt_queue_[nmt_count_++] = NmtMessage{cmd, target};
  // What the caller commands is what the supervision expects from now on.
  for (std::size_t i = 0; i < node_count_; ++i) {
    NodeRt& n = nodes_[i];
    if (target != 0 && n.cfg.id != target) continue;
    switch (cmd) {
      case NmtCommand::kStart:
        n.expected = NmtState::kOperational;
        break;
      case NmtCommand::kStop:
        n.expected = NmtState::kStopped;
        break;
      case NmtCommand::kEnterPreOperational:
      case NmtCommand::kResetNode:
      case NmtCommand::kResetCommunication:
        n.expected = NmtState::kPreOperational;
        break;
    }
    n.expect_boot = cmd == NmtCommand::kResetNode || cmd == NmtCommand::kResetCommunication;
    n.expected_since_ns = last_now_ns_;
    n.reported_state = 0xFF;
  }
  return Result::kOk;
}

Result Master::acknowledge_trust_loss(std::int64_t now_ns) noexcept {
  if (!config_ok_) return Result::kBadConfig;
  if (trust_) return Result::kOk;
  if (bus_off_) return Result::kNoTrust;
  for (std::size_t i = 0; i < drive_count_; ++i) {
    const DriveRt& d = drives_[i];
    const NodeRt& n = nodes_[d.node_slot];
    if (!n.alive) return Result::kNoTrust;
    if (phase_ == MasterPhase::kRunning &&
        (!d.tpdo1_seen || now_ns - d.last_tpdo1_ns > ms(cfg_.drive.tpdo_timeout_ms))) {
      return Result::kNoTrust;
    }
  }
  trust_ = true;
  trust_reason_.clear();
  for (std::size_t i = 0; i < drive_count_; ++i) drives_[i].bad_in_row = 0;
  return Result::kOk;
}

void Master::on_bus_off(std::int64_t now_ns) noexcept {
  ++counters_.bus_off;
  bus_off_ = true;
  Reason r;
  r.format("CAN bus-off: the controller left the bus, drive state unknown");
  lose_trust(now_ns, r);
}

// ---------------------------------------------------------------------------
// Receive path

void Master::reject(FrameError e, const CanFrame& f, const char* what, NodeRt* n) noexcept {
  switch (e) {
    case FrameError::kWrongFormat:
      ++counters_.rejected_format;
      break;
    case FrameError::kWrongLength:
      ++counters_.rejected_length;
      break;
    case FrameError::kBadValue:
      ++counters_.rejected_value;
      break;
    case FrameError::kWrongId:
      ++counters_.rejected_unknown_id;
      break;
    case FrameError::kNone:
      break;
  }
  if (n != nullptr) {
    last_reject_.format("node %u (%s) frame 0x%03X len %u: %s: %s",
                        static_cast<unsigned>(n->cfg.id), n->cfg.name, static_cast<unsigned>(f.id),
                        static_cast<unsigned>(f.len), what, frame_error_name(e));
  } else {
    last_reject_.format("frame 0x%03X len %u: %s: %s", static_cast<unsigned>(f.id),
                        static_cast<unsigned>(f.len), what, frame_error_name(e));
  }
}

void Master::note_bad_drive_frame(NodeRt& n, std::int64_t now_ns) noexcept {
  DriveRt& d = drives_[static_cast<std::size_t>(n.drive)];
  if (d.bad_in_row < 0xFF) ++d.bad_in_row;
  if (d.bad_in_row >= cfg_.bad_frame_limit) {
    Reason r;
    r.format("node %u (%s): %u bad PDOs in a row, last: %s", static_cast<unsigned>(n.cfg.id),
             n.cfg.name, static_cast<unsigned>(d.bad_in_row), last_reject_.c_str());
    lose_trust(now_ns, r);
  }
}

void Master::on_frame(const CanFrame& f, std::int64_t now_ns) noexcept {
  ++counters_.frames_rx;
  last_now_ns_ = now_ns;
  if (f.is_error()) {
    on_error_frame(f, now_ns);
    return;
  }
  if (f.is_extended() || f.is_rtr() || f.is_fd()) {
    reject(FrameError::kWrongFormat, f, "CANopen", nullptr);
    return;
  }
  const CobId c = classify_cob_id(f.id);
  switch (c.function) {
    case Function::kUnknown:
      ++counters_.rejected_unknown_id;
      last_reject_.format("frame 0x%03X len %u: COB-ID not in the CANopen predefined set",
                          static_cast<unsigned>(f.id), static_cast<unsigned>(f.len));
      return;
    case Function::kNmt:
    case Function::kSync:
      // We are the only NMT master and SYNC producer on this bus.
      ++counters_.rejected_unexpected;
      last_reject_.format("frame 0x%03X: %s from another node; this controller is the only %s",
                          static_cast<unsigned>(f.id), function_name(c.function),
                          c.function == Function::kNmt ? "NMT master" : "SYNC producer");
      return;
    case Function::kTime:
      ++counters_.foreign_pdos;
      return;
    default:
      break;
  }
  NodeRt* n = find(c.node);
  if (n == nullptr) {
    ++counters_.rejected_unexpected_node;
    last_reject_.format("frame 0x%03X (%s) from node %u, which is not on the configured bus",
                        static_cast<unsigned>(f.id), function_name(c.function),
                        static_cast<unsigned>(c.node));
    return;
  }
  const bool is_drive = n->drive >= 0;
  switch (c.function) {
    case Function::kHeartbeat:
      on_heartbeat(f, *n, now_ns);
      return;
    case Function::kEmcy:
      on_emcy(f, *n, now_ns);
      return;
    case Function::kSdoTx: {
      const FrameError e = n->sdo.on_response(f, now_ns);
      if (e == FrameError::kBadValue) {
        ++counters_.rejected_unexpected;
        last_reject_.format("node %u (%s) SDO response 0x%03X with no transfer waiting",
                            static_cast<unsigned>(n->cfg.id), n->cfg.name,
                            static_cast<unsigned>(f.id));
      } else if (e != FrameError::kNone) {
        reject(e, f, "SDO response", n);
      }
      return;
    }
    case Function::kTpdo1:
      if (is_drive) {
        on_tpdo1(f, *n, now_ns);
      } else {
        ++counters_.foreign_pdos;
      }
      return;
    case Function::kTpdo2:
      if (is_drive) {
        on_tpdo2(f, *n, now_ns);
      } else {
        ++counters_.foreign_pdos;
      }
      return;
    case Function::kRpdo1:
    case Function::kRpdo2:
    case Function::kRpdo3:
    case Function::kRpdo4:
    case Function::kTpdo3:
    case Function::kTpdo4:
      if (is_drive) {
        // Only we command the drives, and their TPDO3/4 are disabled at configure.
        ++counters_.rejected_unexpected;
        last_reject_.format("node %u (%s) %s 0x%03X: not part of the drive mapping",
                            static_cast<unsigned>(n->cfg.id), n->cfg.name,
                            function_name(c.function), static_cast<unsigned>(f.id));
      } else {
        ++counters_.foreign_pdos;
      }
      return;
    case Function::kSdoRx:  // another client's request (or our own echo): not ours to judge
      ++counters_.foreign_pdos;
      return;
    default:
      return;
  }
}

void Master::on_error_frame(const CanFrame& f, std::int64_t now_ns) noexcept {
  ++counters_.error_frames;
  // SocketCAN error class bits live in the id; 0x40 is CAN_ERR_BUSOFF.
  constexpr std::uint32_t kCanErrBusOff = 0x00000040u;
  if ((f.id & kCanErrBusOff) != 0) on_bus_off(now_ns);
}

void Master::on_heartbeat(const CanFrame& f, NodeRt& n, std::int64_t now_ns) noexcept {
  Heartbeat hb{};
  const FrameError e = decode_heartbeat(f, hb);
  if (e != FrameError::kNone) {
    reject(e, f, "heartbeat", &n);
    return;
  }
  ++counters_.heartbeat_rx;
  bus_off_ = false;  // a frame got through: the controller is back on the bus
  const auto id = static_cast<unsigned>(n.cfg.id);
  Reason r;
  if (hb.state == NmtState::kBootUp) {
    ++n.boot_count;
    const bool unexpected = n.seen && !n.expect_boot &&
                            (phase_ == MasterPhase::kConfigured || phase_ == MasterPhase::kRunning);
    const bool commanded = n.seen && n.expect_boot &&
                           (phase_ == MasterPhase::kConfigured || phase_ == MasterPhase::kRunning);
    n.expect_boot = false;
    if (commanded && n.drive >= 0) {
      // A drive reset on request lost its configuration all the same.
      r.format("node %u (%s) reset on request: its configuration is gone", id, n.cfg.name);
      post(now_ns, n.cfg.id, EventKind::kBoot, r);
      drives_[static_cast<std::size_t>(n.drive)].configured = false;
      lose_trust(now_ns, r);
    } else if (unexpected) {
      r.format("node %u (%s) rebooted: boot-up received while %s", id, n.cfg.name,
               master_phase_name(phase_));
      node_fault(n, now_ns, EventKind::kUnexpectedState, r);
      if (n.drive >= 0) {
        drives_[static_cast<std::size_t>(n.drive)].configured = false;
        lose_trust(now_ns, r);
      }
    } else {
      r.format("node %u (%s) booted", id, n.cfg.name);
      post(now_ns, n.cfg.id, EventKind::kBoot, r);
      if (n.drive >= 0 && phase_ == MasterPhase::kConfiguring) {
        // A reboot mid-configuration loses what was written: start over.
        DriveRt& d = drives_[static_cast<std::size_t>(n.drive)];
        if (!d.config_failed) {
          d.config_step = 0;
          d.config_waiting = false;
          d.configured = false;
          n.sdo.reset();
          SdoResult stale{};
          while (n.sdo.take_result(stale)) {
          }
        }
      }
    }
  }
  if (n.seen && !n.alive) {
    r.format("node %u (%s) heartbeat resumed (%s)", id, n.cfg.name, nmt_state_name(hb.state));
    post(now_ns, n.cfg.id, EventKind::kHeartbeatResumed, r);
  }
  n.seen = true;
  n.alive = true;
  n.last_hb_ns = now_ns;
  n.nmt_state = static_cast<std::uint8_t>(hb.state);

  if (hb.state == NmtState::kBootUp) return;
  if (hb.state == n.expected) {
    n.reported_state = 0xFF;
    return;
  }
  // A node needs a moment to follow an NMT command: judge only after its heartbeat limit.
  if (now_ns - n.expected_since_ns <= ms(n.cfg.heartbeat_timeout_ms)) return;
  if (n.reported_state == static_cast<std::uint8_t>(hb.state)) return;
  n.reported_state = static_cast<std::uint8_t>(hb.state);
  r.format("node %u (%s) unexpected NMT state %s (expected %s)", id, n.cfg.name,
           nmt_state_name(hb.state), nmt_state_name(n.expected));
  node_fault(n, now_ns, EventKind::kUnexpectedState, r);
  if (n.drive >= 0 && phase_ == MasterPhase::kRunning) lose_trust(now_ns, r);
}

void Master::on_emcy(const CanFrame& f, NodeRt& n, std::int64_t now_ns) noexcept {
  Emcy e{};
  const FrameError err = decode_emcy(f, e);
  if (err != FrameError::kNone) {
    reject(err, f, "EMCY", &n);
    return;
  }
  ++counters_.emcy_rx;
  ++n.emcy_count;
  n.emcy_active = !e.is_reset();
  format_emcy(e, n.last_emcy);
  Reason r;
  r.format("node %u (%s) EMCY %s", static_cast<unsigned>(n.cfg.id), n.cfg.name,
           n.last_emcy.c_str());
  post(now_ns, n.cfg.id, EventKind::kEmcy, r);
}

void Master::on_tpdo1(const CanFrame& f, NodeRt& n, std::int64_t now_ns) noexcept {
  drive_pdo::Tpdo1 p{};
  const FrameError e = drive_pdo::decode_tpdo1(f, p);
  if (e != FrameError::kNone) {
    reject(e, f, "TPDO1 (statusword, velocity)", &n);
    note_bad_drive_frame(n, now_ns);
    return;
  }
  if (phase_ != MasterPhase::kRunning) {
    ++counters_.rejected_unexpected;
    last_reject_.format("node %u (%s) TPDO1 while %s: drives send PDOs only when started",
                        static_cast<unsigned>(n.cfg.id), n.cfg.name, master_phase_name(phase_));
    return;
  }
  DriveRt& d = drives_[static_cast<std::size_t>(n.drive)];
  if (cia402::decode_power_state(p.statusword) == cia402::PowerState::kUnknown) {
    reject(FrameError::kBadValue, f, "TPDO1 statusword is no CiA 402 state", &n);
    last_reject_.append(" (0x%04X)", static_cast<unsigned>(p.statusword));
    note_bad_drive_frame(n, now_ns);
    return;
  }
  const double v = cfg_.drive.scaling.velocity_rad_s(p.velocity_actual);
  if (std::fabs(v) > cfg_.drive.plausible_velocity_rad_s) {
    reject(FrameError::kBadValue, f, "TPDO1 velocity beyond plausible", &n);
    last_reject_.append(" (%.3f rad/s, limit %.1f)", v, cfg_.drive.plausible_velocity_rad_s);
    note_bad_drive_frame(n, now_ns);
    return;
  }
  d.sm.on_statusword(p.statusword, now_ns);
  d.velocity_units = p.velocity_actual;
  d.tpdo1_seen = true;
  d.tpdo_fresh = true;
  d.last_tpdo1_ns = now_ns;
  d.bad_in_row = 0;
}

void Master::on_tpdo2(const CanFrame& f, NodeRt& n, std::int64_t now_ns) noexcept {
  drive_pdo::Tpdo2 p{};
  const FrameError e = drive_pdo::decode_tpdo2(f, p);
  if (e != FrameError::kNone) {
    reject(e, f, "TPDO2 (position)", &n);
    note_bad_drive_frame(n, now_ns);
    return;
  }
  if (phase_ != MasterPhase::kRunning) {
    ++counters_.rejected_unexpected;
    last_reject_.format("node %u (%s) TPDO2 while %s: drives send PDOs only when started",
                        static_cast<unsigned>(n.cfg.id), n.cfg.name, master_phase_name(phase_));
    return;
  }
  DriveRt& d = drives_[static_cast<std::size_t>(n.drive)];
  d.position_units = p.position_actual;
}

// ---------------------------------------------------------------------------
// Periodic work

void Master::run_configuration(std::int64_t now_ns) noexcept {
  for (std::size_t i = 0; i < drive_count_; ++i) {
    DriveRt& d = drives_[i];
    NodeRt& n = nodes_[d.node_slot];
    if (!n.seen || d.configured || d.config_failed) continue;
    const ConfigSequence& seq = sequences_[i];
    SdoResult res{};
    while (d.config_waiting && n.sdo.take_result(res)) {
      if (res.tag != kConfigTag + d.config_step) continue;  // from before a restart
      d.config_waiting = false;
      const ConfigStep& step = seq.steps[d.config_step];
      Reason why;
      const auto id = static_cast<unsigned>(n.cfg.id);
      const auto idx = static_cast<unsigned>(step.index);
      const auto sub = static_cast<unsigned>(step.subindex);
      if (!res.ok()) {
        ++counters_.sdo_failures;
        const auto code = static_cast<unsigned long>(res.abort_code);
        switch (res.status) {
          case SdoStatus::kServerAbort:
            why.format("node %u (%s) configuration failed at 0x%04X:%02X: SDO abort 0x%08lX (%s)",
                       id, n.cfg.name, idx, sub, code, sdo_abort_text(res.abort_code));
            break;
          case SdoStatus::kTimeout:
            why.format(
                "node %u (%s) configuration failed at 0x%04X:%02X: no SDO response within "
                "%u ms (sent abort 0x%08lX)",
                id, n.cfg.name, idx, sub, static_cast<unsigned>(cfg_.drive.sdo_timeout_ms), code);
            break;
          default:
            why.format(
                "node %u (%s) configuration failed at 0x%04X:%02X: SDO protocol error, "
                "sent abort 0x%08lX (%s)",
                id, n.cfg.name, idx, sub, code, sdo_abort_text(res.abort_code));
            break;
        }
      } else if (step.op == SdoOp::kUpload && static_cast<std::int8_t>(res.value_u32() & 0xFFu) !=
                                                  static_cast<std::int8_t>(step.value)) {
        const auto got = static_cast<std::int8_t>(res.value_u32() & 0xFFu);
        const auto want = static_cast<std::int8_t>(step.value);
        why.format("node %u (%s) configuration failed: 0x%04X:%02X reads %d (%s), expected %d (%s)",
                   id, n.cfg.name, idx, sub, static_cast<int>(got), cia402::mode_name(got),
                   static_cast<int>(want), cia402::mode_name(want));
      }
      const bool transport = !res.ok() && res.status != SdoStatus::kServerAbort;
      if (!why.empty() && transport && d.config_attempts + 1U < kConfigAttempts) {
        ++d.config_attempts;
        ++counters_.config_retries;
        Reason again;
        again.format("%s; configuring it again (attempt %u of %u)", why.c_str(),
                     static_cast<unsigned>(d.config_attempts + 1U),
                     static_cast<unsigned>(kConfigAttempts));
        post(now_ns, n.cfg.id, EventKind::kConfigFailed, again);
        d.config_step = 0;
        break;
      }
      if (!why.empty()) {
        d.config_failed = true;
        node_fault(n, now_ns, EventKind::kConfigFailed, why);
        fail_phase(now_ns, n.cfg.id, why);
        break;
      }
      ++d.config_step;
      if (d.config_step >= seq.count) {
        d.configured = true;
        why.format("node %u (%s) configured: %zu SDO transfers", id, n.cfg.name, seq.count);
        post(now_ns, n.cfg.id, EventKind::kConfigured, why);
      }
    }
    if (d.config_failed || d.configured || d.config_waiting) continue;
    const ConfigStep& step = seq.steps[d.config_step];
    const std::uint32_t tag = kConfigTag + static_cast<std::uint32_t>(d.config_step);
    const std::int64_t timeout = ms(cfg_.drive.sdo_timeout_ms);
    SdoSubmit s = SdoSubmit::kBusy;
    if (step.op == SdoOp::kUpload) {
      s = n.sdo.upload(step.index, step.subindex, timeout, tag);
    } else {
      std::uint8_t bytes[4];
      put_u32(bytes, step.value);
      s = n.sdo.download(step.index, step.subindex, bytes, step.size, timeout, tag);
    }
    if (s == SdoSubmit::kAccepted) d.config_waiting = true;
  }
}

void Master::supervise(std::int64_t now_ns) noexcept {
  Reason r;
  for (std::size_t i = 0; i < node_count_; ++i) {
    NodeRt& n = nodes_[i];
    const auto id = static_cast<unsigned>(n.cfg.id);
    if (!n.seen) {
      if (!n.fault && now_ns - configure_ns_ > ms(n.cfg.boot_timeout_ms)) {
        r.format("node %u (%s) did not boot within %u ms", id, n.cfg.name,
                 static_cast<unsigned>(n.cfg.boot_timeout_ms));
        node_fault(n, now_ns, EventKind::kBootTimeout, r);
        fail_phase(now_ns, n.cfg.id, r);
        if (n.drive >= 0) lose_trust(now_ns, r);
      }
      continue;
    }
    if (n.alive && now_ns - n.last_hb_ns > ms(n.cfg.heartbeat_timeout_ms)) {
      n.alive = false;
      r.format("node %u (%s) heartbeat lost: none for %lld ms, limit %u ms", id, n.cfg.name,
               to_ms(now_ns - n.last_hb_ns), static_cast<unsigned>(n.cfg.heartbeat_timeout_ms));
      node_fault(n, now_ns, EventKind::kHeartbeatLost, r);
      fail_phase(now_ns, n.cfg.id, r);
      if (n.drive >= 0) lose_trust(now_ns, r);
    }
  }

  if (phase_ == MasterPhase::kConfiguring) {
    run_configuration(now_ns);
    if (phase_ == MasterPhase::kConfiguring) {
      bool done = true;
      for (std::size_t i = 0; i < node_count_; ++i) done = done && nodes_[i].seen;
      for (std::size_t i = 0; i < drive_count_; ++i) done = done && drives_[i].configured;
      if (done) {
        phase_ = MasterPhase::kConfigured;
        r.format("%zu nodes booted, %zu drives configured", node_count_, drive_count_);
        post(now_ns, 0, EventKind::kConfigured, r);
      }
    }
  }

  if (phase_ != MasterPhase::kRunning) return;
  for (std::size_t i = 0; i < drive_count_; ++i) {
    DriveRt& d = drives_[i];
    const NodeRt& n = nodes_[d.node_slot];
    d.sm.update(now_ns);
    if (d.sm.progress() == DriveProgress::kFailed && !d.reported_failure) {
      d.reported_failure = true;
      d.last_failure = d.sm.failure();
      post(now_ns, n.cfg.id, EventKind::kDriveFailed, d.sm.failure());
      lose_trust(now_ns, d.sm.failure());
    }
    const std::int64_t age = now_ns - d.last_tpdo1_ns;
    d.tpdo_fresh = d.tpdo1_seen && age <= ms(cfg_.drive.tpdo_timeout_ms);
    if (age > ms(cfg_.drive.tpdo_timeout_ms) && trust_) {
      r.format("node %u (%s) TPDO1 stale: none for %lld ms, limit %u ms",
               static_cast<unsigned>(n.cfg.id), n.cfg.name, to_ms(age),
               static_cast<unsigned>(cfg_.drive.tpdo_timeout_ms));
      lose_trust(now_ns, r);
    }
  }
}

TickResult Master::tick(std::int64_t now_ns, FrameOutput& out) noexcept {
  TickResult result{};
  last_now_ns_ = now_ns;
  if (!config_ok_ || phase_ == MasterPhase::kIdle) return result;
  const std::size_t before = out.size();
  const std::uint32_t refused_before = out.refused();

  supervise(now_ns);

  if (heartbeat_started_ && cfg_.heartbeat_period_ms != 0 && now_ns >= next_heartbeat_ns_) {
    const NmtState s = !bootup_sent_                     ? NmtState::kBootUp
                       : phase_ == MasterPhase::kRunning ? NmtState::kOperational
                                                         : NmtState::kPreOperational;
    if (out.push(encode_heartbeat(cfg_.controller_id, s))) bootup_sent_ = true;
    const std::int64_t period = ms(cfg_.heartbeat_period_ms);
    // The first heartbeat sets the phase; after a late tick, restart it from now.
    if (!heartbeat_phase_set_) {
      heartbeat_phase_set_ = true;
      next_heartbeat_ns_ = now_ns;
    }
    next_heartbeat_ns_ += period;
    if (next_heartbeat_ns_ <= now_ns) next_heartbeat_ns_ = now_ns + period;
  }

  std::size_t sent = 0;
  while (sent < nmt_count_ &&
         out.push(encode_nmt(nmt_queue_[sent].command, nmt_queue_[sent].target))) {
    ++sent;
  }
  for (std::size_t i = sent; i < nmt_count_; ++i) nmt_queue_[i - sent] = nmt_queue_[i];
  nmt_count_ -= sent;

  bool cycle = cfg_.sync_period_us == 0;
  if (!cycle) {
    // Half a period of tolerance: a loop running at the SYNC period sends one SYNC
    // per tick even when its ticks jitter around the period.
    const std::int64_t period = static_cast<std::int64_t>(cfg_.sync_period_us) * kNsPerUs;
    const std::int64_t half = period / 2;
    if (!sync_started_ || now_ns + half >= next_sync_ns_) {
      if (out.push(encode_sync())) {
        ++counters_.sync_tx;
        cycle = true;
      }
      if (!sync_started_) {
        sync_started_ = true;  // the first SYNC sets the phase of the period
        next_sync_ns_ = now_ns;
      }
      if (now_ns - next_sync_ns_ >= half) {
        ++counters_.sync_overruns;  // at least half a period late: restart the phase
        next_sync_ns_ = now_ns;
      }
      next_sync_ns_ += period;
    }
  }

  if (phase_ == MasterPhase::kRunning && cycle) {
    for (std::size_t i = 0; i < drive_count_; ++i) {
      DriveRt& d = drives_[i];
      const std::uint16_t cw = d.sm.next_controlword();
      const bool may_move = trust_ && drives_enabled_ && d.sm.goal() == DriveGoal::kEnabled &&
                            d.sm.progress() == DriveProgress::kReached && d.sm.operation_enabled();
      d.target_units = may_move ? d.commanded_units : 0;
      const NodeId id = nodes_[d.node_slot].cfg.id;
      (void)out.push(drive_pdo::encode_rpdo1(id, {cw, d.target_units}));
    }
  }

  for (std::size_t i = 0; i < node_count_; ++i) nodes_[i].sdo.poll(now_ns, out);

  result.frames = out.size() - before;
  result.refused = out.refused() - refused_before;
  counters_.frames_tx += result.frames;
  counters_.output_full += result.refused;
  return result;
}

// ---------------------------------------------------------------------------
// Views

NodeView Master::node(std::size_t slot) const noexcept {
  NodeView v{};
  if (slot >= node_count_) return v;
  const NodeRt& n = nodes_[slot];
  v.id = n.cfg.id;
  v.name = n.cfg.name;
  v.role = n.cfg.role;
  v.seen = n.seen;
  v.alive = n.alive;
  v.nmt_state = n.nmt_state;
  v.boot_count = n.boot_count;
  v.fault = n.fault;
  v.fault_reason = &n.fault_reason;
  v.emcy_count = n.emcy_count;
  v.emcy_active = n.emcy_active;
  v.last_emcy = &n.last_emcy;
  return v;
}

DriveView Master::drive(std::size_t slot) const noexcept {
  DriveView v{};
  if (slot >= drive_count_) return v;
  const DriveRt& d = drives_[slot];
  const NodeRt& n = nodes_[d.node_slot];
  v.node = n.cfg.id;
  v.name = n.cfg.name;
  v.state = d.sm.state();
  v.statusword = d.sm.statusword();
  v.controlword = d.sm.last_controlword();
  v.goal = d.sm.goal();
  v.progress = d.sm.progress();
  v.velocity_rad_s = cfg_.drive.scaling.velocity_rad_s(d.velocity_units);
  v.position_units = d.position_units;
  v.position_rad = cfg_.drive.scaling.position_rad(d.position_units);
  v.commanded_rad_s = d.commanded_rad_s;
  v.target_units = d.target_units;
  v.fault = (d.sm.statusword() & cia402::kSwFault) != 0;
  v.warning = (d.sm.statusword() & cia402::kSwWarning) != 0;
  v.configured = d.configured;
  v.alive = n.alive && (phase_ != MasterPhase::kRunning || d.tpdo_fresh);
  v.last_emcy = &n.last_emcy;
  v.failure = &d.last_failure;
  return v;
}

}  // namespace marca::hal::canopen
