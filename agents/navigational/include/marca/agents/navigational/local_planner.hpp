// The local planner: a small costmap around the chair, built from the static
// map and the current laser scan, rebuilt on every replan (so what moved away
// is gone from it, and what stepped in is there), and the same footprint-aware
// search the Planner uses (planner::GridPlanner) from the chair to the route
// beyond the obstacle. The units follow its path, slowly near what the map
// does not have (a person, a cart), where the footprint fits; where nothing
// fits it says so, and the chair asks (NavConfig::excuse_*).
//
// Every buffer is inline and sized at compile time: 6 m x 6 m at 5 cm
// (14 400 cells, about 0.4 MB with the search's workspace). plan() allocates
// nothing and is bounded by the window: about a millisecond per replan on the
// loop, once every NavConfig::local_replan_ms at most.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "marca/agents/navigational/pure_pursuit.hpp"
#include "marca/agents/planner/grid_astar.hpp"
#include "marca/agents/world/world.hpp"
#include "marca/hal/sensor_snapshot.hpp"

namespace marca::agents::navigational {

inline constexpr std::uint32_t kLocalSide = 120;  // cells a side
inline constexpr std::size_t kLocalCells = std::size_t{kLocalSide} * kLocalSide;
inline constexpr std::size_t kLocalPath = planner::kMaxWaypoints;

struct LocalPlannerConfig {
  double cell_m{0.05};         // the window is kLocalSide cells of this a side
  double laser_x_m{0.45};      // the laser ahead of the axle
  double rejoin_ahead_m{3.0};  // the local goal: this far along the route beyond the chair
  planner::CostmapConfig costmap{};
};

struct LocalPath {
  std::array<Point2, kLocalPath> points{};
  std::size_t count{0};
  double length_m{0.0};
  double min_clearance_m{0.0};
};

class LocalPlanner {
 public:
  LocalPlanner() noexcept = default;
  void configure(const LocalPlannerConfig& cfg) noexcept { cfg_ = cfg; }
  [[nodiscard]] const LocalPlannerConfig& config() const noexcept { return cfg_; }

  // Plans from the chair to the route's point rejoin_ahead_m beyond its
  // projection (or the route's end, or where the route leaves the window).
  // `map` may be null (the scan alone). The result's last point is on the route.
  // `out` holding a path from the last call (count > 0): it is kept while it
  // is still clear in the new window (so the chair does not swap sides of a
  // person at every replan); `replanned` says which happened.
  [[nodiscard]] planner::GridStatus plan(const world::GridView* map, const hal::LaserScan& scan,
                                         const Pose2& pose, const Point2* route,
                                         std::size_t route_count, LocalPath& out,
                                         bool* replanned = nullptr) noexcept;
  [[nodiscard]] std::uint32_t plans() const noexcept { return plans_; }
  // The last window (row 0 = south), for pictures and tests.
  [[nodiscard]] const std::array<std::int8_t, kLocalCells>& window() const noexcept {
    return cells_;
  }
  [[nodiscard]] std::uint32_t failures() const noexcept { return failures_; }

 private:
  LocalPlannerConfig cfg_{};
  std::array<std::int8_t, kLocalCells> cells_{};
  planner::GridWorkspace<kLocalCells> ws_{};
  planner::GridPlanner planner_{ws_.view()};
  planner::GridPath path_{};
  std::uint32_t plans_{0};
  std::uint32_t failures_{0};
};

}  // namespace marca::agents::navigational
