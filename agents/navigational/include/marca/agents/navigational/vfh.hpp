// VFH+ local obstacle avoidance (Ulrich & Borenstein, ICRA 1998), written for a
// single LaserScan: polar histogram with obstacles enlarged by the chair's
// radius, binary histogram with hysteresis, masked by the turning circles the
// current speed allows, candidate directions from the free valleys, and the
// goal/current/previous cost. When the full enlargement closes every way
// toward the goal, a second histogram with the chair's bare half width (the
// narrow-passage fallback) finds doorways and drives them slowly. Plain
// class, no heap; docs/navigation.md.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "marca/hal/sensor_snapshot.hpp"

namespace marca::agents::navigational {

inline constexpr std::size_t kVfhSectors = 72;  // 5 degrees each

struct VfhConfig {
  double laser_x_m{0.45};       // laser ahead of the axle
  double center_x_m{0.25};      // the circle VFH+ treats as the chair: its centre ahead of the axle
  double robot_radius_m{0.45};  // half the 0.70 m width plus slack for the length in a turn
  double safety_m{0.10};        // d_s: enlargement beyond the radius
  double d_max_m{3.0};          // active window radius
  // Magnitude of a return at distance d is m = d_max - d (certainty 1, a = b*d_max, b = 1);
  // a sector holds the largest m among the returns it covers.
  double tau_high{1.6};         // m above: blocked (returns closer than 1.4 m)
  double tau_low{1.0};          // m below: free (returns farther than 2.0 m)
  double fov_half_rad{2.18};    // sectors beyond +-125 deg are unseen: blocked
  std::size_t wide_valley{16};  // s_max: wider valleys give two or three candidates
  double mu_goal{5.0};
  double mu_heading{2.0};
  double mu_previous{2.0};
  double omega_max_rad_s{0.8};  // turning circles for the mask: r = v / omega_max
  double v_max_mps{0.8};
  double k_omega{1.2};          // omega = k * direction
  double min_range_m{0.03};
  // Narrow-passage fallback: a second histogram enlarged by only this much
  // (half the 0.70 m width plus 5 cm; 0 turns the fallback off). It is used
  // when its best direction is at least `narrow_gain_rad` nearer the goal
  // than the full enlargement's (or the full one has none), and then the
  // chair drives at most `narrow_v_max_mps`. With r_rs = 0.55 m a 1.0 m door
  // is closed to VFH+ and a 1.2 m door leaves 0.1 m; with 0.40 m both are open.
  // The fallback passes narrow places on the way, it does not sidestep into
  // them: its choice must also lie within `narrow_max_goal_gap_rad` of the
  // goal (else a person ahead in a corridor sent the chair into a side door).
  double narrow_radius_m{0.40};
  double narrow_gain_rad{0.35};  // 20 deg
  double narrow_max_goal_gap_rad{1.2};  // 69 deg
  double narrow_v_max_mps{0.25};
};

struct VfhResult {
  bool ok{false};              // a free direction exists
  double direction_rad{0.0};   // chosen direction, chair frame (0 ahead, CCW +)
  double v_mps{0.0};
  double omega_rad_s{0.0};
  std::uint8_t valleys{0};
  std::uint8_t candidates{0};
  bool narrow{false};          // the narrow-passage fallback chose
};

class VfhPlus {
 public:
  VfhPlus() noexcept = default;
  explicit VfhPlus(const VfhConfig& cfg) noexcept : cfg_(cfg) {}
  void configure(const VfhConfig& cfg) noexcept { cfg_ = cfg; }
  [[nodiscard]] const VfhConfig& config() const noexcept { return cfg_; }
  void reset() noexcept;

  // `goal_rad`: direction of the target in the chair frame; `speed_mps`: the
  // measured forward speed (sets the turning circles of the mask).
  [[nodiscard]] VfhResult step(const hal::LaserScan& scan, double goal_rad, double speed_mps) noexcept;

  // Inspection (tests, docs): the last histograms, sector k centred at
  // -pi + (k + 0.5) * 5 deg.
  [[nodiscard]] const std::array<double, kVfhSectors>& polar() const noexcept { return wide_.polar; }
  [[nodiscard]] const std::array<bool, kVfhSectors>& binary() const noexcept { return wide_.binary; }
  [[nodiscard]] const std::array<bool, kVfhSectors>& masked() const noexcept { return wide_.masked; }
  [[nodiscard]] const std::array<bool, kVfhSectors>& narrow_masked() const noexcept { return narrow_.masked; }
  [[nodiscard]] static double sector_angle(std::size_t k) noexcept;
  [[nodiscard]] static std::size_t sector_of(double angle_rad) noexcept;

 private:
  struct Histogram {
    std::array<double, kVfhSectors> polar{};
    std::array<bool, kVfhSectors> binary{};  // true = blocked (kept for the hysteresis)
    std::array<bool, kVfhSectors> masked{};  // true = blocked
  };
  struct Choice {
    bool ok{false};
    double direction_rad{0.0};
    std::size_t sector{0};
    double goal_gap_rad{0.0};  // |direction - goal|
    std::uint8_t valleys{0};
    std::uint8_t candidates{0};
  };
  void build(const hal::LaserScan& scan, double r_rs, double slack_rad, double speed_mps,
             Histogram& h) const noexcept;
  [[nodiscard]] Choice choose(const Histogram& h, double goal_rad) const noexcept;

  VfhConfig cfg_{};
  Histogram wide_{};
  Histogram narrow_{};
  double previous_rad_{0.0};
};

}  // namespace marca::agents::navigational
