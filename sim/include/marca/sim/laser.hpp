// The simulated 2-D laser scanner: 270 degree field of view, range noise from
// a seeded generator, mounted on the chair. Static walls are cast against the
// occupancy grid (DDA), doors, the scenario's obstacles and people against
// their ODE geoms.
#pragma once

#include <cstdint>

#include "marca/hal/sensor_snapshot.hpp"
#include "marca/sim/geometry.hpp"

namespace marca::sim {

class World;

struct LaserParams {
  std::uint16_t beam_count{541};         // <= hal::LaserScan::kMaxBeams
  double fov_rad{4.71238898038469};      // 270 degrees, centred on the mount's x axis
  double rate_hz{10.0};
  double range_max_m{20.0};
  double range_min_m{0.05};
  double noise_sigma_m{0.01};            // Gaussian range noise; 0 = exact
  Pose2 mount{0.45, 0.0, 0.0};           // in the chair frame (front edge of the seat base)
  double height_m{0.30};                 // beam plane above the floor
  std::uint64_t seed{1};
};

// Deterministic normal variates (splitmix64 + Box-Muller): the same seed gives
// the same noise on every platform, unlike std::normal_distribution.
class GaussianNoise {
 public:
  explicit GaussianNoise(std::uint64_t seed) : state_(seed) {}
  double next();  // N(0, 1)
 private:
  std::uint64_t next_u64();
  std::uint64_t state_;
  double spare_{0.0};
  bool has_spare_{false};
};

class Laser {
 public:
  explicit Laser(const LaserParams& params = {});

  // Casts one scan from the chair's current pose in `world`. `stamp_ns` is
  // the simulated time of the scan. Beams that hit nothing read range_max_m.
  void scan(const World& world, std::int64_t stamp_ns, hal::LaserScan& out);

  [[nodiscard]] const LaserParams& params() const { return params_; }
  [[nodiscard]] std::int64_t period_ns() const { return static_cast<std::int64_t>(1e9 / params_.rate_hz); }

 private:
  LaserParams params_;
  GaussianNoise noise_;
  std::uint32_t seq_{0};
};

}  // namespace marca::sim
