// O, LM, CO, RE, HE from the snapshot, the pose and the person's activity.
#include "marca/agents/navigational/factors.hpp"

#include <algorithm>
#include <cmath>

namespace marca::agents::navigational {

const char* to_string(Level l) noexcept {
  switch (l) {
    case Level::kLow: return "low";
    case Level::kMedium: return "medium";
    case Level::kHigh: return "high";
  }
  return "?";
}

cas::SelectorState FactorValues::state() const noexcept {
  cas::SelectorState s;
  s.count = 5;
  s.features[cas::kFeatureObstacle] = obstacle ? 1 : 0;
  s.features[cas::kFeatureLocalMinimum] = local_minimum ? 1 : 0;
  s.features[cas::kFeatureCriticalObstacle] = critical_obstacle ? 1 : 0;
  s.features[cas::kFeatureRobotEnergy] = static_cast<std::uint8_t>(robot_energy);
  s.features[cas::kFeatureHumanEnergy] = static_cast<std::uint8_t>(human_energy);
  return s;
}

void NavFactors::new_goal(const Point2& goal, std::int64_t now_ms) noexcept {
  goal_ = goal;
  have_goal_ = true;
  restart_progress(now_ms);
}

void NavFactors::restart_progress(std::int64_t now_ms) noexcept {
  best_distance_m_ = 1e9;
  best_ms_ = now_ms;
}

bool NavFactors::on_map(double x_m, double y_m) const noexcept {
  const world::GridView* g = cfg_.map;
  if (g == nullptr || !g->valid()) return false;
  double gx = 0.0;
  double gy = 0.0;
  g->to_grid(x_m, y_m, gx, gy);
  const int reach = static_cast<int>(std::ceil(cfg_.map_tolerance_m / g->resolution_m));
  const int cx = static_cast<int>(std::floor(gx));
  const int cy = static_cast<int>(std::floor(gy));
  for (int dy = -reach; dy <= reach; ++dy) {
    for (int dx = -reach; dx <= reach; ++dx) {
      const int x = cx + dx;
      const int y = cy + dy;
      // Outside the map is not free space the chair knows: treat as known.
      if (x < 0 || y < 0 || x >= static_cast<int>(g->width) || y >= static_cast<int>(g->height)) return true;
      if (g->occupied(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y))) return true;
    }
  }
  return false;
}

double NavFactors::corridor_scan_m(const hal::LaserScan& scan, const Pose2* pose,
                                   double direction_rad) const noexcept {
  double nearest = 1e9;
  const double c = std::cos(direction_rad);
  const double s = std::sin(direction_rad);
  const double pc = pose != nullptr ? std::cos(pose->theta_rad) : 1.0;
  const double ps = pose != nullptr ? std::sin(pose->theta_rad) : 0.0;
  const std::size_t n = std::min<std::size_t>(scan.beam_count, hal::LaserScan::kMaxBeams);
  for (std::size_t i = 0; i < n; ++i) {
    const float r = scan.ranges_m[i];
    if (!std::isfinite(r) || static_cast<double>(r) < cfg_.min_range_m || r >= scan.range_max_m) continue;
    const double a = static_cast<double>(scan.angle_min_rad) +
                     static_cast<double>(i) * static_cast<double>(scan.angle_increment_rad);
    const double px = cfg_.laser_x_m + static_cast<double>(r) * std::cos(a);
    const double py = static_cast<double>(r) * std::sin(a);
    const double along = c * px + s * py;
    const double lateral = -s * px + c * py;
    if (!(along > 0.0 && std::fabs(lateral) <= cfg_.obstacle_corridor_half_m) || along >= nearest) continue;
    // Only the candidates pay for the map look-up.
    if (pose != nullptr && on_map(pose->x_m + pc * px - ps * py, pose->y_m + ps * px + pc * py)) continue;
    nearest = along;
  }
  return nearest;
}

double NavFactors::corridor_distance_m(const hal::LaserScan& scan, double direction_rad) const noexcept {
  return corridor_scan_m(scan, nullptr, direction_rad);
}

double NavFactors::unexpected_distance_m(const hal::LaserScan& scan, const Pose2& pose,
                                         double direction_rad) const noexcept {
  return corridor_scan_m(scan, cfg_.map != nullptr ? &pose : nullptr, direction_rad);
}

bool NavFactors::door_closed(const hal::LaserScan& scan, const Pose2& pose, const DoorSegment& d) const noexcept {
  // The door line in the laser's frame.
  Point2 a = to_chair(pose, d.a);
  Point2 b = to_chair(pose, d.b);
  a.x_m -= cfg_.laser_x_m;
  b.x_m -= cfg_.laser_x_m;
  if (scan.beam_count == 0 || !(scan.angle_increment_rad > 0.0f)) return false;
  double lo = std::atan2(a.y_m, a.x_m);
  double hi = std::atan2(b.y_m, b.x_m);
  if (lo > hi) std::swap(lo, hi);
  if (hi - lo > 3.0) return false;  // spans behind the laser: not "ahead"
  std::size_t beams = 0;
  std::size_t hits = 0;
  const std::size_t n = std::min<std::size_t>(scan.beam_count, hal::LaserScan::kMaxBeams);
  for (std::size_t i = 0; i < n; ++i) {
    const double ang = static_cast<double>(scan.angle_min_rad) +
                       static_cast<double>(i) * static_cast<double>(scan.angle_increment_rad);
    if (ang < lo || ang > hi) continue;
    // Where this beam would meet the door line (ray-segment intersection).
    const double ux = std::cos(ang);
    const double uy = std::sin(ang);
    const double ex = b.x_m - a.x_m;
    const double ey = b.y_m - a.y_m;
    const double den = ux * ey - uy * ex;
    if (std::fabs(den) < 1e-9) continue;
    const double t = (a.x_m * ey - a.y_m * ex) / den;  // range along the beam
    if (t <= 0.0) continue;
    ++beams;
    const float r = scan.ranges_m[i];
    if (std::isfinite(r) && std::fabs(static_cast<double>(r) - t) <= cfg_.closed_tolerance_m) ++hits;
  }
  return beams > 0 && static_cast<double>(hits) >= cfg_.closed_fraction * static_cast<double>(beams);
}

void NavFactors::update_human(const hal::JoystickState& j, std::uint32_t person_alerts,
                              std::int64_t now_ms) noexcept {
  if (buckets_seen_ == 0) {
    bucket_start_ms_ = now_ms;
    buckets_seen_ = 1;
  }
  // Advance the ring by whole buckets (bounded by its size: older ones are cleared anyway).
  for (std::size_t k = 0; k < kHeBuckets && now_ms - bucket_start_ms_ >= cfg_.he_bucket_ms; ++k) {
    bucket_ = (bucket_ + 1) % kHeBuckets;
    actuations_[bucket_] = 0;
    alerts_[bucket_] = 0;
    bucket_start_ms_ += cfg_.he_bucket_ms;
    buckets_seen_ = std::min(buckets_seen_ + 1, kHeBuckets);
  }
  if (now_ms - bucket_start_ms_ >= cfg_.he_bucket_ms) bucket_start_ms_ = now_ms;  // long gap
  const float mag = std::max(std::fabs(j.x), std::fabs(j.y));
  if (!stick_active_ && mag > cfg_.stick_on) {
    stick_active_ = true;
    if (actuations_[bucket_] < 0xFFFF) ++actuations_[bucket_];
  } else if (stick_active_ && mag < cfg_.stick_off) {
    stick_active_ = false;
  }
  if (have_alerts_ && person_alerts != last_alerts_) {
    const std::uint32_t d = person_alerts - last_alerts_;
    alerts_[bucket_] = static_cast<std::uint16_t>(std::min<std::uint32_t>(0xFFFF, alerts_[bucket_] + d));
  }
  have_alerts_ = true;
  last_alerts_ = person_alerts;

  double act = 0.0;
  double al = 0.0;
  for (std::size_t k = 0; k < kHeBuckets; ++k) {
    act += actuations_[k];
    al += alerts_[k];
  }
  // Per minute over the window seen so far (a fresh start is not a quiet minute).
  const double window_min = static_cast<double>(buckets_seen_ * static_cast<std::size_t>(cfg_.he_bucket_ms)) / 60'000.0;
  values_.effort_per_min = (act + cfg_.alert_weight * al) / std::max(window_min, 1.0 / 6.0);
  values_.human_energy = values_.effort_per_min >= cfg_.he_low_effort      ? Level::kLow
                         : values_.effort_per_min >= cfg_.he_medium_effort ? Level::kMedium
                                                                           : Level::kHigh;
}

const FactorValues& NavFactors::update(const hal::SensorSnapshot& s, const Pose2& pose, const Point2& target,
                                       std::uint32_t person_alerts, std::int64_t now_ms,
                                       double remaining_m) noexcept {
  // O: returns in the corridor toward the target that the map does not
  // explain. Without the World Modeller's map every return there counts.
  const Point2 tc = to_chair(pose, target);
  const double dir = std::atan2(tc.y_m, tc.x_m);
  values_.nearest_in_corridor_m = unexpected_distance_m(s.laser, pose, dir);
  values_.obstacle = values_.nearest_in_corridor_m < cfg_.obstacle_distance_m;

  // LM: no progress along the route (or toward the goal without one) for
  // local_minimum_ms. Along the route: leaving a room through its door may
  // first take the chair away from a goal that lies behind the wall.
  if (have_goal_) {
    const double d = remaining_m >= 0.0 ? remaining_m : std::hypot(goal_.x_m - pose.x_m, goal_.y_m - pose.y_m);
    if (d < best_distance_m_ - cfg_.progress_m || best_distance_m_ >= 1e9) {
      best_distance_m_ = d;
      best_ms_ = now_ms;
    }
    values_.local_minimum = now_ms - best_ms_ > cfg_.local_minimum_ms;
  } else {
    values_.local_minimum = false;
  }

  // CO: a critical door ahead (within critical_ahead_m, in front) seen closed.
  values_.critical_obstacle = false;
  for (std::size_t k = 0; k < std::min(cfg_.critical_door_count, kMaxCriticalDoors); ++k) {
    const DoorSegment& d = cfg_.critical_doors[k];
    const Point2 mid = to_chair(pose, Point2{(d.a.x_m + d.b.x_m) / 2.0, (d.a.y_m + d.b.y_m) / 2.0});
    if (mid.x_m <= 0.0 || std::hypot(mid.x_m, mid.y_m) > cfg_.critical_ahead_m) continue;
    if (door_closed(s.laser, pose, d)) {
      values_.critical_obstacle = true;
      break;
    }
  }

  const double soc = static_cast<double>(s.battery.state_of_charge_pct);
  values_.robot_energy = soc < cfg_.re_low_pct ? Level::kLow : soc < cfg_.re_high_pct ? Level::kMedium : Level::kHigh;

  update_human(s.joystick, person_alerts, now_ms);
  return values_;
}

}  // namespace marca::agents::navigational
