// A tiny 2-D world for the navigation tests: wall segments, a laser scan cast
// from a chair pose, and unicycle integration of (v, omega).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "marca/agents/navigational/pure_pursuit.hpp"
#include "../sentry/scan_helpers.hpp"

namespace marca::agents::navigational::testing {

struct Wall {
  Point2 a, b;
};

inline void add_rect(std::vector<Wall>& w, double x0, double y0, double x1, double y1) {
  w.push_back({{x0, y0}, {x1, y0}});
  w.push_back({{x1, y0}, {x1, y1}});
  w.push_back({{x1, y1}, {x0, y1}});
  w.push_back({{x0, y1}, {x0, y0}});
}

inline hal::LaserScan cast(const Pose2& pose, const std::vector<Wall>& walls, std::uint32_t seq = 1) {
  hal::LaserScan s = agents::testing::empty_scan(seq);
  const double lx = pose.x_m + agents::testing::kLaserX * std::cos(pose.theta_rad);
  const double ly = pose.y_m + agents::testing::kLaserX * std::sin(pose.theta_rad);
  for (std::size_t i = 0; i < s.beam_count; ++i) {
    const double a = pose.theta_rad + agents::testing::beam_angle(s, i);
    const double ux = std::cos(a);
    const double uy = std::sin(a);
    double best = static_cast<double>(s.range_max_m);
    for (const Wall& w : walls) {
      const double ex = w.b.x_m - w.a.x_m;
      const double ey = w.b.y_m - w.a.y_m;
      const double den = ux * ey - uy * ex;
      if (std::fabs(den) < 1e-12) continue;
      const double qx = w.a.x_m - lx;
      const double qy = w.a.y_m - ly;
      const double t = (qx * ey - qy * ex) / den;
      const double u = (qx * uy - qy * ux) / den;
      if (t > 0.0 && u >= 0.0 && u <= 1.0 && t < best) best = t;
    }
    s.ranges_m[i] = static_cast<float>(best);
  }
  return s;
}

inline void integrate(Pose2& p, double v, double omega, double dt) {
  p.x_m += v * std::cos(p.theta_rad + omega * dt / 2.0) * dt;
  p.y_m += v * std::sin(p.theta_rad + omega * dt / 2.0) * dt;
  p.theta_rad = wrap_pi(p.theta_rad + omega * dt);
}

// Distance from a point to a wall segment.
inline double distance(const Wall& w, double x, double y) {
  const double dx = w.b.x_m - w.a.x_m;
  const double dy = w.b.y_m - w.a.y_m;
  const double l2 = dx * dx + dy * dy;
  double t = l2 > 0 ? ((x - w.a.x_m) * dx + (y - w.a.y_m) * dy) / l2 : 0.0;
  t = std::fmax(0.0, std::fmin(1.0, t));
  return std::hypot(x - (w.a.x_m + t * dx), y - (w.a.y_m + t * dy));
}

// The chair's footprint (0.60 m ahead of the axle, 0.50 m behind, 0.70 m
// wide) against the walls: the smallest distance from its outline, and
// whether a wall corner is inside it.
inline double footprint_clearance(const Pose2& p, const std::vector<Wall>& walls, bool& contact) {
  const double c = std::cos(p.theta_rad);
  const double s = std::sin(p.theta_rad);
  double best = 1e9;
  for (int i = 0; i <= 110; ++i) {
    const double x = -0.50 + 0.01 * i;
    for (const double y : {-0.35, 0.35}) {
      for (const Wall& e : walls) best = std::min(best, distance(e, p.x_m + c * x - s * y, p.y_m + s * x + c * y));
    }
  }
  for (int i = 0; i <= 70; ++i) {
    const double y = -0.35 + 0.01 * i;
    for (const double x : {-0.50, 0.60}) {
      for (const Wall& e : walls) best = std::min(best, distance(e, p.x_m + c * x - s * y, p.y_m + s * x + c * y));
    }
  }
  for (const Wall& e : walls) {
    const double dx = e.a.x_m - p.x_m;
    const double dy = e.a.y_m - p.y_m;
    const double x = c * dx + s * dy;
    const double y = -s * dx + c * dy;
    if (x >= -0.50 && x <= 0.60 && std::fabs(y) <= 0.35) contact = true;
  }
  if (best < 0.005) contact = true;  // the outline on a wall
  return best;
}

}  // namespace marca::agents::navigational::testing
