// Sentry core: stopping-distance geometry, laser/drive/battery health, the
// voluntary speed caps and the inhibition of the obstacle-stop reflex.
#include "marca/agents/sentry/sentry.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

namespace marca::agents::sentry {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Below these the motion counts as straight / as turning on the spot.
constexpr double kStraightOmega = 1e-3;
constexpr double kStillSpeed = 1e-3;
// The rear-swing check's sampling: outline and arc in steps of at most this
// (half a map cell), at most this many pieces per edge and per turn.
constexpr double kRearSwingStepM = 0.025;
constexpr int kRearSwingMaxPieces = 48;

constexpr std::array<Reflex, kReflexCount> kAllReflexes{
    kReflexObstacle, kReflexCollision, kReflexLaserStale, kReflexLaserStuck,
    kReflexDriveFault, kReflexBattery, kReflexPersonStop};

std::size_t reflex_index(Reflex r) noexcept {
  for (std::size_t k = 0; k < kReflexCount; ++k) {
    if (kAllReflexes[k] == r) return k;
  }
  return 0;
}

bool usable_range(const SentryConfig& c, const hal::LaserScan& scan, float r) noexcept {
  return std::isfinite(r) && static_cast<double>(r) >= c.min_range_m && r < scan.range_max_m;
}

}  // namespace

std::string_view alert_name(Reflex r) noexcept {
  switch (r) {
    case kReflexNone: return "none";
    case kReflexObstacle: return "obstacle";
    case kReflexCollision: return "collision";
    case kReflexLaserStale: return "laser-stale";
    case kReflexLaserStuck: return "laser-stuck";
    case kReflexDriveFault: return "device-fault";
    case kReflexBattery: return "battery-critical";
    case kReflexPersonStop: return "person-stop";
  }
  return "unknown";
}

std::string_view to_string(Voluntary v) noexcept {
  switch (v) {
    case Voluntary::kNone: return "none";
    case Voluntary::kObstacle: return "obstacle";
    case Voluntary::kDoor: return "door";
    case Voluntary::kInhibited: return "inhibited";
  }
  return "?";
}

std::string_view to_string(InhibitEvent e) noexcept {
  switch (e) {
    case InhibitEvent::kGranted: return "granted";
    case InhibitEvent::kRefused: return "refused";
    case InhibitEvent::kExpired: return "expired";
    case InhibitEvent::kCancelled: return "cancelled";
    case InhibitEvent::kRevoked: return "revoked";
  }
  return "?";
}

double stopping_distance_m(const SentryConfig& c, double speed_mps) noexcept {
  const double v = std::fabs(speed_mps);
  return v * v / (2.0 * c.brake_decel_mps2) + v * c.reaction_s + c.stop_margin_m;
}

bool rear_swing_blocked(const SentryConfig& c, const Pose& pose, const Twist& cmd) noexcept {
  if (c.map == nullptr || !c.map->valid()) return false;
  const double omega = cmd.omega_rad_s;
  if (std::fabs(omega) < kStraightOmega) return false;
  const Footprint& f = c.footprint;
  const double hw = f.half_width_m + c.rear_swing_margin_m;
  const double rear = f.rear_m + c.rear_swing_margin_m;
  // The rear half's outline (the rear edge and both sides back from the
  // axle), sampled every kRearSwingStepM or closer, and the turn in steps that
  // move its farthest point no more than that: a wall's corner cannot slip
  // between two samples (half a 0.05 m cell). Both counts are capped, so the
  // check is bounded whatever the configuration.
  const auto pieces = [](double length) noexcept {
    const double n = std::ceil(length / kRearSwingStepM);
    return static_cast<int>(std::clamp(n, 1.0, static_cast<double>(kRearSwingMaxPieces)));
  };
  const int n_side = pieces(rear);
  const int n_back = pieces(2.0 * hw);
  // Rotation about the instantaneous centre (0, v / omega), up to the horizon.
  const double icr_y = cmd.v_mps / omega;
  const double turn = omega * c.rear_swing_horizon_s;
  const double reach = std::hypot(rear, std::fabs(icr_y) + hw);
  const int steps = pieces(std::fabs(turn) * reach);
  const double ct = std::cos(pose.theta_rad);
  const double st = std::sin(pose.theta_rad);
  const auto hits = [&](double px0, double py0, double ca, double sa) noexcept {
    // Chair frame after turning by a about the ICR, then the world frame.
    const double py = py0 - icr_y;
    const double qx = ca * px0 - sa * py;
    const double qy = sa * px0 + ca * py + icr_y;
    const double wx = pose.x_m + ct * qx - st * qy;
    const double wy = pose.y_m + st * qx + ct * qy;
    std::uint32_t col = 0;
    std::uint32_t row = 0;
    return c.map->to_cell(wx, wy, col, row) && c.map->occupied(col, row);
  };
  for (int k = 1; k <= steps; ++k) {
    const double a = turn * static_cast<double>(k) / static_cast<double>(steps);
    const double ca = std::cos(a);
    const double sa = std::sin(a);
    for (int i = 0; i <= n_side; ++i) {
      const double x = -rear * static_cast<double>(i) / static_cast<double>(n_side);
      if (hits(x, hw, ca, sa) || hits(x, -hw, ca, sa)) return true;
    }
    for (int i = 1; i < n_back; ++i) {
      const double y = -hw + 2.0 * hw * static_cast<double>(i) / static_cast<double>(n_back);
      if (hits(-rear, y, ca, sa)) return true;
    }
  }
  return false;
}

namespace {

// The point (x, y) of the chair frame is inside the footprint grown by `m`.
bool inside_footprint(const Footprint& f, double m, double x, double y) noexcept {
  return x >= -(f.rear_m + m) && x <= f.front_m + m && std::fabs(y) <= f.half_width_m + m;
}

// World point into the chair frame at `pose`.
void to_chair(const Pose& pose, double wx, double wy, double& x, double& y) noexcept {
  const double dx = wx - pose.x_m;
  const double dy = wy - pose.y_m;
  const double ct = std::cos(pose.theta_rad);
  const double st = std::sin(pose.theta_rad);
  x = ct * dx + st * dy;
  y = -st * dx + ct * dy;
}

}  // namespace

bool in_laser_view(const SentryConfig& c, const hal::LaserScan& scan, const Pose& pose, double x_m,
                   double y_m) noexcept {
  const std::size_t n = std::min<std::size_t>(scan.beam_count, hal::LaserScan::kMaxBeams);
  if (n == 0 || !(scan.angle_increment_rad > 0.0f)) return false;
  // Into the laser's frame (on the centre line, laser_x_m ahead of the axle).
  double cx = 0.0;
  double ly = 0.0;
  to_chair(pose, x_m, y_m, cx, ly);
  const double lx = cx - c.footprint.laser_x_m;
  const double range = std::hypot(lx, ly);
  if (!(range < static_cast<double>(scan.range_max_m))) return false;
  const double k = (std::atan2(ly, lx) - static_cast<double>(scan.angle_min_rad)) /
                   static_cast<double>(scan.angle_increment_rad);
  if (!(k >= -0.5) || !(k <= static_cast<double>(n) - 0.5)) return false;
  const auto beam = std::min(n - 1U, static_cast<std::size_t>(std::lround(std::max(0.0, k))));
  const float r = scan.ranges_m[beam];
  // A return well short of the point hides it: the beam did not reach it.
  if (std::isfinite(r) && static_cast<double>(r) >= c.min_range_m && r < scan.range_max_m &&
      static_cast<double>(r) < range - 0.10) {
    return false;
  }
  return true;
}


void ObstacleMemory::update(const SentryConfig& c, const hal::LaserScan& scan, const Pose& pose,
                            std::int64_t now_ns) noexcept {
  if (!c.remember_returns) {
    clear();
    return;
  }
  const auto max_age_ns = static_cast<std::int64_t>(c.memory_s * 1e9);
  // 1. What is remembered leaves when it is back in view (the scan governs
  //    it again), too far, too old, or inside the footprint.
  std::size_t kept = 0;
  for (std::size_t i = 0; i < count_; ++i) {
    const RememberedReturn& p = points_[i];
    double x = 0.0;
    double y = 0.0;
    to_chair(pose, p.x_m, p.y_m, x, y);
    const bool gone = now_ns - p.seen_ns > max_age_ns || std::hypot(x, y) > c.memory_radius_m ||
                      inside_footprint(c.footprint, 0.0, x, y) ||
                      in_laser_view(c, scan, pose, p.x_m, p.y_m);
    if (!gone) points_[kept++] = p;
  }
  count_ = kept;
  // 2. The previous scan's edge returns that have left the view join it
  //    (when full, the oldest go: the array is kept oldest first).
  for (std::size_t i = 0; i < edge_count_; ++i) {
    const RememberedReturn& p = edge_[i];
    double x = 0.0;
    double y = 0.0;
    to_chair(pose, p.x_m, p.y_m, x, y);
    if (std::hypot(x, y) > c.memory_radius_m || inside_footprint(c.footprint, 0.0, x, y) ||
        in_laser_view(c, scan, pose, p.x_m, p.y_m)) {
      continue;
    }
    if (count_ == kMemoryPoints) {
      for (std::size_t k = 1; k < kMemoryPoints; ++k) points_[k - 1] = points_[k];
      --count_;
      ++overwritten_;
    }
    points_[count_++] = p;
  }
  // 3. This scan's returns near the edges of the view, for the next update.
  edge_count_ = 0;
  const std::size_t n = std::min<std::size_t>(scan.beam_count, hal::LaserScan::kMaxBeams);
  const double ct = std::cos(pose.theta_rad);
  const double st = std::sin(pose.theta_rad);
  for (std::size_t b = 0; b < n && edge_count_ < kMemoryPoints; ++b) {
    const float r = scan.ranges_m[b];
    if (!usable_range(c, scan, r)) continue;
    const double a = static_cast<double>(scan.angle_min_rad) +
                     static_cast<double>(scan.angle_increment_rad) * static_cast<double>(b);
    if (std::fabs(a) < c.memory_edge_rad) continue;
    const double x = c.footprint.laser_x_m + static_cast<double>(r) * std::cos(a);
    const double y = static_cast<double>(r) * std::sin(a);
    if (std::hypot(x, y) > c.memory_radius_m) continue;
    edge_[edge_count_++] = RememberedReturn{pose.x_m + ct * x - st * y, pose.y_m + st * x + ct * y, now_ns};
  }
}

bool memory_swing_blocked(const SentryConfig& c, const ObstacleMemory& m, const Pose& pose,
                          const Twist& cmd) noexcept {
  if (m.size() == 0) return false;
  const bool straight = std::fabs(cmd.omega_rad_s) < kStraightOmega;
  if (straight && cmd.v_mps >= -kStillSpeed) return false;  // ahead is the laser's
  constexpr int kSteps = 6;
  const double horizon = c.rear_swing_horizon_s;
  const double icr_y = straight ? 0.0 : cmd.v_mps / cmd.omega_rad_s;
  const double margin = c.contact_margin_m;
  for (std::size_t i = 0; i < m.size(); ++i) {
    double px = 0.0;
    double py = 0.0;
    to_chair(pose, m.at(i).x_m, m.at(i).y_m, px, py);
    for (int k = 1; k <= kSteps; ++k) {
      const double t = horizon * static_cast<double>(k) / kSteps;
      // The point in the chair's frame after it moved for t: the inverse motion.
      double qx = 0.0;
      double qy = 0.0;
      if (straight) {
        qx = px - cmd.v_mps * t;
        qy = py;
      } else {
        const double a = -cmd.omega_rad_s * t;
        const double ca = std::cos(a);
        const double sa = std::sin(a);
        const double ry = py - icr_y;
        qx = ca * px - sa * ry;
        qy = sa * px + ca * ry + icr_y;
      }
      if (inside_footprint(c.footprint, margin, qx, qy)) return true;
    }
  }
  return false;
}

SweepResult sweep(const SentryConfig& c, const hal::LaserScan& scan, const Twist& cmd) noexcept {
  SweepResult out;
  const Footprint& f = c.footprint;
  const double hw = f.half_width_m + c.side_margin_m;
  const bool reverse = cmd.v_mps < 0.0;
  // Reversing is driving forward in the frame mirrored about the axle (x -> -x),
  // which also mirrors the rotation sense: omega -> -omega, R = v/omega unchanged.
  const double v = std::fabs(cmd.v_mps);
  const double omega = reverse ? -cmd.omega_rad_s : cmd.omega_rad_s;
  const double lead = reverse ? f.rear_m : f.front_m;
  const bool straight = std::fabs(omega) < kStraightOmega;
  const bool moving = v > kStillSpeed || !straight;

  // Curved motion: the fastest body point is the one farthest from the ICR;
  // contact and stopping distance are both measured along its arc (same turn angle).
  const double tail = reverse ? f.front_m : f.rear_m;
  const double r_abs = straight ? 0.0 : v / std::fabs(omega);
  const bool left = omega > 0.0;
  const double r_ref = straight ? 0.0 : std::hypot(std::max(lead, tail), r_abs + hw);
  const double ref_speed = straight ? v : std::fabs(omega) * r_ref;
  out.stop_dist_m = stopping_distance_m(c, ref_speed);
  const double r_in = std::max(0.0, r_abs - hw);  // nearest body point to the ICR
  // The body relative to the ICR (left-turn frame): x in [-tail, lead], y in [ylo, yhi].
  const double ylo = -r_abs - hw;
  const double yhi = -r_abs + hw;

  const std::size_t n = std::min<std::size_t>(scan.beam_count, hal::LaserScan::kMaxBeams);
  for (std::size_t i = 0; i < n; ++i) {
    const float r = scan.ranges_m[i];
    if (!usable_range(c, scan, r)) continue;
    const double a = static_cast<double>(scan.angle_min_rad) +
                     static_cast<double>(i) * static_cast<double>(scan.angle_increment_rad);
    double px = f.laser_x_m + static_cast<double>(r) * std::cos(a);
    double py = static_cast<double>(r) * std::sin(a);
    const double cm = c.contact_margin_m;
    if (px >= -f.rear_m - cm && px <= f.front_m + cm && std::fabs(py) <= f.half_width_m + cm) {
      out.collision = true;
      out.contact_m = 0.0;
      continue;
    }
    if (!moving) continue;
    if (reverse) px = -px;
    if (straight) {
      if (std::fabs(py) <= hw && px >= lead) out.contact_m = std::min(out.contact_m, px - lead);
      continue;
    }
    if (!left) py = -py;  // work in the left-turn case: ICR at (0, +r_abs)
    const double yr = py - r_abs;
    const double rho = std::hypot(px, yr);
    if (rho < r_in || rho > r_ref || rho < 1e-9) continue;
    if (px >= -tail && px <= lead && yr >= ylo && yr <= yhi) continue;  // beside, within the side margin
    // Angles on the circle of radius rho around the ICR: theta with
    // (x, y) = rho (sin theta, -cos theta), 0 = toward the axle, CCW.
    // Turning CCW, the return moves to smaller theta in the chair's frame; the
    // turn until contact is the angle to the first crossing of the body's
    // boundary met going that way.
    double delta = std::atan2(px, -yr);
    if (delta < 0.0) delta += kTwoPi;
    double turn = kTwoPi;
    auto consider = [&](double theta) noexcept {
      const double x = rho * std::sin(theta);
      const double y = -rho * std::cos(theta);
      constexpr double kEps = 1e-9;
      if (x < -tail - kEps || x > lead + kEps || y < ylo - kEps || y > yhi + kEps) return;
      double d = delta - theta;
      for (int k = 0; k < 3 && d < 0.0; ++k) d += kTwoPi;
      for (int k = 0; k < 3 && d >= kTwoPi; ++k) d -= kTwoPi;
      turn = std::min(turn, d);
    };
    for (const double xe : {lead, -tail}) {  // front and rear edges: sin theta = x / rho
      if (std::fabs(xe) > rho) continue;
      const double t = std::asin(xe / rho);
      consider(t);
      consider(std::numbers::pi - t);
    }
    for (const double ye : {ylo, yhi}) {  // the sides: cos theta = -y / rho
      if (std::fabs(ye) > rho) continue;
      const double t = std::acos(-ye / rho);
      consider(t);
      consider(-t);
    }
    if (turn > std::numbers::pi) continue;  // half-turn horizon
    out.contact_m = std::min(out.contact_m, r_ref * turn);
  }
  if (out.contact_m > c.horizon_m && !out.collision) out.contact_m = 1e9;
  return out;
}

double speed_cap_for_distance(const SentryConfig& c, double distance_m) noexcept {
  if (distance_m <= c.slow_near_m) return c.creep_mps;
  if (distance_m >= c.slow_far_m) return c.v_max_mps;
  const double t = (distance_m - c.slow_near_m) / (c.slow_far_m - c.slow_near_m);
  return c.creep_mps + t * (c.v_max_mps - c.creep_mps);
}

double distance_to_segment_m(const Segment& s, double x_m, double y_m) noexcept {
  const double dx = s.x1_m - s.x0_m;
  const double dy = s.y1_m - s.y0_m;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0.0 ? ((x_m - s.x0_m) * dx + (y_m - s.y0_m) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(x_m - (s.x0_m + t * dx), y_m - (s.y0_m + t * dy));
}

InhibitDecision inhibition_allowed(const PersonPreferences& person, const CurrentAction& action,
                                   const RobotState& robot, double config_max_s) noexcept {
  // Safety first: these hold whatever the person prefers.
  if (!action.target_obstacle_stop) return {false, "only the obstacle-stop reflex can be inhibited"};
  if (!robot.laser_fresh) return {false, "laser stale or stuck"};
  if (!robot.drives_ok) return {false, "drive fault"};
  if (!robot.battery_ok) return {false, "battery alarm"};
  if (robot.person_stop) return {false, "the person pressed stop"};
  if (robot.collision) return {false, "collision"};
  if (robot.speed_mps > 0.5) return {false, "too fast to start an approach"};
  if (!person.allow_inhibition) return {false, "the person does not allow inhibition"};
  if (action.kind == ApproachKind::kNone) return {false, "not a short-distance approach"};
  const double limit_s = std::min(person.max_inhibit_s, config_max_s);
  if (!(action.requested_s > 0.0) || action.requested_s > limit_s) {
    return {false, "requested time outside (0, limit]"};
  }
  return {true, "short-distance approach"};
}

void InhibitLog::record(const InhibitLogEntry& e) noexcept {
  if (count_ == kInhibitLog) {
    entries_[head_] = e;
    head_ = (head_ + 1) % kInhibitLog;
    ++overwritten_;
    return;
  }
  entries_[(head_ + count_) % kInhibitLog] = e;
  ++count_;
}

bool Sentry::update_laser_health(const hal::SensorSnapshot& s, double measured_v_mps,
                                 std::int64_t now_ns) noexcept {
  const hal::LaserScan& scan = s.laser;
  if (scan.stamp_ns == 0) return false;  // no scan yet: stays stale
  if (!have_scan_ || scan.seq != last_seq_) {
    // FNV-1a over the ranges' bits: a frozen device repeats them exactly.
    std::uint32_t h = 2166136261u;
    const std::size_t n = std::min<std::size_t>(scan.beam_count, hal::LaserScan::kMaxBeams);
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t bits = 0;
      std::memcpy(&bits, &scan.ranges_m[i], sizeof bits);
      h = (h ^ bits) * 16777619u;
    }
    h = (h ^ scan.beam_count) * 16777619u;
    const bool moving = std::fabs(measured_v_mps) > cfg_.moving_mps;
    if (have_scan_ && h == last_hash_ && moving) {
      if (identical_ < cfg_.stuck_scans) ++identical_;
    } else if (h != last_hash_) {
      identical_ = 0;
    }
    stuck_ = identical_ >= cfg_.stuck_scans;
    last_hash_ = h;
    last_seq_ = scan.seq;
    last_new_scan_ns_ = now_ns;
    have_scan_ = true;
    return true;
  }
  return false;
}

void Sentry::push_alert(Reflex r, bool cleared) noexcept {
  if (alert_count_ == kAlertQueue) {
    ++counters_.alerts_dropped;
    return;
  }
  alerts_[(alert_head_ + alert_count_) % kAlertQueue] = AlertEvent{r, cleared};
  ++alert_count_;
  ++counters_.alerts_queued;
}

bool Sentry::pop_alert(Reflex& out, bool* cleared) noexcept {
  if (alert_count_ == 0) return false;
  out = alerts_[alert_head_].reflex;
  if (cleared != nullptr) *cleared = alerts_[alert_head_].cleared;
  alert_head_ = (alert_head_ + 1) % kAlertQueue;
  --alert_count_;
  return true;
}

void Sentry::end_inhibition(InhibitEvent why, std::string_view reason, std::int64_t now_ns) noexcept {
  if (inhibit_until_ns_ == 0) return;
  inhibit_until_ns_ = 0;
  log_.record(InhibitLogEntry{now_ns, why, reason});
}

InhibitDecision Sentry::request_inhibition(const PersonPreferences& person,
                                           const CurrentAction& action, std::int64_t now_ns) noexcept {
  const InhibitDecision d = inhibition_allowed(person, action, robot_, cfg_.inhibit_max_s);
  if (!d.allowed) {
    log_.record(InhibitLogEntry{now_ns, InhibitEvent::kRefused, d.reason});
    return d;
  }
  const auto dur_ns = static_cast<std::int64_t>(action.requested_s * 1e9);
  inhibit_until_ns_ = now_ns + std::max<std::int64_t>(dur_ns, 1);
  log_.record(InhibitLogEntry{now_ns, InhibitEvent::kGranted, d.reason});
  return d;
}

void Sentry::cancel_inhibition(std::int64_t now_ns) noexcept {
  end_inhibition(InhibitEvent::kCancelled, "cancelled by the requester", now_ns);
}

SentryVerdict Sentry::check(const hal::SensorSnapshot& s, const Pose& pose, const Twist& wanted,
                            std::int64_t now_ns) noexcept {
  ++counters_.cycles;
  SentryVerdict out;
  const double r = cfg_.wheel_radius_m;
  const double measured_v =
      r * (static_cast<double>(s.wheels[0].velocity_rad_s) + static_cast<double>(s.wheels[1].velocity_rad_s)) / 2.0;

  // ---- health: laser, drives, battery, person ----
  if (update_laser_health(s, measured_v, now_ns)) memory_.update(cfg_, s.laser, pose, now_ns);
  const bool laser_stale = !s.alive[static_cast<std::size_t>(hal::Device::kLaser)] || !have_scan_ ||
                           now_ns - last_new_scan_ns_ > cfg_.laser_stale_ns;
  std::uint32_t reflexes = 0;
  if (laser_stale) reflexes |= kReflexLaserStale;
  if (stuck_) reflexes |= kReflexLaserStuck;

  bool drives_ok = s.drives_trusted;
  for (std::size_t w = 0; w < hal::kWheelCount; ++w) {
    const hal::WheelState& ws = s.wheels[w];
    if (ws.fault_flags != 0 || ws.state == hal::DriveState::kFault ||
        ws.state == hal::DriveState::kFaultReactionActive || !s.alive[w]) {
      drives_ok = false;
    }
  }
  if (!s.alive[static_cast<std::size_t>(hal::Device::kBms)]) drives_ok = false;  // a blind BMS is a device fault
  if (!drives_ok) reflexes |= kReflexDriveFault;

  constexpr std::uint32_t kBatteryStop = hal::kBatteryAlarmCriticalSoc | hal::kBatteryAlarmUnderVoltage |
                                         hal::kBatteryAlarmCellFault | hal::kBatteryAlarmOverTemperature |
                                         hal::kBatteryAlarmOverCurrent;
  const bool battery_ok = (s.battery.alarms & kBatteryStop) == 0;
  if (!battery_ok) reflexes |= kReflexBattery;

  const std::uint16_t buttons = s.joystick.buttons;
  const auto pressed = static_cast<std::uint16_t>(buttons & ~last_buttons_);
  if ((pressed & (hal::kButtonStop | hal::kButtonHorn)) != 0) ++counters_.person_alerts;
  last_buttons_ = buttons;
  const bool person_stop = (buttons & hal::kButtonStop) != 0;
  if (person_stop) reflexes |= kReflexPersonStop;

  // ---- voluntary caps on the wanted command ----
  Twist cmd = wanted;
  double cap = cfg_.v_max_mps;
  Voluntary why = Voluntary::kNone;
  const SweepResult ahead = sweep(cfg_, s.laser, wanted);
  if (!laser_stale) {
    const double c = speed_cap_for_distance(cfg_, ahead.contact_m);
    if (c < cap) { cap = c; why = Voluntary::kObstacle; }
  }
  for (std::size_t k = 0; k < std::min(cfg_.door_count, kMaxDoors); ++k) {
    if (distance_to_segment_m(cfg_.doors[k], pose.x_m, pose.y_m) <= cfg_.door_vicinity_m &&
        cfg_.door_cap_mps < cap) {
      cap = cfg_.door_cap_mps;
      why = Voluntary::kDoor;
    }
  }

  // ---- inhibition bookkeeping (before the obstacle reflex it may mask) ----
  robot_ = RobotState{!laser_stale && !stuck_, drives_ok, battery_ok, person_stop, ahead.collision,
                      std::fabs(measured_v)};
  if (inhibit_until_ns_ != 0) {
    if (!robot_.laser_fresh) end_inhibition(InhibitEvent::kRevoked, "laser stale or stuck", now_ns);
    else if (!drives_ok) end_inhibition(InhibitEvent::kRevoked, "drive fault", now_ns);
    else if (!battery_ok) end_inhibition(InhibitEvent::kRevoked, "battery alarm", now_ns);
    else if (person_stop) end_inhibition(InhibitEvent::kRevoked, "the person pressed stop", now_ns);
    else if (now_ns >= inhibit_until_ns_) end_inhibition(InhibitEvent::kExpired, "time limit reached", now_ns);
  }
  const bool inhibited_now = inhibit_until_ns_ != 0;
  if (inhibited_now) {
    ++counters_.inhibited_cycles;
    if (cfg_.inhibit_cap_mps < cap) {
      cap = cfg_.inhibit_cap_mps;
      why = Voluntary::kInhibited;
    }
  }
  if (std::fabs(cmd.v_mps) > cap) {
    const double k = cap / std::fabs(cmd.v_mps);
    cmd.v_mps *= k;
    cmd.omega_rad_s *= k;  // same curvature, lower speed
    ++counters_.capped_cycles;
  } else {
    why = Voluntary::kNone;
  }

  // ---- obstacle reflex on what would reach the drive ----
  // The chair may still be faster than the new command (it is braking): the
  // stopping distance uses whichever speed is higher.
  Twist judged = cmd;
  if (std::fabs(measured_v) > std::fabs(judged.v_mps) && judged.v_mps * measured_v >= 0.0) {
    const double k = std::fabs(judged.v_mps) > kStillSpeed ? measured_v / judged.v_mps : 0.0;
    judged.v_mps = measured_v;
    judged.omega_rad_s = k != 0.0 ? judged.omega_rad_s * k : judged.omega_rad_s;
  }
  const SweepResult sw = sweep(cfg_, s.laser, judged);
  out.sweep = sw;
  if (sw.collision) reflexes |= kReflexCollision;
  if (!laser_stale && !sw.collision && sw.contact_m <= sw.stop_dist_m && !inhibited_now) {
    reflexes |= kReflexObstacle;
  }
  // What the laser cannot see: the rear half swinging into a wall or a door
  // frame the map knows (a turn on the spot inside a doorway).
  if (!inhibited_now && rear_swing_blocked(cfg_, pose, judged)) {
    reflexes |= kReflexObstacle;
    ++counters_.rear_swing_stops;
  }
  // What the laser saw beside the chair and no longer sees (a person who
  // stopped there): a turn or a reverse must not sweep over it.
  if (!inhibited_now && memory_swing_blocked(cfg_, memory_, pose, judged)) {
    reflexes |= kReflexObstacle;
    ++counters_.memory_stops;
  }

  // ---- alerts on rising edges, clears on falling edges ----
  for (std::size_t k = 0; k < kReflexCount; ++k) {
    const Reflex rb = kAllReflexes[k];
    if ((reflexes & rb) != 0 && (prev_reflexes_ & rb) == 0) {
      ++counters_.reflex_episodes[reflex_index(rb)];
      push_alert(rb, false);
    } else if ((reflexes & rb) == 0 && (prev_reflexes_ & rb) != 0) {
      push_alert(rb, true);
    }
  }
  prev_reflexes_ = reflexes;

  out.reflexes = reflexes;
  out.stop = reflexes != 0;
  out.quick_stop = (reflexes & ~static_cast<std::uint32_t>(kReflexObstacle)) != 0;
  out.command = out.stop ? Twist{} : cmd;
  out.cap_reason = why;
  out.cap_mps = cap;
  return out;
}

void Sentry::override_command(const SentryVerdict& v, double wanted_v_mps,
                              hal::ActuatorCommand& cmd) noexcept {
  if (v.stop) {
    for (auto& w : cmd.wheels) w.velocity_rad_s = 0.0f;
    if (v.quick_stop) cmd.quick_stop = true;
    return;
  }
  if (std::fabs(wanted_v_mps) > std::fabs(v.command.v_mps) && std::fabs(wanted_v_mps) > kStillSpeed) {
    const auto k = static_cast<float>(std::fabs(v.command.v_mps) / std::fabs(wanted_v_mps));
    for (auto& w : cmd.wheels) w.velocity_rad_s *= k;
  }
}

}  // namespace marca::agents::sentry
