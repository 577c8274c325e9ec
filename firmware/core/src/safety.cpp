// SafetyMonitor: stop causes, the latch and its reset.
#include "marca/controller/safety.hpp"

#include <cmath>
#include <cstdio>

namespace marca::controller {

namespace {
constexpr std::int64_t kNsPerMs = 1'000'000;
constexpr std::size_t idx(hal::Device d) { return static_cast<std::size_t>(d); }
}  // namespace

const char* stop_cause_name(std::uint32_t c) noexcept {
  switch (c) {
    case kStopDrivesUntrusted: return "drives not trusted";
    case kStopLaserStale: return "laser stale";
    case kStopBmsCritical: return "battery critical";
    case kStopJoystickDead: return "joystick dead";
    case kStopSupervision: return "supervision expired";
    case kStopHalError: return "HAL error";
    case kStopButton: return "stop button";
    case kStopExternal: return "stop requested";
    case kStopLaserStuck: return "laser stuck";
    case kStopSentry: return "Sentry";
    default: return "?";
  }
}

void SafetyMonitor::start(std::int64_t now_ns) noexcept {
  start_ns_ = now_ns;
  last_joystick_ns_ = now_ns;
  latched_ = 0;
  active_ = 0;
  hold_ = true;
  reset_requested_ = false;
  stop_requested_ = false;
  last_confirm_ = false;
  trust_grace_steps_ = 0;
  have_scan_ = false;
  identical_scans_ = 0;
  std::snprintf(reason_.data(), reason_.size(), "ok");
}

// FNV-1a over the ranges' bit patterns: identical scans give identical
// signatures; one changed beam changes it. Bounded by LaserScan::kMaxBeams.
void SafetyMonitor::watch_laser(const hal::SensorSnapshot& s) noexcept {
  const hal::LaserScan& scan = s.laser;
  if (scan.stamp_ns == 0 || (have_scan_ && scan.seq == last_scan_seq_)) return;  // no new scan
  std::uint64_t h = 0xcbf29ce484222325ull;
  const std::size_t n = scan.beam_count < scan.ranges_m.size() ? scan.beam_count : scan.ranges_m.size();
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t bits = 0;
    static_assert(sizeof(bits) == sizeof(float));
    __builtin_memcpy(&bits, &scan.ranges_m[i], sizeof bits);
    h = (h ^ bits) * 0x100000001b3ull;
  }
  bool moving = false;
  for (const hal::WheelState& w : s.wheels) {
    if (std::fabs(w.velocity_rad_s) > cfg_.laser_stuck_min_wheel_rad_s) moving = true;
  }
  if (have_scan_ && h == last_scan_signature_ && moving) {
    ++identical_scans_;
  } else if (!have_scan_ || h != last_scan_signature_) {
    identical_scans_ = 0;  // a parked chair may see the same scan; it proves nothing either way
  }
  have_scan_ = true;
  last_scan_seq_ = scan.seq;
  last_scan_signature_ = h;
}

void SafetyMonitor::describe(std::uint32_t cause, std::int64_t now_ns) noexcept {
  const hal::SensorSnapshot* s = last_;
  switch (cause) {
    case kStopLaserStale: {
      const std::int64_t since = s != nullptr && s->laser.stamp_ns > start_ns_ ? s->laser.stamp_ns : start_ns_;
      std::snprintf(reason_.data(), reason_.size(), "laser stale: no scan for %lld ms (limit %u ms)",
                    static_cast<long long>((now_ns - since) / kNsPerMs),
                    static_cast<unsigned>(cfg_.laser_stale_ms));
      return;
    }
    case kStopBmsCritical:
      std::snprintf(reason_.data(), reason_.size(), "battery critical: alarms 0x%02X",
                    s != nullptr ? static_cast<unsigned>(s->battery.alarms) : 0u);
      return;
    case kStopJoystickDead:
      std::snprintf(reason_.data(), reason_.size(), "joystick dead: no data for %lld ms (limit %u ms)",
                    static_cast<long long>((now_ns - last_joystick_ns_) / kNsPerMs),
                    static_cast<unsigned>(cfg_.joystick_stale_ms));
      return;
    case kStopLaserStuck:
      std::snprintf(reason_.data(), reason_.size(),
                    "laser stuck: %u consecutive identical scans while moving (limit %u)",
                    static_cast<unsigned>(identical_scans_), static_cast<unsigned>(cfg_.laser_stuck_scans));
      return;
    default:
      std::snprintf(reason_.data(), reason_.size(), "%s", stop_cause_name(cause));
      return;
  }
}

void SafetyMonitor::latch_now(std::uint32_t cause, const char* why) noexcept {
  if ((latched_ & cause) != 0) return;
  if (latched_ == 0) {
    ++counters_.stops;
    std::snprintf(reason_.data(), reason_.size(), "%s", why != nullptr ? why : stop_cause_name(cause));
  }
  for (std::uint32_t bit = 0; bit < kStopCauseCount; ++bit) {
    if ((cause & (1u << bit)) != 0) ++counters_.by_cause[bit];
  }
  latched_ |= cause;
}

void SafetyMonitor::step(const SafetyInputs& in) noexcept {
  const hal::SensorSnapshot& s = *in.snapshot;
  last_ = in.snapshot;
  const std::int64_t now = in.now_ns;
  std::uint32_t c = 0;
  if (!s.drives_trusted) c |= kStopDrivesUntrusted;
  if (in.read_status == hal::HalStatus::kError) c |= kStopHalError;
  if (in.supervision_expired) c |= kStopSupervision;
  if (cfg_.require_laser && judge_laser_) {
    const std::int64_t since = s.laser.stamp_ns > start_ns_ ? s.laser.stamp_ns : start_ns_;
    if (now - since > static_cast<std::int64_t>(cfg_.laser_stale_ms) * kNsPerMs) c |= kStopLaserStale;
    watch_laser(s);
    if (cfg_.laser_stuck_scans > 0 && identical_scans_ + 1 >= cfg_.laser_stuck_scans) c |= kStopLaserStuck;
  }
  if ((s.battery.alarms & cfg_.bms_critical_mask) != 0) c |= kStopBmsCritical;
  const bool joystick_alive = s.alive[idx(hal::Device::kJoystick)];
  if (joystick_alive) last_joystick_ns_ = now;
  if (cfg_.require_joystick &&
      now - last_joystick_ns_ > static_cast<std::int64_t>(cfg_.joystick_stale_ms) * kNsPerMs) {
    c |= kStopJoystickDead;
  }
  if (joystick_alive && (s.joystick.buttons & hal::kButtonStop) != 0) c |= kStopButton;
  if (stop_requested_) {
    stop_requested_ = false;
    c |= kStopExternal;
  }
  if (trust_grace_steps_ > 0) {
    --trust_grace_steps_;
    c &= ~kStopDrivesUntrusted;
  }

  // Reset: by request, or by the person with a Confirm press (rising edge) while
  // holding the joystick centred. Accepted only when nothing would stop us again.
  const bool confirm = joystick_alive && (s.joystick.buttons & hal::kButtonConfirm) != 0;
  const bool confirm_edge = confirm && !last_confirm_;
  last_confirm_ = confirm;
  if ((reset_requested_ || confirm_edge) && latched_ != 0) {
    const bool centred = !joystick_alive || (std::fabs(s.joystick.x) <= cfg_.reset_centre_tolerance &&
                                             std::fabs(s.joystick.y) <= cfg_.reset_centre_tolerance);
    // A trust loss is latched in the HAL too: it is cleared by the enable edge that
    // follows this reset (refused there if a cause remains, and we latch again).
    if ((c & ~kStopDrivesUntrusted) == 0 && centred) {
      latched_ = 0;
      c &= ~kStopDrivesUntrusted;
      trust_grace_steps_ = kTrustGraceSteps;
      ++counters_.resets;
      std::snprintf(reason_.data(), reason_.size(), "ok (reset)");
    } else {
      ++counters_.resets_refused;
    }
  }
  reset_requested_ = false;
  active_ = c;

  const std::uint32_t fresh = c & ~latched_;
  if (fresh != 0) {
    if (latched_ == 0) {
      ++counters_.stops;
      for (std::uint32_t bit = 0; bit < kStopCauseCount; ++bit) {
        if ((fresh & (1u << bit)) != 0) {
          describe(1u << bit, now);  // the first cause is the one worth reading
          break;
        }
      }
    }
    for (std::uint32_t bit = 0; bit < kStopCauseCount; ++bit) {
      if ((fresh & (1u << bit)) != 0) ++counters_.by_cause[bit];
    }
    latched_ |= fresh;
  }
  hold_ = cfg_.require_deadman && !(joystick_alive && s.joystick.deadman);
}

}  // namespace marca::controller
