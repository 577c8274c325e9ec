// Laser scan simulation: per beam, the nearest of the static hit (grid DDA)
// and the dynamic hit (ODE ray against doors, obstacles and people), plus noise.
#include "marca/sim/laser.hpp"

#include <algorithm>
#include <cmath>

#include "marca/sim/world.hpp"

namespace marca::sim {

std::uint64_t GaussianNoise::next_u64() {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double GaussianNoise::next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // u1 in (0, 1], u2 in [0, 1): 53-bit uniforms.
  const double u1 = (static_cast<double>(next_u64() >> 11) + 1.0) * 0x1.0p-53;
  const double u2 = static_cast<double>(next_u64() >> 11) * 0x1.0p-53;
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(2.0 * M_PI * u2);
  has_spare_ = true;
  return r * std::cos(2.0 * M_PI * u2);
}

Laser::Laser(const LaserParams& params) : params_(params), noise_(params.seed) {
  params_.beam_count = std::min<std::uint16_t>(params_.beam_count, hal::LaserScan::kMaxBeams);
  params_.beam_count = std::max<std::uint16_t>(params_.beam_count, 2);
}

void Laser::scan(const World& world, std::int64_t stamp_ns, hal::LaserScan& out) {
  const Pose2 chair = world.pose();
  const double c = std::cos(chair.theta_rad);
  const double s = std::sin(chair.theta_rad);
  const Point2 origin{chair.x_m + c * params_.mount.x_m - s * params_.mount.y_m,
                      chair.y_m + s * params_.mount.x_m + c * params_.mount.y_m};
  const double heading = chair.theta_rad + params_.mount.theta_rad;
  const double angle_min = -0.5 * params_.fov_rad;
  const double inc = params_.fov_rad / (params_.beam_count - 1);
  const double max_r = params_.range_max_m;

  out.seq = ++seq_;
  out.stamp_ns = stamp_ns;
  out.angle_min_rad = static_cast<float>(angle_min);
  out.angle_increment_rad = static_cast<float>(inc);
  out.range_max_m = static_cast<float>(max_r);
  out.beam_count = params_.beam_count;
  for (std::size_t i = 0; i < params_.beam_count; ++i) {
    const double a = heading + angle_min + static_cast<double>(i) * inc;
    double r = cast_ray_grid(world.grid(), origin, a, max_r);
    r = std::min(r, world.cast_ray_dynamic(origin, a, params_.height_m, r));
    if (r < max_r) {
      if (params_.noise_sigma_m > 0.0) r += params_.noise_sigma_m * noise_.next();
      r = std::clamp(r, params_.range_min_m, max_r - 1e-3);
    }
    out.ranges_m[i] = static_cast<float>(r);
  }
  for (std::size_t i = params_.beam_count; i < hal::LaserScan::kMaxBeams; ++i) out.ranges_m[i] = 0.0f;
}

}  // namespace marca::sim
