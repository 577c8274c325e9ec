// Footprint-aware grid planning: the costmap (an exact distance transform,
// Felzenszwalb & Huttenlocher 2012, sampled on the planning grid), A* with an
// indexed binary heap (decrease-key, so the open list never holds more than
// one entry per cell), cost-bounded shortcuts and the turn checks.
#include "marca/agents/planner/grid_astar.hpp"

#include <algorithm>
#include <cmath>
#include <new>

namespace marca::agents::planner {
namespace {
constexpr float kSqrt2 = 1.41421356F;
constexpr std::uint32_t kNone = 0xFFFFFFFFU;
constexpr std::uint8_t kNew = 0, kOpen = 1, kClosed = 2;
constexpr float kFar = 1.0e9F;              // no obstacle anywhere
constexpr std::uint8_t kUnknownCost = 200;  // an unknown cell, when unknown is passable
constexpr double kPi = 3.14159265358979323846;

float octile(std::uint32_t c0, std::uint32_t r0, std::uint32_t c1, std::uint32_t r1) noexcept {
  const float dx = static_cast<float>(c0 > c1 ? c0 - c1 : c1 - c0);
  const float dy = static_cast<float>(r0 > r1 ? r0 - r1 : r1 - r0);
  return std::max(dx, dy) + (kSqrt2 - 1.0F) * std::min(dx, dy);
}
double wrap(double a) noexcept {
  while (a > kPi) a -= 2.0 * kPi;
  while (a < -kPi) a += 2.0 * kPi;
  return a;
}
}  // namespace

double Footprint::circumscribed_m() const noexcept {
  return std::hypot(std::max(front_m, rear_m), half_width_m);
}

std::string_view to_string(GridStatus s) noexcept {
  switch (s) {
    case GridStatus::kOk:
      return "ok";
    case GridStatus::kNoGrid:
      return "no grid";
    case GridStatus::kTooLarge:
      return "grid larger than the planner workspace";
    case GridStatus::kStartOutside:
      return "start outside the grid";
    case GridStatus::kGoalOutside:
      return "goal outside the grid";
    case GridStatus::kStartBlocked:
      return "start cell is an obstacle";
    case GridStatus::kGoalBlocked:
      return "goal closer than the chair's half width to an obstacle";
    case GridStatus::kNoPath:
      return "no grid path";
    case GridStatus::kTooManyWaypoints:
      return "path needs too many waypoints";
    case GridStatus::kNoTurnRoom:
      return "no room to turn";
  }
  return "unknown";
}

PlanGridSize plan_grid_size(const world::GridView& map, double cell_m) noexcept {
  PlanGridSize s{};
  if (!map.valid()) return s;
  const double k = cell_m > map.resolution_m ? std::round(cell_m / map.resolution_m) : 1.0;
  s.factor = static_cast<std::uint32_t>(std::clamp(k, 1.0, 16.0));
  s.width = (map.width + s.factor - 1U) / s.factor;
  s.height = (map.height + s.factor - 1U) / s.factor;
  return s;
}

bool PlannerBuffers::allocate(std::size_t plan_cells, std::size_t map_cells,
                              std::size_t longest_side) noexcept {
  *this = PlannerBuffers{};
  const std::size_t scratch = std::max(plan_cells, longest_side + 1U);
  g_.reset(new (std::nothrow) float[scratch]);
  f_.reset(new (std::nothrow) float[scratch]);
  parent_.reset(new (std::nothrow) std::uint32_t[scratch]);
  heap_.reset(new (std::nothrow) std::uint32_t[plan_cells]);
  heap_pos_.reset(new (std::nothrow) std::uint32_t[plan_cells]);
  state_.reset(new (std::nothrow) std::uint8_t[plan_cells]);
  cost_.reset(new (std::nothrow) std::uint8_t[plan_cells]);
  cost_unknown_.reset(new (std::nothrow) std::uint8_t[plan_cells]);
  dist_.reset(new (std::nothrow) float[map_cells]);
  if (!g_ || !f_ || !parent_ || !heap_ || !heap_pos_ || !state_ || !cost_ || !cost_unknown_ ||
      !dist_) {
    *this = PlannerBuffers{};
    return false;
  }
  plan_cells_ = plan_cells;
  map_cells_ = map_cells;
  scratch_ = scratch;
  return true;
}

WorkspaceView PlannerBuffers::view() noexcept {
  return {g_.get(),        f_.get(),     parent_.get(), heap_.get(),
          heap_pos_.get(), state_.get(), cost_.get(),   cost_unknown_.get(),
          dist_.get(),     plan_cells_,  map_cells_,    scratch_};
}

// ---------------------------------------------------------------------------
// The costmap

bool GridPlanner::map_obstacle(std::size_t idx, bool unknown_is_obstacle) const noexcept {
  const std::int8_t v = grid_.cells[idx];
  if (v == world::GridView::kUnknown) return unknown_is_obstacle;
  return v >= world::GridView::kOccupiedThreshold;
}

void GridPlanner::distance_transform(bool unknown_is_obstacle) noexcept {
  // Squared distances in cells, one separable pass per axis. Only finite
  // samples enter the lower envelope, so "no obstacle" needs no infinity arithmetic.
  const std::size_t w = grid_.width;
  const std::size_t h = grid_.height;
  float* tmp = ws_.g;    // the line's input
  auto* v = ws_.parent;  // envelope parabolas
  float* z = ws_.f;      // their boundaries
  const auto pass = [&](std::size_t n, std::size_t first, std::size_t stride) {
    std::size_t k = 0;
    bool any = false;
    for (std::size_t q = 0; q < n; ++q) {
      const float fq = tmp[q];
      if (fq >= kFar) continue;
      if (!any) {
        v[0] = static_cast<std::uint32_t>(q);
        z[0] = -kFar;
        z[1] = kFar;
        k = 0;
        any = true;
        continue;
      }
      for (;;) {  // bounded: k only decreases, to 0 at most
        const double p = v[k];
        const double s =
            ((static_cast<double>(fq) + static_cast<double>(q) * static_cast<double>(q)) -
             (static_cast<double>(tmp[v[k]]) + p * p)) /
            (2.0 * (static_cast<double>(q) - p));
        if (s <= static_cast<double>(z[k]) && k > 0) {
          --k;
          continue;
        }
        if (s <= static_cast<double>(z[k])) {  // k == 0: the new parabola replaces it
          v[0] = static_cast<std::uint32_t>(q);
          z[0] = -kFar;
          z[1] = kFar;
          break;
        }
        ++k;
        v[k] = static_cast<std::uint32_t>(q);
        z[k] = static_cast<float>(s);
        z[k + 1] = kFar;
        break;
      }
    }
    k = 0;
    for (std::size_t q = 0; q < n; ++q) {
      float& out = ws_.dist[first + q * stride];
      if (!any) {
        out = kFar;
        continue;
      }
      while (static_cast<double>(z[k + 1]) < static_cast<double>(q)) ++k;
      const double d = static_cast<double>(q) - static_cast<double>(v[k]);
      out = static_cast<float>(d * d + static_cast<double>(tmp[v[k]]));
    }
  };
  for (std::size_t col = 0; col < w; ++col) {
    for (std::size_t row = 0; row < h; ++row) {
      tmp[row] = map_obstacle(row * w + col, unknown_is_obstacle) ? 0.0F : kFar;
    }
    pass(h, col, w);
  }
  for (std::size_t row = 0; row < h; ++row) {
    for (std::size_t col = 0; col < w; ++col) tmp[col] = ws_.dist[row * w + col];
    pass(w, row * w, 1);
  }
  const auto res = static_cast<float>(grid_.resolution_m);
  for (std::size_t i = 0; i < w * h; ++i) {
    ws_.dist[i] = ws_.dist[i] >= kFar ? kFar : std::sqrt(ws_.dist[i]) * res;
  }
}

void GridPlanner::fill_costs(std::uint8_t* out, bool unknown_is_obstacle) noexcept {
  const std::uint32_t k = pg_.factor;
  const std::uint32_t lo = k % 2U == 0U ? k / 2U - 1U : k / 2U;  // the block's central cells
  const std::uint32_t hi = k / 2U;
  const double insc = cfg_.inscribed_m();
  const double half = grid_.resolution_m / 2.0;
  for (std::uint32_t pr = 0; pr < pg_.height; ++pr) {
    for (std::uint32_t pc = 0; pc < pg_.width; ++pc) {
      const std::uint32_t c0 = pc * k;
      const std::uint32_t r0 = pr * k;
      const std::uint32_t c1 = std::min(c0 + k, grid_.width);
      const std::uint32_t r1 = std::min(r0 + k, grid_.height);
      bool obstacle = false;
      bool unknown = false;
      for (std::uint32_t r = r0; r < r1 && !obstacle; ++r) {
        for (std::uint32_t c = c0; c < c1; ++c) {
          const std::size_t idx = static_cast<std::size_t>(r) * grid_.width + c;
          if (map_obstacle(idx, unknown_is_obstacle)) {
            obstacle = true;
            break;
          }
          if (grid_.cells[idx] == world::GridView::kUnknown) unknown = true;
        }
      }
      std::uint8_t& cell = out[static_cast<std::size_t>(pr) * pg_.width + pc];
      if (obstacle) {
        cell = kLethal;
        continue;
      }
      double sum = 0.0;
      int n = 0;
      for (std::uint32_t r = r0 + lo; r <= r0 + hi && r < r1; ++r) {
        for (std::uint32_t c = c0 + lo; c <= c0 + hi && c < c1; ++c) {
          sum += static_cast<double>(ws_.dist[static_cast<std::size_t>(r) * grid_.width + c]);
          ++n;
        }
      }
      const double clearance = (n > 0 ? sum / n : 0.0) - half;
      std::uint8_t value = 0;
      if (clearance < insc) {
        value = kLethal;
      } else if (clearance < cfg_.inflation_m) {
        const double c = 253.0 * std::exp(-cfg_.cost_decay_per_m * (clearance - insc));
        value = static_cast<std::uint8_t>(std::clamp(std::lround(c), 0L, 253L));
      }
      if (unknown && value != kLethal) value = std::max(value, kUnknownCost);
      cell = value;
    }
  }
}

GridStatus GridPlanner::configure(const world::GridView& grid, double radius_m) noexcept {
  CostmapConfig c{};
  c.cell_m = 0.0;
  c.footprint.half_width_m = std::max(0.0, radius_m);
  c.lethal_margin_m = 0.0;
  c.inflation_m = std::max(0.0, radius_m);
  c.check_turns = false;
  return configure(grid, c);
}

GridStatus GridPlanner::configure(const world::GridView& grid, const CostmapConfig& cfg) noexcept {
  configured_ = false;
  marks_ = 0;
  grid_ = grid;
  cfg_ = cfg;
  if (!grid.valid()) return GridStatus::kNoGrid;
  pg_ = plan_grid_size(grid, cfg.cell_m);
  const std::size_t longest = std::max(grid.width, grid.height);
  if (pg_.cells() > ws_.plan_capacity || grid.size() > ws_.map_capacity ||
      longest + 1U > ws_.scratch_capacity) {
    return GridStatus::kTooLarge;
  }
  if (ws_.cost_unknown != nullptr) {
    distance_transform(false);
    fill_costs(ws_.cost_unknown, false);
  }
  distance_transform(true);
  fill_costs(ws_.cost, true);
  const double c = 253.0 * std::exp(-cfg_.cost_decay_per_m *
                                    (cfg_.footprint.circumscribed_m() - cfg_.inscribed_m()));
  turn_cost_ = static_cast<std::uint8_t>(std::clamp(std::lround(c), 0L, 253L));
  configured_ = true;
  return GridStatus::kOk;
}

// ---------------------------------------------------------------------------
// Frames

void GridPlanner::to_pgrid(double x_m, double y_m, double& gx, double& gy) const noexcept {
  grid_.to_grid(x_m, y_m, gx, gy);
  gx /= static_cast<double>(pg_.factor);
  gy /= static_cast<double>(pg_.factor);
}

bool GridPlanner::to_pcell(double x_m, double y_m, std::uint32_t& col,
                           std::uint32_t& row) const noexcept {
  double gx = 0.0;
  double gy = 0.0;
  to_pgrid(x_m, y_m, gx, gy);
  if (!(gx >= 0.0) || !(gy >= 0.0) || gx >= pg_.width || gy >= pg_.height) return false;
  col = static_cast<std::uint32_t>(gx);
  row = static_cast<std::uint32_t>(gy);
  return true;
}

void GridPlanner::pcell_centre(std::uint32_t cell, double& x_m, double& y_m) const noexcept {
  // The planning cell's centre in map cells, then the map frame.
  const double k = pg_.factor;
  const double gx = (static_cast<double>(cell % pg_.width) + 0.5) * k;
  const double gy = (static_cast<double>(cell / pg_.width) + 0.5) * k;
  const double lx = gx * grid_.resolution_m;
  const double ly = gy * grid_.resolution_m;
  const double c = std::cos(grid_.origin_yaw_rad);
  const double s = std::sin(grid_.origin_yaw_rad);
  x_m = grid_.origin_x_m + c * lx - s * ly;
  y_m = grid_.origin_y_m + s * lx + c * ly;
}

bool GridPlanner::blocked(std::uint32_t col, std::uint32_t row) const noexcept {
  if (!configured() || col >= pg_.width || row >= pg_.height) return true;
  return ws_.cost[static_cast<std::size_t>(row) * pg_.width + col] == kLethal;
}

bool GridPlanner::blocked_at(double x_m, double y_m) const noexcept {
  std::uint32_t c = 0;
  std::uint32_t r = 0;
  if (!configured() || !to_pcell(x_m, y_m, c, r)) return true;
  return blocked(c, r);
}

double GridPlanner::clearance_m(double x_m, double y_m) const noexcept {
  std::uint32_t c = 0;
  std::uint32_t r = 0;
  if (!configured() || !grid_.to_cell(x_m, y_m, c, r)) return 0.0;
  const double d = static_cast<double>(ws_.dist[static_cast<std::size_t>(r) * grid_.width + c]);
  return std::max(0.0, d - grid_.resolution_m / 2.0);
}

std::size_t GridPlanner::carve(double x0_m, double y0_m, double x1_m, double y1_m) noexcept {
  if (!configured()) return 0;
  const double len = std::hypot(x1_m - x0_m, y1_m - y0_m);
  const double cell = grid_.resolution_m * pg_.factor;
  const auto steps = static_cast<std::size_t>(std::ceil(len / (cell * 0.5))) + 1U;
  std::size_t lowered = 0;
  for (std::size_t k = 0; k <= steps && k <= 4096U; ++k) {
    const double t = static_cast<double>(k) / static_cast<double>(steps);
    const double x = x0_m + t * (x1_m - x0_m);
    const double y = y0_m + t * (y1_m - y0_m);
    std::uint32_t col = 0;
    std::uint32_t row = 0;
    std::uint32_t mc = 0;
    std::uint32_t mr = 0;
    if (!to_pcell(x, y, col, row) || !grid_.to_cell(x, y, mc, mr)) continue;
    // Never through a map obstacle: only where the axle itself is free.
    if (ws_.dist[static_cast<std::size_t>(mr) * grid_.width + mc] <= 0.0F) continue;
    const std::size_t idx = static_cast<std::size_t>(row) * pg_.width + col;
    for (std::uint8_t* layer : {ws_.cost, ws_.cost_unknown}) {
      if (layer == nullptr || layer[idx] != kLethal) continue;
      layer[idx] = kCarved;
      if (layer == ws_.cost) ++lowered;
    }
  }
  return lowered;
}

bool GridPlanner::mark_blocked(double x_m, double y_m, double radius_m) noexcept {
  if (!configured()) return false;
  const double cell = grid_.resolution_m * pg_.factor;
  // The obstacle's radius plus the inscribed radius: the axle keeps the half width off it.
  const auto r = static_cast<int>(std::ceil((radius_m + cfg_.inscribed_m()) / cell));
  std::uint32_t col = 0;
  std::uint32_t row = 0;
  if (!to_pcell(x_m, y_m, col, row)) return false;
  const std::size_t need = static_cast<std::size_t>((2 * r + 1) * (2 * r + 1));
  if (marks_ + need > kMarkCells) return false;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      if (dx * dx + dy * dy > r * r) continue;
      const std::int64_t c = static_cast<std::int64_t>(col) + dx;
      const std::int64_t rr = static_cast<std::int64_t>(row) + dy;
      if (c < 0 || rr < 0 || c >= pg_.width || rr >= pg_.height) continue;
      const auto idx = static_cast<std::uint32_t>(rr * pg_.width + c);
      mark_cell_[marks_] = idx;
      mark_old_[marks_] = ws_.cost[idx];
      mark_old_unknown_[marks_] = ws_.cost_unknown != nullptr ? ws_.cost_unknown[idx] : 0;
      ++marks_;
      ws_.cost[idx] = kLethal;
      if (ws_.cost_unknown != nullptr) ws_.cost_unknown[idx] = kLethal;
    }
  }
  return true;
}

void GridPlanner::clear_marks() noexcept {
  // Newest first: a cell marked twice gets its static cost back last.
  for (std::size_t k = marks_; k > 0; --k) {
    ws_.cost[mark_cell_[k - 1]] = mark_old_[k - 1];
    if (ws_.cost_unknown != nullptr) ws_.cost_unknown[mark_cell_[k - 1]] = mark_old_unknown_[k - 1];
  }
  marks_ = 0;
}

// ---------------------------------------------------------------------------
// Footprint

bool GridPlanner::footprint_fits(double x_m, double y_m, double theta_rad) const noexcept {
  if (!configured()) return false;
  const Footprint& fp = cfg_.footprint;
  const double step = std::max(grid_.resolution_m, 0.04);
  const double c = std::cos(theta_rad);
  const double s = std::sin(theta_rad);
  const auto na = static_cast<int>(std::ceil((fp.front_m + fp.rear_m) / step));
  const auto nb = static_cast<int>(std::ceil(2.0 * fp.half_width_m / step));
  for (int i = 0; i <= na; ++i) {
    const double a = -fp.rear_m + (fp.front_m + fp.rear_m) * i / na;
    for (int j = 0; j <= nb; ++j) {
      const double b = -fp.half_width_m + 2.0 * fp.half_width_m * j / nb;
      if (clearance_m(x_m + a * c - b * s, y_m + a * s + b * c) < cfg_.turn_margin_m) return false;
    }
  }
  return true;
}

bool GridPlanner::turn_fits(double x_m, double y_m, double from_rad, double to_rad) const noexcept {
  if (!footprint_fits(x_m, y_m, from_rad)) return false;
  const double delta = wrap(to_rad - from_rad);
  constexpr double kStep = 5.0 * kPi / 180.0;
  const auto n = static_cast<int>(std::ceil(std::fabs(delta) / kStep));
  const Footprint& fp = cfg_.footprint;
  const double step = std::max(grid_.resolution_m, 0.04);
  // The outline at each heading: whatever the turn sweeps over, the outline
  // crosses at some heading, so the outline suffices once the start fits.
  const double corners[5][2] = {{fp.front_m, -fp.half_width_m},
                                {fp.front_m, fp.half_width_m},
                                {-fp.rear_m, fp.half_width_m},
                                {-fp.rear_m, -fp.half_width_m},
                                {fp.front_m, -fp.half_width_m}};
  for (int k = 1; k <= n; ++k) {
    const double th = from_rad + delta * k / n;
    const double c = std::cos(th);
    const double s = std::sin(th);
    for (int e = 0; e < 4; ++e) {
      const double ea = corners[e + 1][0] - corners[e][0];
      const double eb = corners[e + 1][1] - corners[e][1];
      const auto m = static_cast<int>(std::ceil(std::hypot(ea, eb) / step));
      for (int j = 0; j < m; ++j) {
        const double a = corners[e][0] + ea * j / m;
        const double b = corners[e][1] + eb * j / m;
        if (clearance_m(x_m + a * c - b * s, y_m + a * s + b * c) < cfg_.turn_margin_m)
          return false;
      }
    }
  }
  return true;
}

GridStatus GridPlanner::check_turns(GridPath& out) noexcept {
  constexpr double kTurnRad = 10.0 * kPi / 180.0;
  const double step = std::max(grid_.resolution_m, 0.05);
  const auto rings = static_cast<int>(std::ceil(cfg_.turn_search_m / step));
  for (std::size_t i = 1; i + 1 < out.count; ++i) {
    const Waypoint a = out.points[i - 1];
    const Waypoint p = out.points[i];
    const Waypoint b = out.points[i + 1];
    const double hin = std::atan2(p.y_m - a.y_m, p.x_m - a.x_m);
    const double hout = std::atan2(b.y_m - p.y_m, b.x_m - p.x_m);
    if (std::fabs(wrap(hout - hin)) < kTurnRad) continue;
    ++counters_.turns_checked;
    if (turn_fits(p.x_m, p.y_m, hin, hout)) continue;
    bool moved = false;
    for (int r = 1; r <= rings && !moved; ++r) {
      for (int dy = -r; dy <= r && !moved; ++dy) {
        for (int dx = -r; dx <= r && !moved; ++dx) {
          if (std::abs(dx) != r && std::abs(dy) != r) continue;  // the ring only
          const double x = p.x_m + dx * step;
          const double y = p.y_m + dy * step;
          if (blocked_at(x, y) || !line_of_sight(a.x_m, a.y_m, x, y) ||
              !line_of_sight(x, y, b.x_m, b.y_m)) {
            continue;
          }
          const double h0 = std::atan2(y - a.y_m, x - a.x_m);
          const double h1 = std::atan2(b.y_m - y, b.x_m - x);
          if (!turn_fits(x, y, h0, h1)) continue;
          out.points[i] = {x, y};
          moved = true;
        }
      }
    }
    if (!moved) {
      turn_x_m_ = p.x_m;
      turn_y_m_ = p.y_m;
      return GridStatus::kNoTurnRoom;
    }
    ++counters_.turns_moved;
  }
  return GridStatus::kOk;
}

// ---------------------------------------------------------------------------
// Search

bool GridPlanner::los_cells(const std::uint8_t* cost, double gx0, double gy0, double gx1,
                            double gy1, std::uint8_t max_cost) const noexcept {
  // Samples every quarter cell: a segment cannot cross a cell without a sample
  // in it except at a corner, and the lethal band's margin covers corners.
  const double len = std::hypot(gx1 - gx0, gy1 - gy0);
  const auto steps = static_cast<std::size_t>(std::ceil(len * 4.0)) + 1U;
  for (std::size_t k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) / static_cast<double>(steps);
    const double gx = gx0 + (gx1 - gx0) * t;
    const double gy = gy0 + (gy1 - gy0) * t;
    if (gx < 0.0 || gy < 0.0 || gx >= pg_.width || gy >= pg_.height) return false;
    const std::uint8_t c =
        cost[static_cast<std::size_t>(gy) * pg_.width + static_cast<std::size_t>(gx)];
    if (c == kLethal || c > max_cost) return false;
  }
  return true;
}

bool GridPlanner::line_of_sight(double x0_m, double y0_m, double x1_m, double y1_m) const noexcept {
  if (!configured()) return false;
  double gx0 = 0, gy0 = 0, gx1 = 0, gy1 = 0;
  to_pgrid(x0_m, y0_m, gx0, gy0);
  to_pgrid(x1_m, y1_m, gx1, gy1);
  return los_cells(ws_.cost, gx0, gy0, gx1, gy1, kCarved);
}

float GridPlanner::step_cost(std::uint32_t /*from*/, std::uint32_t to,
                             bool diagonal) const noexcept {
  const std::uint8_t* cost = search_cost_ != nullptr ? search_cost_ : ws_.cost;
  const std::uint8_t c = std::min<std::uint8_t>(cost[to], 253);
  return (diagonal ? kSqrt2 : 1.0F) *
         (1.0F + static_cast<float>(cfg_.cost_weight) * static_cast<float>(c) / 253.0F);
}

// The open list: ws_.heap[i] is a cell, ws_.f[i] its key (g + heuristic),
// kept side by side by heap position so a sift never chases a cell's key.
float GridPlanner::key_of(std::uint32_t cell, float g) const noexcept {
  return g + octile(cell % pg_.width, cell / pg_.width, goal_col_, goal_row_);
}

void GridPlanner::heap_sift_up(std::size_t i, std::uint32_t cell, float key) noexcept {
  while (i > 0) {
    const std::size_t up = (i - 1) / 2;
    if (ws_.f[up] <= key) break;
    ws_.heap[i] = ws_.heap[up];
    ws_.f[i] = ws_.f[up];
    ws_.heap_pos[ws_.heap[i]] = static_cast<std::uint32_t>(i);
    i = up;
  }
  ws_.heap[i] = cell;
  ws_.f[i] = key;
  ws_.heap_pos[cell] = static_cast<std::uint32_t>(i);
}

void GridPlanner::heap_push(std::uint32_t cell, float key, std::size_t& size) noexcept {
  ++size;
  heap_sift_up(size - 1, cell, key);
}

std::uint32_t GridPlanner::heap_pop(std::size_t& size) noexcept {
  const std::uint32_t top = ws_.heap[0];
  --size;
  if (size == 0) return top;
  const std::uint32_t last = ws_.heap[size];
  const float key = ws_.f[size];
  std::size_t i = 0;
  for (;;) {  // bounded by the heap depth
    const std::size_t l = 2 * i + 1;
    if (l >= size) break;
    std::size_t best = l;
    if (l + 1 < size && ws_.f[l + 1] < ws_.f[l]) best = l + 1;
    if (ws_.f[best] >= key) break;
    ws_.heap[i] = ws_.heap[best];
    ws_.f[i] = ws_.f[best];
    ws_.heap_pos[ws_.heap[i]] = static_cast<std::uint32_t>(i);
    i = best;
  }
  ws_.heap[i] = last;
  ws_.f[i] = key;
  ws_.heap_pos[last] = static_cast<std::uint32_t>(i);
  return top;
}

GridStatus GridPlanner::plan(double start_x_m, double start_y_m, double goal_x_m, double goal_y_m,
                             GridPath& out, bool allow_unknown) noexcept {
  out = GridPath{};
  ++counters_.searches;
  const auto fail = [&](GridStatus s) {
    ++counters_.failures;
    search_cost_ = nullptr;
    return s;
  };
  if (!configured()) return fail(GridStatus::kNoGrid);
  const std::uint8_t* cost =
      allow_unknown && ws_.cost_unknown != nullptr ? ws_.cost_unknown : ws_.cost;
  search_cost_ = cost;
  std::uint32_t sc = 0, sr = 0, mc = 0, mr = 0;
  if (!to_pcell(start_x_m, start_y_m, sc, sr)) return fail(GridStatus::kStartOutside);
  if (!to_pcell(goal_x_m, goal_y_m, goal_col_, goal_row_)) return fail(GridStatus::kGoalOutside);
  const std::uint32_t w = pg_.width;
  const std::uint32_t start = sr * w + sc;
  const std::uint32_t goal = goal_row_ * w + goal_col_;
  // The chair may start inside the lethal band (parked by a wall); it may not
  // start inside an obstacle, nor end closer than its half width to one.
  if (!grid_.to_cell(start_x_m, start_y_m, mc, mr) ||
      map_obstacle(static_cast<std::size_t>(mr) * grid_.width + mc, !allow_unknown)) {
    return fail(GridStatus::kStartBlocked);
  }
  if (cost[goal] == kLethal) return fail(GridStatus::kGoalBlocked);

  const std::size_t n = pg_.cells();
  std::fill_n(ws_.state, n, kNew);
  float mult[256];  // edge cost factor per cost value
  for (int c = 0; c < 256; ++c) {
    mult[c] =
        1.0F + static_cast<float>(cfg_.cost_weight) * static_cast<float>(std::min(c, 253)) / 253.0F;
  }
  ws_.g[start] = 0.0F;
  ws_.parent[start] = kNone;
  std::size_t open = 0;
  heap_push(start, key_of(start, 0.0F), open);
  ws_.state[start] = kOpen;
  bool found = false;
  static constexpr std::int32_t kDc[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static constexpr std::int32_t kDr[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  const std::int64_t sw = w;
  const std::int64_t offset[8] = {1, -1, sw, -sw, sw + 1, -sw + 1, sw - 1, -sw - 1};
  const auto blocked_cell = [&](std::uint32_t c) { return cost[c] == kLethal; };
  const auto relax = [&](std::uint32_t cur, std::uint32_t next, float step) {
    const float g = ws_.g[cur] + step * mult[cost[next]];
    if (ws_.state[next] == kOpen) {
      if (g >= ws_.g[next]) return;
      ws_.g[next] = g;
      ws_.parent[next] = cur;
      heap_sift_up(ws_.heap_pos[next], next, key_of(next, g));
    } else {
      ws_.g[next] = g;
      ws_.parent[next] = cur;
      ws_.state[next] = kOpen;
      heap_push(next, key_of(next, g), open);
    }
  };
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
    const bool in_band = blocked_cell(cur);
    if (!in_band && cc > 0 && cr > 0 && cc + 1 < sw &&
        cr + 1 < static_cast<std::int64_t>(pg_.height)) {
      // The common case: a free cell off the border, no bounds to check.
      for (std::size_t k = 0; k < 8; ++k) {
        const auto next = static_cast<std::uint32_t>(static_cast<std::int64_t>(cur) + offset[k]);
        if (ws_.state[next] == kClosed || blocked_cell(next)) continue;
        if (k >= 4 &&
            (blocked_cell(static_cast<std::uint32_t>(static_cast<std::int64_t>(cur) + kDc[k])) ||
             blocked_cell(
                 static_cast<std::uint32_t>(static_cast<std::int64_t>(cur) + kDr[k] * sw)))) {
          continue;  // diagonal: both side cells free, so no corner is cut
        }
        relax(cur, next, k >= 4 ? kSqrt2 : 1.0F);
      }
      continue;
    }
    // On the border, or leaving the lethal band the start may lie in (only
    // toward more clearance).
    double here_m = 0.0;
    if (in_band) {
      double x = 0.0;
      double y = 0.0;
      pcell_centre(cur, x, y);
      here_m = clearance_m(x, y);
    }
    for (std::size_t k = 0; k < 8; ++k) {
      const std::int64_t nc = cc + kDc[k];
      const std::int64_t nr = cr + kDr[k];
      if (nc < 0 || nr < 0 || nc >= sw || nr >= static_cast<std::int64_t>(pg_.height)) continue;
      const auto next = static_cast<std::uint32_t>(nr * sw + nc);
      if (ws_.state[next] == kClosed) continue;
      if (blocked_cell(next)) {
        if (!in_band) continue;
        double x = 0.0;
        double y = 0.0;
        pcell_centre(next, x, y);
        const double there_m = clearance_m(x, y);
        if (there_m <= here_m || there_m <= 0.0) continue;
      }
      if (k >= 4 && !in_band) {
        const auto side_a = static_cast<std::uint32_t>(cr * sw + nc);
        const auto side_b = static_cast<std::uint32_t>(nr * sw + cc);
        if (blocked_cell(side_a) || blocked_cell(side_b)) continue;
      }
      relax(cur, next, k >= 4 ? kSqrt2 : 1.0F);
    }
  }
  if (!found) return fail(GridStatus::kNoPath);

  // Cell path, goal first, into the (now free) heap buffer.
  std::size_t len = 0;
  for (std::uint32_t c = goal; c != kNone && len < n; c = ws_.parent[c]) ws_.heap[len++] = c;
  std::reverse(ws_.heap, ws_.heap + len);
  for (std::size_t j = 0; j < len && allow_unknown && !out.through_unknown; ++j) {
    if (cost[ws_.heap[j]] < kUnknownCost) continue;
    double x = 0.0;
    double y = 0.0;
    std::uint32_t c2 = 0;
    std::uint32_t r2 = 0;
    pcell_centre(ws_.heap[j], x, y);
    if (grid_.to_cell(x, y, c2, r2) && grid_.at(c2, r2) == world::GridView::kUnknown) {
      out.through_unknown = true;
    }
  }

  // Shortcut: from each anchor jump to the farthest path cell in line of
  // sight whose segment is nowhere costlier than the path it replaces (or
  // than the turn-safe band), so shortcuts never hug walls the search avoided.
  double sgx = 0, sgy = 0, ggx = 0, ggy = 0;
  to_pgrid(start_x_m, start_y_m, sgx, sgy);
  to_pgrid(goal_x_m, goal_y_m, ggx, ggy);
  const auto centre = [&](std::uint32_t c, double& gx, double& gy) {
    gx = static_cast<double>(c % w) + 0.5;
    gy = static_cast<double>(c / w) + 0.5;
  };
  std::size_t anchor = 0;
  double ax = sgx, ay = sgy;
  out.points[0] = {start_x_m, start_y_m};
  out.count = 1;
  for (std::size_t guard = 0; guard < len && anchor + 1 < len; ++guard) {
    // Forward from the anchor while the straight segment stays allowed: the
    // segment to the first cell that fails is where the path bends. (A scan
    // back from the goal finds the farthest visible cell, but costs a line
    // test per path cell per anchor: 40 % of a search across a floor.)
    float m = static_cast<float>(turn_cost_);
    std::size_t best = anchor + 1;
    for (std::size_t j = anchor + 1; j < len; ++j) {
      m = std::max(m, static_cast<float>(cost[ws_.heap[j]]));
      double jx = 0, jy = 0;
      if (j == len - 1) {
        jx = ggx;
        jy = ggy;
      } else {
        centre(ws_.heap[j], jx, jy);
      }
      if (j > anchor + 1 && !los_cells(cost, ax, ay, jx, jy, static_cast<std::uint8_t>(m))) break;
      best = j;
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
      pcell_centre(ws_.heap[best], mx, my);
      out.points[out.count] = {mx, my};
    }
    ++out.count;
    anchor = best;
    ax = bx;
    ay = by;
  }
  if (out.count == 1) {  // start and goal in the same cell
    out.points[out.count++] = {goal_x_m, goal_y_m};
  }
  if (cfg_.check_turns && !allow_unknown) {
    const GridStatus t = check_turns(out);
    if (t != GridStatus::kOk) return fail(t);
  }
  out.length_m = 0.0;
  out.min_clearance_m = 1.0e9;
  for (std::size_t k = 1; k < out.count; ++k) {
    const Waypoint& p = out.points[k - 1];
    const Waypoint& q = out.points[k];
    const double l = std::hypot(q.x_m - p.x_m, q.y_m - p.y_m);
    out.length_m += l;
    const auto samples = static_cast<int>(std::ceil(l / grid_.resolution_m)) + 1;
    for (int s = 0; s <= samples; ++s) {
      const double t = static_cast<double>(s) / samples;
      out.min_clearance_m = std::min(out.min_clearance_m, clearance_m(p.x_m + (q.x_m - p.x_m) * t,
                                                                      p.y_m + (q.y_m - p.y_m) * t));
    }
  }
  search_cost_ = nullptr;
  return GridStatus::kOk;
}

}  // namespace marca::agents::planner
