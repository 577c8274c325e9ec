// The Navigational Agent's five state factors (paper, Section 4): unexpected
// obstacle O, local minimum LM, critical obstacle CO (yes/no), robot energy RE
// and human energy HE (low/medium/high), computed from the sensors each step
// with documented thresholds. The Smart Selector decides on them (today the
// intuitive rule, Q-learning next); docs/navigation.md lists every threshold.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "marca/agents/cas/selector.hpp"
#include "marca/agents/navigational/pure_pursuit.hpp"
#include "marca/agents/world/world.hpp"
#include "marca/hal/sensor_snapshot.hpp"

namespace marca::agents::navigational {

inline constexpr std::size_t kMaxCriticalDoors = 16;
inline constexpr std::size_t kHeBuckets = 6;

enum class Level : std::uint8_t { kLow = 0, kMedium = 1, kHigh = 2 };
[[nodiscard]] const char* to_string(Level l) noexcept;

struct DoorSegment {
  Point2 a{};
  Point2 b{};
};

struct FactorConfig {
  double laser_x_m{0.45};
  double min_range_m{0.03};
  // O: a return within this corridor toward the target, closer than this,
  // that the map does not explain (no occupied cell within map_tolerance_m of
  // where it hit). Without a map every return there counts.
  const world::GridView* map{nullptr};
  double map_tolerance_m{0.15};
  double obstacle_corridor_half_m{0.45};
  double obstacle_distance_m{1.5};
  // LM: no 0.2 m of progress along the route to the subgoal for 8 s.
  double progress_m{0.2};
  std::int64_t local_minimum_ms{8000};
  // CO: a critical door within 2.5 m ahead whose span the laser sees closed.
  std::array<DoorSegment, kMaxCriticalDoors> critical_doors{};
  std::size_t critical_door_count{0};
  double critical_ahead_m{2.5};
  double closed_tolerance_m{0.15};   // a beam ending this close to the door line hits it
  double closed_fraction{0.7};       // this share of the span's beams hit: closed
  // RE from the BMS state of charge.
  double re_low_pct{20.0};
  double re_high_pct{50.0};
  // HE from actuations and person alerts over 60 s (6 buckets of 10 s):
  // effort = actuations + 5 * alerts per minute.
  std::int64_t he_bucket_ms{10'000};
  double alert_weight{5.0};
  double he_medium_effort{10.0};     // at or above: medium
  double he_low_effort{30.0};        // at or above: low (tired)
  float stick_on{0.2f};              // actuation: |stick| rises above this ...
  float stick_off{0.1f};             // ... after having been below this
};

struct FactorValues {
  bool obstacle{false};
  bool local_minimum{false};
  bool critical_obstacle{false};
  Level robot_energy{Level::kHigh};
  Level human_energy{Level::kHigh};
  double nearest_in_corridor_m{1e9};
  double effort_per_min{0.0};
  [[nodiscard]] cas::SelectorState state() const noexcept;
};

class NavFactors {
 public:
  // Two constructors, not a defaulted argument: GCC 12 takes the default
  // argument's temporary for uninitialised where a NavShared is built inline.
  NavFactors() noexcept = default;
  explicit NavFactors(const FactorConfig& cfg) noexcept : cfg_(cfg) {}
  void configure(const FactorConfig& cfg) noexcept { cfg_ = cfg; }
  [[nodiscard]] const FactorConfig& config() const noexcept { return cfg_; }

  // New subgoal: the local-minimum clock restarts.
  void new_goal(const Point2& goal, std::int64_t now_ms) noexcept;
  // A new request for the same subgoal: the progress clock restarts too.
  void restart_progress(std::int64_t now_ms) noexcept;
  // How long the chair has made no progress_m of progress (0 without a goal).
  [[nodiscard]] std::int64_t no_progress_ms(std::int64_t now_ms) const noexcept {
    return have_goal_ ? now_ms - best_ms_ : 0;
  }
  // `target`: the point the chair is heading for (lookahead or goal), world frame.
  // `person_alerts`: the Sentry's running count of alerts the person raised.
  // `remaining_m`: what is left of the route to the goal (negative: the
  // straight-line distance counts), the local-minimum factor's progress measure.
  const FactorValues& update(const hal::SensorSnapshot& s, const Pose2& pose, const Point2& target,
                             std::uint32_t person_alerts, std::int64_t now_ms, double remaining_m = -1.0) noexcept;
  [[nodiscard]] const FactorValues& values() const noexcept { return values_; }

  // Pieces, for the tests.
  [[nodiscard]] double corridor_distance_m(const hal::LaserScan& scan, double direction_rad) const noexcept;
  // The same, counting only returns the map does not explain (pose: map frame).
  [[nodiscard]] double unexpected_distance_m(const hal::LaserScan& scan, const Pose2& pose,
                                             double direction_rad) const noexcept;
  // A map-frame point lies on (or within the tolerance of) known geometry.
  [[nodiscard]] bool on_map(double x_m, double y_m) const noexcept;
  [[nodiscard]] bool door_closed(const hal::LaserScan& scan, const Pose2& pose, const DoorSegment& d) const noexcept;

 private:
  // Nearest return ahead in the corridor toward direction_rad; with a pose,
  // only returns the map does not explain.
  [[nodiscard]] double corridor_scan_m(const hal::LaserScan& scan, const Pose2* pose,
                                       double direction_rad) const noexcept;
  void update_human(const hal::JoystickState& j, std::uint32_t person_alerts, std::int64_t now_ms) noexcept;

  FactorConfig cfg_{};
  FactorValues values_{};
  Point2 goal_{};
  bool have_goal_{false};
  double best_distance_m_{1e9};
  std::int64_t best_ms_{0};
  // HE window.
  std::array<std::uint16_t, kHeBuckets> actuations_{};
  std::array<std::uint16_t, kHeBuckets> alerts_{};
  std::int64_t bucket_start_ms_{0};
  std::size_t bucket_{0};
  std::size_t buckets_seen_{0};
  bool stick_active_{false};
  bool have_alerts_{false};
  std::uint32_t last_alerts_{0};
};

}  // namespace marca::agents::navigational
