// Grid refinement of one route leg: A* on the occupancy grid inflated by the
// chair's radius (8-connected, octile heuristic, no corner cutting), then
// line-of-sight shortcutting on the same inflated grid, so every segment of the
// result keeps the radius of clearance. All work buffers are caller-owned and
// sized at configure time (GridWorkspace<MaxCells>); plan() allocates nothing.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "marca/agents/world/world.hpp"

namespace marca::agents::planner {

inline constexpr std::size_t kMaxWaypoints = 16;

struct Waypoint {
  double x_m{0.0};
  double y_m{0.0};
};

struct GridPath {
  std::array<Waypoint, kMaxWaypoints> points{};
  std::uint8_t count{0};
  double length_m{0.0};
};

enum class GridStatus : std::uint8_t {
  kOk,
  kNoGrid,            // configure() was not given a valid grid
  kTooLarge,          // the grid has more cells than the workspace
  kStartOutside,
  kGoalOutside,
  kStartBlocked,      // the start cell itself is an obstacle
  kGoalBlocked,       // the goal is an obstacle or closer than the radius to one
  kNoPath,
  kTooManyWaypoints,  // even shortcut, the path needs more than kMaxWaypoints
};
[[nodiscard]] std::string_view to_string(GridStatus s) noexcept;

// Non-owning view of the work buffers, one entry per cell each.
struct WorkspaceView {
  float* g{nullptr};
  float* f{nullptr};                 // g + heuristic, the heap key (computed once per update)
  std::uint32_t* parent{nullptr};
  std::uint32_t* heap{nullptr};      // open list (binary heap of cell indices); path buffer after
  std::uint32_t* heap_pos{nullptr};  // position of a cell in the heap
  std::uint8_t* state{nullptr};      // 0 new, 1 open, 2 closed
  std::uint8_t* blocked{nullptr};    // inflated obstacle map
  std::size_t capacity{0};
};

template <std::size_t MaxCells>
struct GridWorkspace {
  std::array<float, MaxCells> g{};
  std::array<float, MaxCells> f{};
  std::array<std::uint32_t, MaxCells> parent{};
  std::array<std::uint32_t, MaxCells> heap{};
  std::array<std::uint32_t, MaxCells> heap_pos{};
  std::array<std::uint8_t, MaxCells> state{};
  std::array<std::uint8_t, MaxCells> blocked{};
  [[nodiscard]] WorkspaceView view() noexcept {
    return {g.data(),     f.data(),     parent.data(), heap.data(), heap_pos.data(),
            state.data(), blocked.data(), MaxCells};
  }
};

struct GridCounters {
  std::uint32_t searches{0};
  std::uint32_t failures{0};
  std::uint64_t expansions{0};
};

class GridPlanner {
 public:
  explicit GridPlanner(WorkspaceView ws) noexcept : ws_(ws) {}

  // Inflates the grid's obstacles (occupied and unknown cells) by `radius_m`.
  // Off the RT path; cost O(boundary obstacle cells x radius^2).
  [[nodiscard]] GridStatus configure(const world::GridView& grid, double radius_m) noexcept;
  [[nodiscard]] bool configured() const noexcept { return grid_.valid() && configured_; }

  // Shortest 8-connected path from start to goal (map frame), shortcut by line
  // of sight. The first waypoint is the start, the last the exact goal.
  [[nodiscard]] GridStatus plan(double start_x_m, double start_y_m, double goal_x_m,
                                double goal_y_m, GridPath& out) noexcept;

  [[nodiscard]] bool blocked(std::uint32_t col, std::uint32_t row) const noexcept;
  // Clears the inflated (never the raw) obstacle cells along a segment, one
  // cell wide: a doorway narrower than twice the radius stays passable along
  // its centre line, where the chair lines up with it. Returns cells cleared.
  std::size_t carve(double x0_m, double y0_m, double x1_m, double y1_m) noexcept;
  // True if the straight segment between two map points crosses no inflated cell.
  [[nodiscard]] bool line_of_sight(double x0_m, double y0_m, double x1_m, double y1_m) const noexcept;
  [[nodiscard]] const GridCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const world::GridView& grid() const noexcept { return grid_; }

 private:
  void heap_push(std::uint32_t cell, std::size_t& size) noexcept;
  void heap_sift_up(std::size_t i) noexcept;
  [[nodiscard]] std::uint32_t heap_pop(std::size_t& size) noexcept;
  [[nodiscard]] float f_of(std::uint32_t cell) const noexcept { return ws_.f[cell]; }
  void set_g(std::uint32_t cell, float g) noexcept;
  [[nodiscard]] bool los_cells(double gx0, double gy0, double gx1, double gy1) const noexcept;

  WorkspaceView ws_;
  world::GridView grid_{};
  bool configured_{false};
  std::uint32_t goal_col_{0};
  std::uint32_t goal_row_{0};
  GridCounters counters_{};
};

}  // namespace marca::agents::planner
