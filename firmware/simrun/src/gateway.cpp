// CanGateway and BusStats: the VirtualBus <-> CAN interface gateway of
// `marca chair`, and what it counts (gateway.hpp).
#include "marca/simrun/gateway.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

namespace marca::simrun {

namespace {
constexpr std::int64_t kSecondNs = 1'000'000'000;

std::string hex_id(std::uint32_t id) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%03X", static_cast<unsigned>(id));
  return b;
}

double per_s(std::uint64_t n, double s) {
  return s > 0.0 ? static_cast<double>(n) / s : 0.0;
}

// JSON numbers at a fixed precision (3 decimals: milliseconds for times).
double round3(double v) {
  return std::isfinite(v) ? std::round(v * 1e3) / 1e3 : 0.0;
}
}  // namespace

const char* to_string(CanService s) noexcept {
  switch (s) {
    case CanService::kNmt:
      return "NMT";
    case CanService::kSync:
      return "SYNC";
    case CanService::kEmcy:
      return "EMCY";
    case CanService::kTime:
      return "TIME";
    case CanService::kTpdo1:
      return "TPDO1";
    case CanService::kTpdo2:
      return "TPDO2";
    case CanService::kTpdo3:
      return "TPDO3";
    case CanService::kTpdo4:
      return "TPDO4";
    case CanService::kRpdo1:
      return "RPDO1";
    case CanService::kRpdo2:
      return "RPDO2";
    case CanService::kRpdo3:
      return "RPDO3";
    case CanService::kRpdo4:
      return "RPDO4";
    case CanService::kSdoTx:
      return "SDO tx";
    case CanService::kSdoRx:
      return "SDO rx";
    case CanService::kHeartbeat:
      return "heartbeat";
    case CanService::kHuman:
      return "human channel";
    case CanService::kOther:
      return "other";
  }
  return "?";
}

CanService classify(const hal::CanFrame& f, std::uint8_t human_node) noexcept {
  if (f.is_extended() || f.is_error() || f.id > 0x7FFu) return CanService::kOther;
  const std::uint32_t id = f.id;
  if (id == 0x000u) return CanService::kNmt;
  if (id == 0x080u) return CanService::kSync;
  if (id > 0x080u && id <= 0x0FFu) return CanService::kEmcy;
  if (id == 0x100u) return CanService::kTime;
  if (human_node != 0 &&
      (id == 0x200u + human_node || id == 0x280u + human_node || id == 0x380u + human_node)) {
    return CanService::kHuman;
  }
  const std::uint32_t node = id & 0x7Fu;
  if (node == 0) return CanService::kOther;
  switch (id & 0x780u) {
    case 0x180u:
      return CanService::kTpdo1;
    case 0x200u:
      return CanService::kRpdo1;
    case 0x280u:
      return CanService::kTpdo2;
    case 0x300u:
      return CanService::kRpdo2;
    case 0x380u:
      return CanService::kTpdo3;
    case 0x400u:
      return CanService::kRpdo3;
    case 0x480u:
      return CanService::kTpdo4;
    case 0x500u:
      return CanService::kRpdo4;
    case 0x580u:
      return CanService::kSdoTx;
    case 0x600u:
      return CanService::kSdoRx;
    case 0x700u:
      return CanService::kHeartbeat;
    default:
      return CanService::kOther;
  }
}

// ---------------------------------------------------------------------------
// BusStats

void BusStats::count(const hal::CanFrame& f, Direction d, std::int64_t now_ns) noexcept {
  const auto di = static_cast<std::size_t>(d);
  ++frames_[di];
  ++services_[static_cast<std::size_t>(classify(f))][di];
  if (f.is_extended() || f.id >= kStandardIds) {
    ++extended_;
  } else {
    ++by_id_[f.id];
  }
  ++window_frames_;
  if (d == Direction::kToChair && !f.is_extended() && !f.is_rtr() && f.id == heartbeat_id_) {
    ++heartbeats_;
    if (first_hb_ns_ < 0) first_hb_ns_ = now_ns;
    last_hb_ns_ = now_ns;
    lost_ = false;
  }
}

void BusStats::tick(std::int64_t now_ns) noexcept {
  if (heartbeats_ > 0 && !lost_ && now_ns - last_hb_ns_ > heartbeat_timeout_ns_) {
    lost_ = true;
    lost_since_ns_ = now_ns;
    ++losses_;
  }
  if (window_start_ns_ < 0) window_start_ns_ = now_ns;
  if (now_ns - window_start_ns_ >= kSecondNs) {
    last_second_ = window_frames_;
    if (window_frames_ > peak_per_s_) peak_per_s_ = window_frames_;
    window_frames_ = 0;
    window_start_ns_ = now_ns;
  }
}

// ---------------------------------------------------------------------------
// CanGateway

std::size_t CanGateway::pump(std::int64_t now_ns, FrameRecorder* rec, BusStats* stats) noexcept {
  std::size_t moved = 0;
  // Interface -> the devices' bus, in order; a frame the node refuses waits.
  std::size_t n = 0;
  for (; n < cfg_.max_frames_per_step; ++n) {
    hal::CanFrame f{};
    if (have_to_chair_) {
      f = held_to_chair_;
    } else {
      const hal::RecvResult r = iface_.receive(f);
      if (r == hal::RecvResult::kEmpty) break;
      if (r == hal::RecvResult::kError) {
        ++counters_.rx_errors;
        continue;
      }
      if (f.is_error()) continue;  // the interface's own status, not traffic
      f.timestamp_ns = 0;
    }
    const hal::SendResult s = node_.send(f);
    if (s == hal::SendResult::kQueueFull) {
      held_to_chair_ = f;
      have_to_chair_ = true;
      ++counters_.node_full;
      break;
    }
    have_to_chair_ = false;
    if (s == hal::SendResult::kOk) {
      ++counters_.to_chair;
      ++moved;
      if (rec != nullptr) rec->record(f, now_ns);
      if (stats != nullptr) stats->count(f, Direction::kToChair, now_ns);
    } else {
      ++counters_.dropped_to_chair;
    }
  }
  if (n == cfg_.max_frames_per_step) ++counters_.budget_hits;
  // The devices' bus -> interface, in order; a full interface TX queue is
  // retried at the next pumps, then the frame is dropped.
  for (n = 0; n < cfg_.max_frames_per_step; ++n) {
    hal::CanFrame f{};
    if (have_from_chair_) {
      f = held_from_chair_;
    } else {
      if (node_.receive(f) != hal::RecvResult::kFrame) break;
      if (f.is_error()) continue;
      if (f.is_fd() && !iface_.fd_enabled()) {
        ++counters_.fd_dropped;
        continue;
      }
      f.timestamp_ns = 0;
      tries_ = 0;
    }
    const hal::SendResult s = iface_.send(f);
    if (s == hal::SendResult::kQueueFull) {
      ++counters_.interface_full;
      if (++tries_ > cfg_.tx_retries) {
        have_from_chair_ = false;
        ++counters_.dropped_from_chair;
        continue;
      }
      held_from_chair_ = f;
      have_from_chair_ = true;
      break;
    }
    have_from_chair_ = false;
    if (s == hal::SendResult::kOk) {
      ++counters_.from_chair;
      ++moved;
      if (rec != nullptr) rec->record(f, now_ns);
      if (stats != nullptr) stats->count(f, Direction::kFromChair, now_ns);
    } else {
      ++counters_.dropped_from_chair;
    }
  }
  if (n == cfg_.max_frames_per_step) ++counters_.budget_hits;
  if (stats != nullptr) stats->tick(now_ns);
  return moved;
}

// ---------------------------------------------------------------------------
// Reports

std::string format_bus_json(const BusReport& r, const BusStats& s) {
  nlohmann::ordered_json j;
  j["interface"] = r.interface;
  j["fd"] = r.fd;
  j["mtu"] = r.mtu;
  j["duration_s"] = round3(r.duration_s);
  j["mission_start_s"] = r.mission_start_s >= 0.0
                             ? nlohmann::ordered_json(round3(r.mission_start_s))
                             : nlohmann::ordered_json();
  j["frames"] = s.frames();
  j["frames_to_chair"] = s.frames(Direction::kToChair);
  j["frames_from_chair"] = s.frames(Direction::kFromChair);
  j["frames_per_s"] = std::round(per_s(s.frames(), r.duration_s) * 10.0) / 10.0;
  j["peak_frames_per_s"] = s.peak_frames_per_s();
  auto services = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < kCanServiceCount; ++i) {
    const auto c = static_cast<CanService>(i);
    services[to_string(c)] = {{"to_chair", s.service(c, Direction::kToChair)},
                              {"from_chair", s.service(c, Direction::kFromChair)}};
  }
  j["services"] = services;
  auto ids = nlohmann::ordered_json::object();
  for (std::uint32_t id = 0; id < BusStats::kStandardIds; ++id) {
    if (s.by_id(id) > 0) ids[hex_id(id)] = s.by_id(id);
  }
  j["cob_ids"] = ids;
  j["extended_frames"] = s.extended();
  j["error_frames"] = r.interface_counters.error_frames;
  const GatewayCounters& g = r.gateway;
  j["dropped"] = {{"total", g.dropped() + r.node_overflow},
                  {"to_chair", g.dropped_to_chair},
                  {"from_chair", g.dropped_from_chair},
                  {"fd_on_classic", g.fd_dropped},
                  {"gateway_node_overflow", r.node_overflow}};
  j["gateway"] = {{"interface_full", g.interface_full},
                  {"node_full", g.node_full},
                  {"rx_errors", g.rx_errors},
                  {"budget_hits", g.budget_hits}};
  const hal::CanCounters& c = r.interface_counters;
  j["interface_counters"] = {{"tx", c.tx},
                             {"rx", c.rx},
                             {"tx_full", c.tx_full},
                             {"tx_errors", c.tx_errors},
                             {"rx_errors", c.rx_errors},
                             {"rx_overflow", c.rx_overflow},
                             {"bus_off_events", c.bus_off_events}};
  auto t = [](std::int64_t ns) {
    return ns >= 0 ? nlohmann::ordered_json(round3(static_cast<double>(ns) * 1e-9))
                   : nlohmann::ordered_json();
  };
  j["controller_heartbeat"] = {{"cob_id", hex_id(s.heartbeat_id())},
                               {"timeout_ms", static_cast<double>(s.heartbeat_timeout_ns()) * 1e-6},
                               {"seen", s.heartbeats()},
                               {"first_s", t(s.first_heartbeat_ns())},
                               {"last_s", t(s.last_heartbeat_ns())},
                               {"losses", s.heartbeat_losses()},
                               {"lost_at_end", s.heartbeat_lost()}};
  j["timing"] = {
      {"late_steps", r.late_steps}, {"max_late_ms", round3(r.max_late_ms)}, {"slips", r.slips}};
  return j.dump(2) + "\n";
}

std::string format_bus_text(const BusReport& r, const BusStats& s) {
  std::string out;
  char b[256];
  std::snprintf(b, sizeof b,
                "bus %s (%s, MTU %d): %llu frames in %.1f s (%.0f frames/s, peak %llu/s); %llu to "
                "the chair, %llu from it\n",
                r.interface.c_str(), r.fd ? "CAN FD" : "classic CAN", r.mtu,
                static_cast<unsigned long long>(s.frames()), r.duration_s,
                per_s(s.frames(), r.duration_s),
                static_cast<unsigned long long>(s.peak_frames_per_s()),
                static_cast<unsigned long long>(s.frames(Direction::kToChair)),
                static_cast<unsigned long long>(s.frames(Direction::kFromChair)));
  out += b;
  out += "  by service (to chair / from chair):";
  int on_line = 0;
  for (std::size_t i = 0; i < kCanServiceCount; ++i) {
    const auto c = static_cast<CanService>(i);
    const std::uint64_t a = s.service(c, Direction::kToChair);
    const std::uint64_t d = s.service(c, Direction::kFromChair);
    if (a + d == 0) continue;
    if (on_line % 4 == 0) out += "\n   ";
    std::snprintf(b, sizeof b, " %s %llu/%llu", to_string(c), static_cast<unsigned long long>(a),
                  static_cast<unsigned long long>(d));
    out += b;
    ++on_line;
  }
  out += "\n  by COB-ID:";
  on_line = 0;
  for (std::uint32_t id = 0; id < BusStats::kStandardIds; ++id) {
    if (s.by_id(id) == 0) continue;
    if (on_line % 8 == 0) out += "\n   ";
    std::snprintf(b, sizeof b, " 0x%03X %llu", static_cast<unsigned>(id),
                  static_cast<unsigned long long>(s.by_id(id)));
    out += b;
    ++on_line;
  }
  if (s.extended() > 0) {
    std::snprintf(b, sizeof b, " extended %llu", static_cast<unsigned long long>(s.extended()));
    out += b;
  }
  const GatewayCounters& g = r.gateway;
  std::snprintf(b, sizeof b,
                "\n  error frames %llu, dropped %llu (to chair %llu, from chair %llu, FD on "
                "classic %llu, node overflow %llu)\n",
                static_cast<unsigned long long>(r.interface_counters.error_frames),
                static_cast<unsigned long long>(g.dropped() + r.node_overflow),
                static_cast<unsigned long long>(g.dropped_to_chair),
                static_cast<unsigned long long>(g.dropped_from_chair),
                static_cast<unsigned long long>(g.fd_dropped),
                static_cast<unsigned long long>(r.node_overflow));
  out += b;
  if (s.heartbeat_seen()) {
    std::snprintf(b, sizeof b,
                  "  controller heartbeat 0x%03X: seen %llu times (first %.3f s, last %.3f s), "
                  "lost %llu times%s\n",
                  static_cast<unsigned>(s.heartbeat_id()),
                  static_cast<unsigned long long>(s.heartbeats()),
                  static_cast<double>(s.first_heartbeat_ns()) * 1e-9,
                  static_cast<double>(s.last_heartbeat_ns()) * 1e-9,
                  static_cast<unsigned long long>(s.heartbeat_losses()),
                  s.heartbeat_lost() ? ", lost at the end" : "");
  } else {
    std::snprintf(b, sizeof b, "  controller heartbeat 0x%03X: never seen\n",
                  static_cast<unsigned>(s.heartbeat_id()));
  }
  out += b;
  if (r.late_steps > 0 || r.slips > 0) {
    std::snprintf(b, sizeof b, "  real time: %llu steps woke late (max %.1f ms), %llu slips\n",
                  static_cast<unsigned long long>(r.late_steps), r.max_late_ms,
                  static_cast<unsigned long long>(r.slips));
    out += b;
  }
  return out;
}

}  // namespace marca::simrun
