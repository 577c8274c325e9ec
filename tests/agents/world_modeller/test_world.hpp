// Test fixtures for the World Modeller: a small synthetic two-room map with
// features, its places and doors, a tiny ray caster that plays the laser, and
// a chair that turns wheel commands into accumulated wheel angles.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <vector>

#include "marca/agents/world/world.hpp"
#include "marca/agents/world_modeller/odometry.hpp"
#include "marca/hal/sensor_snapshot.hpp"

namespace marca::agents::world_modeller::test {

inline constexpr double kRes = 0.05;
inline constexpr std::uint32_t kW = 140;  // 7 m
inline constexpr std::uint32_t kH = 90;   // 4.5 m

// Cells, row 0 = lowest y. Fill rectangles of occupied cells in map metres.
struct TestGrid {
  std::vector<std::int8_t> cells = std::vector<std::int8_t>(kW * kH, 0);
  void fill(double x0, double y0, double x1, double y1, std::int8_t v = 100) {
    for (std::uint32_t r = 0; r < kH; ++r) {
      for (std::uint32_t c = 0; c < kW; ++c) {
        const double x = (c + 0.5) * kRes;
        const double y = (r + 0.5) * kRes;
        if (x >= x0 && x <= x1 && y >= y0 && y <= y1) cells[r * kW + c] = v;
      }
    }
  }
  world::GridView view() const {
    world::GridView g;
    g.width = kW;
    g.height = kH;
    g.resolution_m = kRes;
    g.cells = cells.data();
    return g;
  }
};

// Outer walls, an inner wall at x = 4.5 with a doorway y 1.6 .. 2.5, an
// L-shaped cupboard, a pillar and a shelf (so no pose is ambiguous).
inline TestGrid two_rooms(bool door_closed = false) {
  TestGrid g;
  g.fill(0.0, 0.0, 7.0, 0.1);
  g.fill(0.0, 4.4, 7.0, 4.5);
  g.fill(0.0, 0.0, 0.1, 4.5);
  g.fill(6.9, 0.0, 7.0, 4.5);
  g.fill(4.45, 0.0, 4.55, 1.6);
  g.fill(4.45, 2.5, 4.55, 4.5);
  if (door_closed) g.fill(4.45, 1.6, 4.55, 2.5);
  g.fill(0.1, 0.1, 1.2, 0.6);   // cupboard
  g.fill(0.1, 0.6, 0.5, 1.3);
  g.fill(1.9, 3.6, 2.2, 3.9);   // pillar
  g.fill(3.2, 4.1, 4.4, 4.4);   // shelf
  g.fill(5.8, 0.1, 6.9, 0.9);
  return g;
}

inline void fill_places(world::WorldModel& m) {
  const auto floor = m.places.add("Floor 1", world::PlaceKind::kFloor, 3.5, 2.2, 0.0);
  const auto lab = m.places.add("lab", world::PlaceKind::kRoom, 2.5, 2.0, 0.0, floor);
  const auto ana = m.places.add("Ana's office", world::PlaceKind::kRoom, 5.7, 2.2, 1.57, floor);
  const auto dock = m.places.add("dock", world::PlaceKind::kDock, 1.0, 2.0, 3.14, lab);
  (void)dock;
  world::Door d;
  (void)d.name.assign("door-3");
  d.place_a = lab;
  d.place_b = ana;
  d.x0_m = 4.5;
  d.y0_m = 1.6;
  d.x1_m = 4.5;
  d.y1_m = 2.5;
  (void)m.doors.add(d, m.places);
}

// The laser: 541 beams over 270 degrees, 0.5 degree apart, 8 m. A beam ends on
// the face of the first occupied cell (1 cm steps, then bisection to 1e-6 m),
// as a real laser and the simulator's grid caster do.
inline hal::LaserScan cast(const world::GridView& g, const Pose2& chair, std::uint32_t seq,
                           double laser_x_m = 0.45) {
  hal::LaserScan s;
  s.seq = seq;
  s.stamp_ns = static_cast<std::int64_t>(seq + 1) * 100'000'000;
  s.beam_count = 541;
  s.angle_min_rad = static_cast<float>(-135.0 * std::numbers::pi / 180.0);
  s.angle_increment_rad = static_cast<float>(0.5 * std::numbers::pi / 180.0);
  s.range_max_m = 8.0f;
  const Pose2 l = compose(chair, {laser_x_m, 0.0, 0.0});
  for (std::size_t k = 0; k < s.beam_count; ++k) {
    const double a = l.theta_rad + static_cast<double>(s.angle_min_rad) +
                     static_cast<double>(k) * static_cast<double>(s.angle_increment_rad);
    double r = 8.0;
    for (double t = 0.0; t < 8.0; t += 0.01) {
      std::uint32_t c = 0;
      std::uint32_t row = 0;
      if (!g.to_cell(l.x_m + t * std::cos(a), l.y_m + t * std::sin(a), c, row)) break;
      if (g.occupied(c, row)) {
        double lo = std::max(t - 0.01, 0.0);  // free (or the start)
        double hi = t;                        // occupied
        for (int it = 0; it < 14; ++it) {
          const double mid = 0.5 * (lo + hi);
          const bool in = g.to_cell(l.x_m + mid * std::cos(a), l.y_m + mid * std::sin(a), c, row) &&
                          g.occupied(c, row);
          (in ? hi : lo) = mid;
        }
        r = hi;
        break;
      }
    }
    s.ranges_m[k] = static_cast<float>(r);
  }
  return s;
}

// Integrates (v, omega) exactly into the true pose and the wheel angles each
// wheel (of its own true radius) turns.
struct Chair {
  Pose2 pose{};
  double left_rad{0.0};
  double right_rad{0.0};
  double r_left_m{0.165};
  double r_right_m{0.165};
  double track_m{0.56};
  void drive(double v_mps, double w_rps, double dt_s) {
    const double ds = v_mps * dt_s;
    const double dth = w_rps * dt_s;
    left_rad += (ds - 0.5 * track_m * dth) / r_left_m;
    right_rad += (ds + 0.5 * track_m * dth) / r_right_m;
    if (std::fabs(dth) < 1e-12) {
      pose.x_m += ds * std::cos(pose.theta_rad);
      pose.y_m += ds * std::sin(pose.theta_rad);
    } else {
      const double R = ds / dth;
      pose.x_m += R * (std::sin(pose.theta_rad + dth) - std::sin(pose.theta_rad));
      pose.y_m -= R * (std::cos(pose.theta_rad + dth) - std::cos(pose.theta_rad));
    }
    pose.theta_rad = wrap_angle(pose.theta_rad + dth);
  }
  // The wheel radii the chair reports to the odometry are its *own* true ones;
  // the odometry config may differ (the bias under test).
  void fill(hal::SensorSnapshot& s) const {
    s.wheels[0].position_rad = left_rad;
    s.wheels[1].position_rad = right_rad;
  }
};

inline double pos_err(const Pose2& a, const Pose2& b) { return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m); }
inline double ang_err(const Pose2& a, const Pose2& b) { return std::fabs(wrap_angle(a.theta_rad - b.theta_rad)); }
inline constexpr double kDeg = std::numbers::pi / 180.0;

}  // namespace marca::agents::world_modeller::test
