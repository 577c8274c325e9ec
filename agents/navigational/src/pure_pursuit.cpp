// Pure pursuit: lookahead point on the path, curvature 2 y / L^2, speed
// scheduled on curvature and on the distance left.
#include "marca/agents/navigational/pure_pursuit.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace marca::agents::navigational {

double wrap_pi(double a) noexcept {
  constexpr double kPi = std::numbers::pi;
  for (int k = 0; k < 8 && a > kPi; ++k) a -= 2.0 * kPi;
  for (int k = 0; k < 8 && a <= -kPi; ++k) a += 2.0 * kPi;
  return a;
}

Point2 to_chair(const Pose2& pose, const Point2& w) noexcept {
  const double dx = w.x_m - pose.x_m;
  const double dy = w.y_m - pose.y_m;
  const double c = std::cos(pose.theta_rad);
  const double s = std::sin(pose.theta_rad);
  return {c * dx + s * dy, -s * dx + c * dy};
}

bool PurePursuit::set_path(std::span<const Point2> waypoints) noexcept {
  if (waypoints.empty() || waypoints.size() > kMaxWaypoints) return false;
  std::copy(waypoints.begin(), waypoints.end(), path_.begin());
  count_ = waypoints.size();
  segment_ = 0;
  return true;
}

namespace {
double dist(const Point2& a, const Point2& b) noexcept { return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m); }
}  // namespace

void PurePursuit::rejoin(const Point2& p) noexcept {
  if (count_ < 2) return;
  double best = 1e18;
  std::size_t best_seg = segment_;
  for (std::size_t i = segment_; i + 1 < count_; ++i) {
    const Point2& a = path_[i];
    const Point2& b = path_[i + 1];
    const double dx = b.x_m - a.x_m;
    const double dy = b.y_m - a.y_m;
    const double len2 = dx * dx + dy * dy;
    const double t = len2 > 0.0 ? std::clamp(((p.x_m - a.x_m) * dx + (p.y_m - a.y_m) * dy) / len2, 0.0, 1.0) : 0.0;
    const double d = dist(p, Point2{a.x_m + t * dx, a.y_m + t * dy});
    if (d < best) {
      best = d;
      best_seg = i;
    }
  }
  segment_ = best_seg;
}

PursuitOutput PurePursuit::step(const Pose2& pose, double speed_mps) noexcept {
  PursuitOutput out;
  if (count_ == 0) {
    out.done = true;
    return out;
  }
  const Point2 here{pose.x_m, pose.y_m};
  const Point2 goal = path_[count_ - 1];
  out.distance_to_goal_m = dist(here, goal);
  if (out.distance_to_goal_m <= cfg_.goal_tolerance_m) {
    out.done = true;
    out.lookahead = goal;
    return out;
  }
  const double L = std::clamp(cfg_.lookahead_min_m + cfg_.lookahead_per_mps * std::fabs(speed_mps),
                              cfg_.lookahead_min_m, cfg_.lookahead_max_m);
  // The first segment (from the current one on) whose end lies beyond L: the
  // lookahead point is where the circle of radius L leaves it.
  Point2 look = goal;
  double corner_left_m = -1.0;  // distance to a sharp corner the lookahead stops at
  for (std::size_t i = segment_; i + 1 < count_; ++i) {
    const Point2& a = path_[i];
    const Point2& b = path_[i + 1];
    if (i + 2 < count_) {
      const Point2& c = path_[i + 2];
      const double turn = std::fabs(wrap_pi(std::atan2(c.y_m - b.y_m, c.x_m - b.x_m) -
                                            std::atan2(b.y_m - a.y_m, b.x_m - a.x_m)));
      if (turn > cfg_.corner_rad) {
        const double to_corner = dist(here, b);
        if (to_corner <= cfg_.corner_reach_m) {
          segment_ = i + 1;  // reached: the next segment starts here
          continue;
        }
        if (to_corner < L) {  // the circle would leave past the corner: stop at it
          look = b;
          segment_ = i;
          corner_left_m = to_corner;
          break;
        }
      }
    }
    if (dist(here, b) < L) continue;
    const double dx = b.x_m - a.x_m;
    const double dy = b.y_m - a.y_m;
    const double fx = a.x_m - here.x_m;
    const double fy = a.y_m - here.y_m;
    const double qa = dx * dx + dy * dy;
    const double qb = 2.0 * (fx * dx + fy * dy);
    const double qc = fx * fx + fy * fy - L * L;
    const double disc = qb * qb - 4.0 * qa * qc;
    double t = 1.0;
    if (qa > 0.0 && disc >= 0.0) {
      t = std::clamp((-qb + std::sqrt(disc)) / (2.0 * qa), 0.0, 1.0);  // the far intersection
    }
    look = Point2{a.x_m + t * dx, a.y_m + t * dy};
    segment_ = i;
    break;
  }
  out.lookahead = look;
  out.corner_m = corner_left_m;
  const Point2 lc = to_chair(pose, look);
  const double ld2 = lc.x_m * lc.x_m + lc.y_m * lc.y_m;
  if (lc.x_m <= 0.0 && std::fabs(lc.y_m) < std::fabs(lc.x_m) + 1e-9) {
    // The target is behind: turn on the spot toward it first.
    out.v_mps = 0.0;
    out.omega_rad_s = lc.y_m >= 0.0 ? cfg_.omega_max_rad_s : -cfg_.omega_max_rad_s;
    return out;
  }
  if (std::fabs(std::atan2(lc.y_m, lc.x_m)) > cfg_.turn_in_place_rad) {
    out.v_mps = 0.0;
    out.omega_rad_s = lc.y_m >= 0.0 ? cfg_.omega_max_rad_s * 0.6 : -cfg_.omega_max_rad_s * 0.6;
    return out;
  }
  out.curvature = ld2 > 1e-9 ? 2.0 * lc.y_m / ld2 : 0.0;
  double v = cfg_.v_max_mps / (1.0 + cfg_.k_curvature * std::fabs(out.curvature));
  v = std::min(v, std::sqrt(2.0 * cfg_.arrive_decel_mps2 * out.distance_to_goal_m));
  if (corner_left_m >= 0.0) v = std::min(v, std::sqrt(2.0 * cfg_.arrive_decel_mps2 * corner_left_m));
  v = std::max(v, cfg_.v_min_mps);
  double omega = out.curvature * v;
  if (std::fabs(omega) > cfg_.omega_max_rad_s) {
    // Keep the curvature: slow down rather than leave the arc.
    v *= cfg_.omega_max_rad_s / std::fabs(omega);
    omega = std::copysign(cfg_.omega_max_rad_s, omega);
  }
  out.v_mps = v;
  out.omega_rad_s = omega;
  return out;
}

}  // namespace marca::agents::navigational
