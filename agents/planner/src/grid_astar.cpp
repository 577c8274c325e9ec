// A* with an indexed binary heap (decrease-key, so the open list never holds
// more than one entry per cell and fits the preallocated buffer exactly).
#include "marca/agents/planner/grid_astar.hpp"

#include <algorithm>
#include <cmath>

namespace marca::agents::planner {
namespace {
constexpr float kSqrt2 = 1.41421356F;
constexpr std::uint32_t kNone = 0xFFFFFFFFU;
constexpr std::uint8_t kNew = 0, kOpen = 1, kClosed = 2;

bool raw_obstacle(std::int8_t v) noexcept {
  return v == world::GridView::kUnknown || v >= world::GridView::kOccupiedThreshold;
}
float octile(std::uint32_t c0, std::uint32_t r0, std::uint32_t c1, std::uint32_t r1) noexcept {
  const float dx = static_cast<float>(c0 > c1 ? c0 - c1 : c1 - c0);
  const float dy = static_cast<float>(r0 > r1 ? r0 - r1 : r1 - r0);
  return std::max(dx, dy) + (kSqrt2 - 1.0F) * std::min(dx, dy);
}
}  // namespace

std::string_view to_string(GridStatus s) noexcept {
  switch (s) {
    case GridStatus::kOk: return "ok";
    case GridStatus::kNoGrid: return "no grid";
    case GridStatus::kTooLarge: return "grid larger than the planner workspace";
    case GridStatus::kStartOutside: return "start outside the grid";
    case GridStatus::kGoalOutside: return "goal outside the grid";
    case GridStatus::kStartBlocked: return "start cell is an obstacle";
    case GridStatus::kGoalBlocked: return "goal within the chair radius of an obstacle";
    case GridStatus::kNoPath: return "no grid path";
    case GridStatus::kTooManyWaypoints: return "path needs too many waypoints";
  }
  return "unknown";
}

std::size_t GridPlanner::carve(double x0_m, double y0_m, double x1_m, double y1_m) noexcept {
  if (!configured()) return 0;
  const double len = std::hypot(x1_m - x0_m, y1_m - y0_m);
  const auto steps = static_cast<std::size_t>(std::ceil(len / (grid_.resolution_m * 0.5))) + 1U;
  std::size_t cleared = 0;
  for (std::size_t k = 0; k <= steps && k <= 4096U; ++k) {
    const double t = static_cast<double>(k) / static_cast<double>(steps);
    std::uint32_t col = 0;
    std::uint32_t row = 0;
    if (!grid_.to_cell(x0_m + t * (x1_m - x0_m), y0_m + t * (y1_m - y0_m), col, row)) continue;
    const std::size_t idx = static_cast<std::size_t>(row) * grid_.width + col;
    if (ws_.blocked[idx] != 0 && !raw_obstacle(grid_.cells[idx])) {
      ws_.blocked[idx] = 0;
      ++cleared;
    }
  }
  return cleared;
}

GridStatus GridPlanner::configure(const world::GridView& grid, double radius_m) noexcept {
  configured_ = false;
  grid_ = grid;
  if (!grid.valid()) return GridStatus::kNoGrid;
  if (grid.size() > ws_.capacity) return GridStatus::kTooLarge;
  const std::size_t n = grid.size();
  std::fill_n(ws_.blocked, n, std::uint8_t{0});
  const double r_cells = std::max(0.0, radius_m) / grid.resolution_m;
  const auto r = static_cast<std::int64_t>(std::ceil(r_cells));
  const double r2 = r_cells * r_cells;
  const auto w = static_cast<std::int64_t>(grid.width);
  const auto h = static_cast<std::int64_t>(grid.height);
  for (std::int64_t row = 0; row < h; ++row) {
    for (std::int64_t col = 0; col < w; ++col) {
      const auto idx = static_cast<std::size_t>(row * w + col);
      if (!raw_obstacle(grid.cells[idx])) continue;
      ws_.blocked[idx] = 1;
      // Only obstacle cells with a free 4-neighbour can be the nearest obstacle
      // of a free cell: stamping them alone inflates the same set, faster.
      bool boundary = false;
      if (col > 0 && !raw_obstacle(grid.cells[idx - 1])) boundary = true;
      if (col + 1 < w && !raw_obstacle(grid.cells[idx + 1])) boundary = true;
      if (row > 0 && !raw_obstacle(grid.cells[idx - static_cast<std::size_t>(w)])) boundary = true;
      if (row + 1 < h && !raw_obstacle(grid.cells[idx + static_cast<std::size_t>(w)])) boundary = true;
      if (!boundary || r == 0) continue;
      for (std::int64_t dy = -r; dy <= r; ++dy) {
        const std::int64_t rr = row + dy;
        if (rr < 0 || rr >= h) continue;
        for (std::int64_t dx = -r; dx <= r; ++dx) {
          const std::int64_t cc = col + dx;
          if (cc < 0 || cc >= w) continue;
          if (static_cast<double>(dx * dx + dy * dy) > r2) continue;
          ws_.blocked[static_cast<std::size_t>(rr * w + cc)] = 1;
        }
      }
    }
  }
  configured_ = true;
  return GridStatus::kOk;
}

bool GridPlanner::blocked(std::uint32_t col, std::uint32_t row) const noexcept {
  if (!configured() || col >= grid_.width || row >= grid_.height) return true;
  return ws_.blocked[static_cast<std::size_t>(row) * grid_.width + col] != 0;
}

bool GridPlanner::los_cells(double gx0, double gy0, double gx1, double gy1) const noexcept {
  // Samples every quarter cell: a segment cannot cross a cell without a sample in it
  // except at a corner, and the inflation margin covers corners.
  const double len = std::hypot(gx1 - gx0, gy1 - gy0);
  const auto steps = static_cast<std::size_t>(std::ceil(len * 4.0)) + 1U;
  for (std::size_t k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) / static_cast<double>(steps);
    const double gx = gx0 + (gx1 - gx0) * t;
    const double gy = gy0 + (gy1 - gy0) * t;
    if (gx < 0.0 || gy < 0.0) return false;
    if (blocked(static_cast<std::uint32_t>(gx), static_cast<std::uint32_t>(gy))) return false;
  }
  return true;
}

bool GridPlanner::line_of_sight(double x0_m, double y0_m, double x1_m, double y1_m) const noexcept {
  double gx0 = 0, gy0 = 0, gx1 = 0, gy1 = 0;
  grid_.to_grid(x0_m, y0_m, gx0, gy0);
  grid_.to_grid(x1_m, y1_m, gx1, gy1);
  return los_cells(gx0, gy0, gx1, gy1);
}

void GridPlanner::set_g(std::uint32_t cell, float g) noexcept {
  ws_.g[cell] = g;
  ws_.f[cell] = g + octile(cell % grid_.width, cell / grid_.width, goal_col_, goal_row_);
}

void GridPlanner::heap_sift_up(std::size_t i) noexcept {
  const std::uint32_t cell = ws_.heap[i];
  const float f = f_of(cell);
  while (i > 0) {
    const std::size_t up = (i - 1) / 2;
    if (f_of(ws_.heap[up]) <= f) break;
    ws_.heap[i] = ws_.heap[up];
    ws_.heap_pos[ws_.heap[i]] = static_cast<std::uint32_t>(i);
    i = up;
  }
  ws_.heap[i] = cell;
  ws_.heap_pos[cell] = static_cast<std::uint32_t>(i);
}

void GridPlanner::heap_push(std::uint32_t cell, std::size_t& size) noexcept {
  ws_.heap[size] = cell;
  ws_.heap_pos[cell] = static_cast<std::uint32_t>(size);
  ++size;
  heap_sift_up(size - 1);
}

std::uint32_t GridPlanner::heap_pop(std::size_t& size) noexcept {
  const std::uint32_t top = ws_.heap[0];
  --size;
  if (size == 0) return top;
  const std::uint32_t last = ws_.heap[size];
  const float f = f_of(last);
  std::size_t i = 0;
  for (;;) {  // bounded by the heap depth
    const std::size_t l = 2 * i + 1;
    if (l >= size) break;
    std::size_t best = l;
    if (l + 1 < size && f_of(ws_.heap[l + 1]) < f_of(ws_.heap[l])) best = l + 1;
    if (f_of(ws_.heap[best]) >= f) break;
    ws_.heap[i] = ws_.heap[best];
    ws_.heap_pos[ws_.heap[i]] = static_cast<std::uint32_t>(i);
    i = best;
  }
  ws_.heap[i] = last;
  ws_.heap_pos[last] = static_cast<std::uint32_t>(i);
  return top;
}

GridStatus GridPlanner::plan(double start_x_m, double start_y_m, double goal_x_m, double goal_y_m,
                             GridPath& out) noexcept {
  out = GridPath{};
  ++counters_.searches;
  const auto fail = [&](GridStatus s) {
    ++counters_.failures;
    return s;
  };
  if (!configured()) return fail(GridStatus::kNoGrid);
  std::uint32_t sc = 0, sr = 0;
  if (!grid_.to_cell(start_x_m, start_y_m, sc, sr)) return fail(GridStatus::kStartOutside);
  if (!grid_.to_cell(goal_x_m, goal_y_m, goal_col_, goal_row_)) return fail(GridStatus::kGoalOutside);
  const std::uint32_t w = grid_.width;
  const std::uint32_t start = sr * w + sc;
  const std::uint32_t goal = goal_row_ * w + goal_col_;
  // The chair may start inside the inflation margin (parked by a wall); it may
  // not start inside an obstacle, nor end closer than its radius to one.
  if (raw_obstacle(grid_.cells[start])) return fail(GridStatus::kStartBlocked);
  if (ws_.blocked[goal] != 0) return fail(GridStatus::kGoalBlocked);

  const std::size_t n = grid_.size();
  std::fill_n(ws_.state, n, kNew);
  set_g(start, 0.0F);
  ws_.parent[start] = kNone;
  std::size_t open = 0;
  heap_push(start, open);
  ws_.state[start] = kOpen;
  bool found = false;
  static constexpr std::int32_t kDc[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static constexpr std::int32_t kDr[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  for (std::size_t iter = 0; iter < n && open > 0; ++iter) {  // each cell closes once
    const std::uint32_t cur = heap_pop(open);
    ws_.state[cur] = kClosed;
    ++counters_.expansions;
    if (cur == goal) {
      found = true;
      break;
    }
    const auto cc = static_cast<std::int64_t>(cur % w);
    const auto cr = static_cast<std::int64_t>(cur / w);
    for (std::size_t k = 0; k < 8; ++k) {
      const std::int64_t nc = cc + kDc[k];
      const std::int64_t nr = cr + kDr[k];
      if (nc < 0 || nr < 0 || nc >= static_cast<std::int64_t>(w) ||
          nr >= static_cast<std::int64_t>(grid_.height)) {
        continue;
      }
      const auto next = static_cast<std::uint32_t>(nr * static_cast<std::int64_t>(w) + nc);
      if (ws_.blocked[next] != 0 || ws_.state[next] == kClosed) continue;
      if (k >= 4) {  // diagonal: both side cells free, so no corner is cut
        const auto side_a = static_cast<std::uint32_t>(cr * static_cast<std::int64_t>(w) + nc);
        const auto side_b = static_cast<std::uint32_t>(nr * static_cast<std::int64_t>(w) + cc);
        if (ws_.blocked[side_a] != 0 || ws_.blocked[side_b] != 0) continue;
      }
      const float g = ws_.g[cur] + (k >= 4 ? kSqrt2 : 1.0F);
      if (ws_.state[next] == kOpen) {
        if (g >= ws_.g[next]) continue;
        set_g(next, g);
        ws_.parent[next] = cur;
        heap_sift_up(ws_.heap_pos[next]);
      } else {
        set_g(next, g);
        ws_.parent[next] = cur;
        ws_.state[next] = kOpen;
        heap_push(next, open);
      }
    }
  }
  if (!found) return fail(GridStatus::kNoPath);

  // Cell path, goal first, into the (now free) heap buffer.
  std::size_t len = 0;
  for (std::uint32_t c = goal; c != kNone && len < n; c = ws_.parent[c]) ws_.heap[len++] = c;
  std::reverse(ws_.heap, ws_.heap + len);

  // Shortcut: from each anchor jump to the farthest cell still in line of sight.
  const auto centre = [&](std::uint32_t c, double& gx, double& gy) {
    gx = static_cast<double>(c % w) + 0.5;
    gy = static_cast<double>(c / w) + 0.5;
  };
  double sgx = 0, sgy = 0, ggx = 0, ggy = 0;
  grid_.to_grid(start_x_m, start_y_m, sgx, sgy);
  grid_.to_grid(goal_x_m, goal_y_m, ggx, ggy);
  std::size_t anchor = 0;
  double ax = sgx, ay = sgy;
  out.points[0] = {start_x_m, start_y_m};
  out.count = 1;
  for (std::size_t guard = 0; guard < len && anchor + 1 < len; ++guard) {
    // From the goal backwards: the farthest visible cell, fewest waypoints.
    std::size_t best = anchor + 1;
    for (std::size_t j = len - 1; j > anchor + 1; --j) {
      double jx = 0, jy = 0;
      if (j == len - 1) {
        jx = ggx;
        jy = ggy;
      } else {
        centre(ws_.heap[j], jx, jy);
      }
      if (los_cells(ax, ay, jx, jy)) {
        best = j;
        break;
      }
    }
    if (out.count >= kMaxWaypoints) return fail(GridStatus::kTooManyWaypoints);
    double bx = 0, by = 0;
    if (best == len - 1) {
      out.points[out.count] = {goal_x_m, goal_y_m};
      bx = ggx;
      by = ggy;
    } else {
      centre(ws_.heap[best], bx, by);
      double mx = 0, my = 0;
      grid_.cell_centre(ws_.heap[best] % w, ws_.heap[best] / w, mx, my);
      out.points[out.count] = {mx, my};
    }
    out.length_m += std::hypot(bx - ax, by - ay) * grid_.resolution_m;
    ++out.count;
    anchor = best;
    ax = bx;
    ay = by;
  }
  if (out.count == 1) {  // start and goal in the same cell
    if (out.count >= kMaxWaypoints) return fail(GridStatus::kTooManyWaypoints);
    out.points[out.count++] = {goal_x_m, goal_y_m};
    out.length_m = std::hypot(goal_x_m - start_x_m, goal_y_m - start_y_m);
  }
  return GridStatus::kOk;
}

}  // namespace marca::agents::planner
