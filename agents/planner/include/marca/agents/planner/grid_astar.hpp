// Grid refinement of one route leg on a footprint-aware costmap (docs/planner.md):
//
//  * the costmap: an exact Euclidean distance transform of the map (occupied
//    and, by default, unknown cells are obstacles), sampled on a planning grid
//    that may be coarser than the map (an integer multiple of its cell). A cell
//    is lethal where the chair's axle would be closer than the inscribed radius
//    (its half width plus a margin) to an obstacle; the cost then decays out to
//    the inflation radius, so a path keeps to the middle of a passage (Nav2's
//    inflation layer: lethal, inscribed and circumscribed bands);
//  * A* over the planning grid (8-connected, octile heuristic, edge cost
//    step x (1 + weight x cost / 253), no corner cutting), then line-of-sight
//    shortcuts that never pass nearer the walls than the search did;
//  * the oriented footprint (1.1 x 0.7 m about the axle by default) checked at
//    every turn of the result: the chair turns on the spot there, so the whole
//    rectangle must fit at the incoming heading and its outline sweep clear of
//    the map to the outgoing one. A turn that does not fit is moved to the
//    nearest spot nearby where it does; where there is none the plan is
//    refused with the place it failed (kNoTurnRoom).
//
// All work buffers are caller-owned and sized before start (GridWorkspace<N>
// or PlannerBuffers); configure() and plan() allocate nothing.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string_view>

#include "marca/agents/world/world.hpp"

namespace marca::agents::planner {

inline constexpr std::size_t kMaxWaypoints = 32;

struct Waypoint {
  double x_m{0.0};
  double y_m{0.0};
};

struct GridPath {
  std::array<Waypoint, kMaxWaypoints> points{};
  std::uint8_t count{0};
  double length_m{0.0};
  bool through_unknown{false};  // plan(..., allow_unknown) crossed unmapped cells
  double min_clearance_m{0.0};  // of the axle along the result, from the distance transform
};

enum class GridStatus : std::uint8_t {
  kOk,
  kNoGrid,    // configure() was not given a valid grid
  kTooLarge,  // the grid has more cells than the workspace
  kStartOutside,
  kGoalOutside,
  kStartBlocked,  // the start cell itself is an obstacle
  kGoalBlocked,   // the goal is an obstacle or closer than the inscribed radius to one
  kNoPath,
  kTooManyWaypoints,  // even shortcut, the path needs more than kMaxWaypoints
  kNoTurnRoom,        // a turn of the path has no room for the footprint (turn_x/y_m())
};
[[nodiscard]] std::string_view to_string(GridStatus s) noexcept;

// The chair's outline about its axle (the point that follows the path).
struct Footprint {
  double front_m{0.80};  // axle to the front edge (footrests)
  double rear_m{0.30};   // axle to the rear edge
  double half_width_m{0.35};
  [[nodiscard]] double circumscribed_m() const noexcept;
};

struct CostmapConfig {
  double cell_m{0.0};  // planning cell; 0: the map's. Rounded to a multiple of it
  Footprint footprint{};
  double lethal_margin_m{0.03};  // inscribed radius = half width + this
  double inflation_m{1.20};      // the cost is 0 from here on
  double cost_decay_per_m{3.0};  // cost = 253 exp(-decay (clearance - inscribed))
  double cost_weight{2.0};       // edge cost factor at cost 253
  double turn_margin_m{0.03};    // clearance of the footprint's outline in a turn
  double turn_search_m{0.50};    // how far a turn may move to find room
  bool check_turns{true};
  [[nodiscard]] double inscribed_m() const noexcept {
    return footprint.half_width_m + lethal_margin_m;
  }
};

// Non-owning view of the work buffers. `plan_cells`: one entry per planning
// cell; `map_cells`: one per map cell.
struct WorkspaceView {
  float* g{nullptr};  // also the distance transform's scratch
  float* f{nullptr};  // the heap's keys (g + heuristic), by heap position
  std::uint32_t* parent{nullptr};
  std::uint32_t* heap{nullptr};      // open list (binary heap of cell indices); path buffer after
  std::uint32_t* heap_pos{nullptr};  // position of a cell in the heap
  std::uint8_t* state{nullptr};      // 0 new, 1 open, 2 closed
  std::uint8_t* cost{nullptr};       // the costmap: 0 free .. 253, 254 carved, 255 lethal
  std::uint8_t* cost_unknown{nullptr};  // the same with unknown cells passable (may be null)
  float* dist{nullptr};                 // map cells: metres to the nearest obstacle cell centre
  std::size_t plan_capacity{0};
  std::size_t map_capacity{0};
  std::size_t scratch_capacity{
      0};  // entries of g, f and parent: >= max(width, height) + 1 of the map
};

// Bytes a workspace needs per planning cell and per map cell (docs/planner.md).
inline constexpr std::size_t kBytesPerPlanCell = 4 * 5 + 1 + 1 + 1;
inline constexpr std::size_t kBytesPerMapCell = 4;

// The planning grid's size for a map (the factor is cell_m / resolution, rounded, >= 1).
struct PlanGridSize {
  std::uint32_t factor{1};
  std::uint32_t width{0};
  std::uint32_t height{0};
  [[nodiscard]] std::size_t cells() const noexcept {
    return static_cast<std::size_t>(width) * height;
  }
};
[[nodiscard]] PlanGridSize plan_grid_size(const world::GridView& map, double cell_m) noexcept;

// Compile-time workspace (tests, small fixed maps): MaxCells map cells, planned at the map's cell.
template <std::size_t MaxCells>
struct GridWorkspace {
  std::array<float, MaxCells + 1> g{};
  std::array<float, MaxCells + 1> f{};
  std::array<std::uint32_t, MaxCells + 1> parent{};
  std::array<std::uint32_t, MaxCells> heap{};
  std::array<std::uint32_t, MaxCells> heap_pos{};
  std::array<std::uint8_t, MaxCells> state{};
  std::array<std::uint8_t, MaxCells> cost{};
  std::array<std::uint8_t, MaxCells> cost_unknown{};
  std::array<float, MaxCells> dist{};
  [[nodiscard]] WorkspaceView view() noexcept {
    return {g.data(),        f.data(),     parent.data(), heap.data(),
            heap_pos.data(), state.data(), cost.data(),   cost_unknown.data(),
            dist.data(),     MaxCells,     MaxCells,      MaxCells + 1};
  }
};

// Run-time workspace: allocated once at start-up for a map (never after start).
class PlannerBuffers {
 public:
  PlannerBuffers() = default;
  // False when the allocation failed (nothing is held then).
  // `longest_side`: the map's larger dimension in cells (the distance transform's scratch).
  [[nodiscard]] bool allocate(std::size_t plan_cells, std::size_t map_cells,
                              std::size_t longest_side) noexcept;
  [[nodiscard]] WorkspaceView view() noexcept;
  [[nodiscard]] std::size_t bytes() const noexcept {
    return plan_cells_ * kBytesPerPlanCell + map_cells_ * kBytesPerMapCell;
  }

 private:
  std::size_t plan_cells_{0};
  std::size_t map_cells_{0};
  std::size_t scratch_{0};
  std::unique_ptr<float[]> g_, f_, dist_;
  std::unique_ptr<std::uint32_t[]> parent_, heap_, heap_pos_;
  std::unique_ptr<std::uint8_t[]> state_, cost_, cost_unknown_;
};

struct GridCounters {
  std::uint32_t searches{0};
  std::uint32_t failures{0};
  std::uint64_t expansions{0};
  std::uint32_t turns_checked{0};
  std::uint32_t turns_moved{0};  // a turn moved to where the footprint fits
};

class GridPlanner {
 public:
  explicit GridPlanner(WorkspaceView ws) noexcept : ws_(ws) {}

  // Builds the costmap. Off the RT path; O(map cells).
  [[nodiscard]] GridStatus configure(const world::GridView& grid,
                                     const CostmapConfig& cfg) noexcept;
  // A round chair of `radius_m`, planned at the map's cell, no turn checks.
  [[nodiscard]] GridStatus configure(const world::GridView& grid, double radius_m) noexcept;
  [[nodiscard]] bool configured() const noexcept { return grid_.valid() && configured_; }

  // Cheapest 8-connected path from start to goal (map frame), shortcut by line
  // of sight, its turns checked for the footprint. The first waypoint is the
  // start, the last the exact goal. `allow_unknown`: unknown cells are
  // passable (at a high cost); the result says whether it crossed any.
  [[nodiscard]] GridStatus plan(double start_x_m, double start_y_m, double goal_x_m,
                                double goal_y_m, GridPath& out,
                                bool allow_unknown = false) noexcept;

  // Planning cell is lethal (or off the grid).
  [[nodiscard]] bool blocked(std::uint32_t col, std::uint32_t row) const noexcept;
  // The map point's planning cell is lethal (or off the grid).
  [[nodiscard]] bool blocked_at(double x_m, double y_m) const noexcept;
  // Clearance of a map point to the nearest obstacle cell (the distance
  // transform, minus half a map cell); 0 outside the map.
  [[nodiscard]] double clearance_m(double x_m, double y_m) const noexcept;
  // Lowers lethal (never obstacle) planning cells along a segment to "carved", one
  // cell wide: a doorway narrower than the chair plus margins stays passable
  // along its centre line, where the chair lines up with it. Returns cells lowered.
  std::size_t carve(double x0_m, double y0_m, double x1_m, double y1_m) noexcept;
  // The local layer: a spot the laser found blocked (a person, a cart left in
  // a doorway) of `radius_m`, made lethal out to that plus the inscribed radius, over the static
  // costmap until clear_marks(). False when the layer is full (nothing marked then).
  bool mark_blocked(double x_m, double y_m, double radius_m) noexcept;
  void clear_marks() noexcept;
  [[nodiscard]] std::size_t marked_cells() const noexcept { return marks_; }
  // True if the straight segment between two map points crosses no lethal cell.
  [[nodiscard]] bool line_of_sight(double x0_m, double y0_m, double x1_m,
                                   double y1_m) const noexcept;
  // Does the footprint fit at this pose (map frame)?
  [[nodiscard]] bool footprint_fits(double x_m, double y_m, double theta_rad) const noexcept;
  // Can it turn on the spot here from one heading to the other (shorter way)?
  [[nodiscard]] bool turn_fits(double x_m, double y_m, double from_rad,
                               double to_rad) const noexcept;

  // For Boost.Graph's peer in marca-bench: the same edge cost and heuristic.
  [[nodiscard]] float step_cost(std::uint32_t from, std::uint32_t to, bool diagonal) const noexcept;
  [[nodiscard]] const PlanGridSize& plan_grid() const noexcept { return pg_; }
  [[nodiscard]] std::uint8_t cost(std::uint32_t cell) const noexcept { return ws_.cost[cell]; }

  [[nodiscard]] const GridCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const world::GridView& grid() const noexcept { return grid_; }
  [[nodiscard]] const CostmapConfig& config() const noexcept { return cfg_; }
  // Where the last kNoTurnRoom happened.
  [[nodiscard]] double turn_x_m() const noexcept { return turn_x_m_; }
  [[nodiscard]] double turn_y_m() const noexcept { return turn_y_m_; }

  static constexpr std::uint8_t kLethal = 255;
  static constexpr std::uint8_t kCarved = 254;

 private:
  void distance_transform(bool unknown_is_obstacle) noexcept;
  void fill_costs(std::uint8_t* out, bool unknown_is_obstacle) noexcept;
  [[nodiscard]] bool map_obstacle(std::size_t idx, bool unknown_is_obstacle) const noexcept;
  [[nodiscard]] bool to_pcell(double x_m, double y_m, std::uint32_t& col,
                              std::uint32_t& row) const noexcept;
  void to_pgrid(double x_m, double y_m, double& gx, double& gy) const noexcept;
  void pcell_centre(std::uint32_t cell, double& x_m, double& y_m) const noexcept;
  void heap_push(std::uint32_t cell, float key, std::size_t& size) noexcept;
  void heap_sift_up(std::size_t i, std::uint32_t cell, float key) noexcept;
  [[nodiscard]] std::uint32_t heap_pop(std::size_t& size) noexcept;
  [[nodiscard]] float key_of(std::uint32_t cell, float g) const noexcept;
  [[nodiscard]] bool los_cells(const std::uint8_t* cost, double gx0, double gy0, double gx1,
                               double gy1, std::uint8_t max_cost) const noexcept;
  [[nodiscard]] GridStatus check_turns(GridPath& out) noexcept;

  WorkspaceView ws_;
  world::GridView grid_{};
  CostmapConfig cfg_{};
  PlanGridSize pg_{};
  bool configured_{false};
  std::uint8_t turn_cost_{0};  // cost at the circumscribed radius: shortcuts may use cells up to it
  std::uint32_t goal_col_{0};
  std::uint32_t goal_row_{0};
  double turn_x_m_{0.0};
  double turn_y_m_{0.0};
  const std::uint8_t* search_cost_{nullptr};
  GridCounters counters_{};
  static constexpr std::size_t kMarkCells = 2048;
  std::array<std::uint32_t, kMarkCells> mark_cell_{};
  std::array<std::uint8_t, kMarkCells> mark_old_{};
  std::array<std::uint8_t, kMarkCells> mark_old_unknown_{};
  std::size_t marks_{0};
};

}  // namespace marca::agents::planner
