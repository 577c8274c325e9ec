// Pure-pursuit path tracker: follows a bounded list of waypoints with a
// speed-dependent lookahead and schedules the speed on the curvature and on
// the distance left. Plain class, no heap; docs/navigation.md.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace marca::agents::navigational {

inline constexpr std::size_t kMaxWaypoints = 256;

struct Point2 {
  double x_m{0.0};
  double y_m{0.0};
};
struct Pose2 {
  double x_m{0.0};
  double y_m{0.0};
  double theta_rad{0.0};
};

[[nodiscard]] double wrap_pi(double a) noexcept;
// A world point in the chair frame of `pose`.
[[nodiscard]] Point2 to_chair(const Pose2& pose, const Point2& world) noexcept;

struct PursuitConfig {
  double lookahead_min_m{0.6};
  double lookahead_max_m{1.5};
  double lookahead_per_mps{0.8};  // L = clamp(min + k * v, min, max)
  double v_max_mps{0.8};
  double k_curvature{1.5};        // v = v_max / (1 + k * |kappa|)
  double arrive_decel_mps2{0.4};  // v <= sqrt(2 a d_goal): arrive without overshoot
  double v_min_mps{0.08};         // floor while not yet arrived
  double omega_max_rad_s{0.8};
  double goal_tolerance_m{0.15};
  // Sharp corners (a turn of more than corner_rad between two segments, such
  // as the square-on approach of a doorway) are not cut: the lookahead stops
  // at the corner until the chair is within corner_reach_m of it, and a heading
  // error above turn_in_place_rad turns the chair on the spot. A 1.1 m chair
  // that cuts a corner sweeps its footrests into the frame.
  double corner_rad{0.8};
  double corner_reach_m{0.25};
  double turn_in_place_rad{0.2};
};

struct PursuitOutput {
  double v_mps{0.0};
  double omega_rad_s{0.0};
  bool done{false};
  Point2 lookahead{};       // world frame
  double curvature{0.0};
  double distance_to_goal_m{0.0};
  // Distance to the sharp corner the lookahead stopped at (-1: none ahead
  // within the lookahead). The reactive unit slows for it as pursuit does.
  double corner_m{-1.0};
};

class PurePursuit {
 public:
  PurePursuit() noexcept = default;
  explicit PurePursuit(const PursuitConfig& cfg) noexcept : cfg_(cfg) {}
  void configure(const PursuitConfig& cfg) noexcept { cfg_ = cfg; }
  [[nodiscard]] const PursuitConfig& config() const noexcept { return cfg_; }

  // False when the path is empty or longer than kMaxWaypoints (nothing kept).
  [[nodiscard]] bool set_path(std::span<const Point2> waypoints) noexcept;
  [[nodiscard]] std::size_t size() const noexcept { return count_; }
  [[nodiscard]] std::size_t segment() const noexcept { return segment_; }
  [[nodiscard]] Point2 goal() const noexcept { return count_ ? path_[count_ - 1] : Point2{}; }
  // After a detour: continue from the path segment nearest to `p` (never backwards).
  void rejoin(const Point2& p) noexcept;

  [[nodiscard]] PursuitOutput step(const Pose2& pose, double speed_mps) noexcept;

 private:
  PursuitConfig cfg_{};
  std::array<Point2, kMaxWaypoints> path_{};
  std::size_t count_{0};
  std::size_t segment_{0};
};

}  // namespace marca::agents::navigational
