// Planner benchmarks (docs/benchmarks.md, docs/planner.md).
//
// Planner/GridAStar/<side>: one leg refinement (costmap built once, then A* +
//   shortcut + turn checks) across a side x side grid of 5 cm cells with walls
//   that force detours, planned at the map's cell.
// Planner/Ours/4M and Planner/BoostAStar/4M: the same search on the same grid:
//   a 100 x 100 m building at 5 cm (2000 x 2000 = 4 M cells) whose walls make
//   the path snake across the whole floor, planned at the map's cell (4 M
//   planning cells). Boost.Graph's astar_search runs on a compressed sparse row
//   graph of exactly our edges (8-connected, no corner cutting, our edge costs
//   and octile heuristic), so only the search differs. Boost's graph is built
//   once, outside the timing; its search ends at the goal (the documented
//   visitor exception). toolchain/bench-ratios.sh prints the ratio.
// Planner/Deployed/4M: the same map as the chair plans it (10 cm planning
//   cells, 1 M of them): the figure for the "within 100 ms" budget.
#if __has_include("marca/agents/planner/grid_astar.hpp")
#include <benchmark/benchmark.h>

#include <boost/graph/astar_search.hpp>
#include <boost/graph/compressed_sparse_row_graph.hpp>
#include <cmath>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "marca/agents/planner/grid_astar.hpp"

namespace {
using marca::agents::planner::CostmapConfig;
using marca::agents::planner::GridPath;
using marca::agents::planner::GridPlanner;
using marca::agents::planner::GridStatus;
using marca::agents::planner::PlanGridSize;
using marca::agents::planner::PlannerBuffers;

// Vertical walls across the map, alternating a gap at the top and at the
// bottom, so the path snakes across the whole grid.
std::vector<std::int8_t> snake(std::uint32_t side, std::uint32_t walls) {
  std::vector<std::int8_t> cells(std::size_t{side} * side, 0);
  const std::uint32_t gap = side / 12;
  for (std::uint32_t k = 1; k <= walls; ++k) {
    const std::uint32_t col = side * k / (walls + 1);
    for (std::uint32_t row = 0; row < side; ++row) {
      const bool open = (k % 2 == 1) ? row >= side - gap : row < gap;
      if (open) continue;
      for (std::uint32_t c = col; c < col + 4 && c < side; ++c)
        cells[std::size_t{row} * side + c] = 100;
    }
  }
  return cells;
}

struct Setup {
  std::vector<std::int8_t> cells;
  marca::agents::world::GridView view{};
  PlannerBuffers buffers;
  std::unique_ptr<GridPlanner> planner;
  double y_m{0.0};
  double x0_m{0.0};
  double x1_m{0.0};
  bool ok{false};
  Setup(std::uint32_t side, std::uint32_t walls, double cell_m) : cells(snake(side, walls)) {
    view.width = side;
    view.height = side;
    view.resolution_m = 0.05;
    view.cells = cells.data();
    CostmapConfig cfg{};
    cfg.cell_m = cell_m;
    const PlanGridSize pg = marca::agents::planner::plan_grid_size(view, cfg.cell_m);
    if (!buffers.allocate(pg.cells(), view.size(), side)) return;
    planner = std::make_unique<GridPlanner>(buffers.view());
    if (planner->configure(view, cfg) != GridStatus::kOk) return;
    // Start and goal midway up, before the first wall and after the last.
    y_m = side * 0.05 / 2.0;
    x0_m = side * 0.05 / (walls + 1) / 2.0;
    x1_m = side * 0.05 - x0_m;
    ok = true;
  }
};

void GridAStar(benchmark::State& state) {
  Setup s(static_cast<std::uint32_t>(state.range(0)), 3, 0.0);
  GridPath path;
  if (!s.ok || s.planner->plan(s.x0_m, s.y_m, s.x1_m, s.y_m, path) != GridStatus::kOk) {
    state.SkipWithError("no path");
    return;
  }
  for (auto _ : state) {
    const GridStatus st = s.planner->plan(s.x0_m, s.y_m, s.x1_m, s.y_m, path);
    benchmark::DoNotOptimize(st);
    benchmark::DoNotOptimize(path.count);
  }
  state.counters["expansions/plan"] = static_cast<double>(s.planner->counters().expansions) /
                                      static_cast<double>(s.planner->counters().searches);
  state.counters["waypoints"] = path.count;
}
BENCHMARK(GridAStar)
    ->Name("Planner/GridAStar")
    ->Arg(128)
    ->Arg(256)
    ->Arg(512)
    ->Unit(benchmark::kMillisecond);

constexpr std::uint32_t kSide = 2000;  // 100 m at 5 cm: 4 M cells
constexpr std::uint32_t kWalls = 9;

Setup& full_res() {
  static Setup s(kSide, kWalls, 0.0);
  return s;
}

void Ours4M(benchmark::State& state) {
  Setup& s = full_res();
  GridPath path;
  if (!s.ok) {
    state.SkipWithError("set-up failed");
    return;
  }
  std::uint64_t e0 = s.planner->counters().expansions;
  std::uint32_t n0 = s.planner->counters().searches;
  double length = 0.0;
  for (auto _ : state) {
    const GridStatus st = s.planner->plan(s.x0_m, s.y_m, s.x1_m, s.y_m, path);
    if (st != GridStatus::kOk) state.SkipWithError("no path");
    benchmark::DoNotOptimize(path.count);
    length = path.length_m;
  }
  state.counters["expansions"] = static_cast<double>(s.planner->counters().expansions - e0) /
                                 static_cast<double>(s.planner->counters().searches - n0);
  state.counters["length_m"] = length;
}
BENCHMARK(Ours4M)->Name("Planner/Ours/4M")->Unit(benchmark::kMillisecond)->Iterations(5);

struct EdgeW {
  float w;
};
using BoostGraph = boost::compressed_sparse_row_graph<boost::directedS, boost::no_property, EdgeW>;
using Vertex = boost::graph_traits<BoostGraph>::vertex_descriptor;
struct FoundGoal {};
struct GoalVisitor : boost::default_astar_visitor {
  Vertex goal;
  explicit GoalVisitor(Vertex g) : goal(g) {}
  void examine_vertex(Vertex u, const BoostGraph&) const {
    if (u == goal) throw FoundGoal{};
  }
};
struct Octile : boost::astar_heuristic<BoostGraph, float> {
  std::uint32_t w;
  std::uint32_t gc;
  std::uint32_t gr;
  Octile(std::uint32_t width, Vertex goal)
      : w(width),
        gc(static_cast<std::uint32_t>(goal % width)),
        gr(static_cast<std::uint32_t>(goal / width)) {}
  float operator()(Vertex v) const {
    const auto c = static_cast<std::uint32_t>(v % w);
    const auto r = static_cast<std::uint32_t>(v / w);
    const float dx = static_cast<float>(c > gc ? c - gc : gc - c);
    const float dy = static_cast<float>(r > gr ? r - gr : gr - r);
    return std::max(dx, dy) + (1.41421356F - 1.0F) * std::min(dx, dy);
  }
};

struct BoostSetup {
  std::unique_ptr<BoostGraph> g;
  Vertex start{0};
  Vertex goal{0};
  bool ok{false};
  BoostSetup() {
    Setup& s = full_res();
    if (!s.ok) return;
    const std::uint32_t w = kSide;
    const std::uint32_t h = kSide;
    const GridPlanner& p = *s.planner;
    auto lethal = [&](std::uint32_t c) { return p.cost(c) == GridPlanner::kLethal; };
    std::vector<std::pair<Vertex, Vertex>> edges;
    std::vector<EdgeW> weights;
    edges.reserve(std::size_t{w} * h * 8U);
    weights.reserve(std::size_t{w} * h * 8U);
    static constexpr int kDc[8] = {1, -1, 0, 0, 1, 1, -1, -1};
    static constexpr int kDr[8] = {0, 0, 1, -1, 1, -1, 1, -1};
    for (std::uint32_t r = 0; r < h; ++r) {
      for (std::uint32_t c = 0; c < w; ++c) {
        const std::uint32_t u = r * w + c;
        if (lethal(u)) continue;
        for (int k = 0; k < 8; ++k) {
          const int nc = static_cast<int>(c) + kDc[k];
          const int nr = static_cast<int>(r) + kDr[k];
          if (nc < 0 || nr < 0 || nc >= static_cast<int>(w) || nr >= static_cast<int>(h)) continue;
          const auto v = static_cast<std::uint32_t>(nr) * w + static_cast<std::uint32_t>(nc);
          if (lethal(v)) continue;
          if (k >= 4 && (lethal(r * w + static_cast<std::uint32_t>(nc)) ||
                         lethal(static_cast<std::uint32_t>(nr) * w + c))) {
            continue;
          }
          edges.emplace_back(u, v);
          weights.push_back({p.step_cost(u, v, k >= 4)});
        }
      }
    }
    g = std::make_unique<BoostGraph>(boost::edges_are_sorted, edges.begin(), edges.end(),
                                     weights.begin(), std::size_t{w} * h);
    const auto cell = [&](double x, double y) {
      return static_cast<Vertex>(static_cast<std::uint32_t>(y / 0.05) * w +
                                 static_cast<std::uint32_t>(x / 0.05));
    };
    start = cell(s.x0_m, s.y_m);
    goal = cell(s.x1_m, s.y_m);
    ok = true;
  }
};

void BoostAStar4M(benchmark::State& state) {
  static BoostSetup b;
  if (!b.ok) {
    state.SkipWithError("set-up failed");
    return;
  }
  const std::size_t n = boost::num_vertices(*b.g);
  std::vector<Vertex> pred(n);
  std::vector<float> dist(n);
  std::vector<float> rank(n);
  std::vector<boost::default_color_type> color(n);
  const auto index = boost::get(boost::vertex_index, *b.g);
  float cost = 0.0F;
  for (auto _ : state) {
    try {
      boost::astar_search(
          *b.g, b.start, Octile(kSide, b.goal),
          boost::predecessor_map(boost::make_iterator_property_map(pred.begin(), index))
              .distance_map(boost::make_iterator_property_map(dist.begin(), index))
              .rank_map(boost::make_iterator_property_map(rank.begin(), index))
              .color_map(boost::make_iterator_property_map(color.begin(), index))
              .weight_map(boost::get(&EdgeW::w, *b.g))
              .visitor(GoalVisitor(b.goal)));
      state.SkipWithError("Boost found no path");
    } catch (const FoundGoal&) {
      cost = dist[b.goal];
    }
    benchmark::DoNotOptimize(cost);
  }
  state.counters["path_cost"] = cost;
}
BENCHMARK(BoostAStar4M)
    ->Name("Planner/BoostAStar/4M")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);

void Deployed4M(benchmark::State& state) {
  static Setup s(kSide, kWalls, 0.10);
  GridPath path;
  if (!s.ok) {
    state.SkipWithError("set-up failed");
    return;
  }
  for (auto _ : state) {
    const GridStatus st = s.planner->plan(s.x0_m, s.y_m, s.x1_m, s.y_m, path);
    if (st != GridStatus::kOk) state.SkipWithError("no path");
    benchmark::DoNotOptimize(path.count);
  }
  state.counters["plan_cells"] = static_cast<double>(s.planner->plan_grid().cells());
  state.counters["length_m"] = path.length_m;
}
BENCHMARK(Deployed4M)->Name("Planner/Deployed/4M")->Unit(benchmark::kMillisecond)->Iterations(10);

}  // namespace
#endif
