// Navigation and Sentry geometry on the 10 ms cycle: one VFH+ step with the
// narrow-passage fallback against the same step without it (the fallback
// builds a second histogram), and the Sentry's rear-swing check in a doorway
// (docs/navigation.md, docs/sentry.md). Peer: the 10 ms cycle, and the
// full-only VFH+ step in the same run.
#if __has_include("marca/agents/navigational/vfh.hpp") && \
                  __has_include("marca/agents/sentry/sentry.hpp")
#include <benchmark/benchmark.h>

#include <cstdint>
#include <string>
#include <vector>

#include "../agents/navigational/world.hpp"
#include "../agents/sentry/grid_helpers.hpp"
#include "marca/agents/navigational/local_planner.hpp"
#include "marca/agents/navigational/vfh.hpp"
#include "marca/agents/sentry/sentry.hpp"

namespace {

namespace nav = marca::agents::navigational;
namespace sentry = marca::agents::sentry;

// The chair 1.5 m before a 1.0 m door in a 0.2 m wall.
marca::hal::LaserScan door_scan() {
  std::vector<nav::testing::Wall> w;
  nav::testing::add_rect(w, 2.0, -30.0, 2.2, -0.5);
  nav::testing::add_rect(w, 2.0, 0.5, 2.2, 30.0);
  return nav::testing::cast(nav::Pose2{0.5, 0.0, 0.0}, w);
}

void BM_VfhStep(benchmark::State& state) {
  nav::VfhConfig cfg;
  if (state.range(0) == 0) cfg.narrow_radius_m = 0.0;
  nav::VfhPlus vfh(cfg);
  const marca::hal::LaserScan scan = door_scan();
  for (auto _ : state) {
    nav::VfhResult r = vfh.step(scan, 0.0, 0.2);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_VfhStep)->Name("Vfh/Step/full_only")->Arg(0);

// One local-planner replan on the loop: the 6 x 6 m window filled from a map
// (a 1.8 m corridor) and the scan of a person standing in it with 1.0 m
// beside them, the costmap built, the way round searched. Peer: the 10 ms
// cycle (a replan runs every NavConfig::local_replan_ms at most).
void BM_LocalReplan(benchmark::State& state) {
  std::vector<std::int8_t> cells(400U * 100U, 0);
  for (std::uint32_t c = 0; c < 400; ++c) {
    for (std::uint32_t r : {0U, 1U, 38U, 39U}) cells[r * 400U + c] = 100;  // walls: 1.8 m apart
  }
  marca::agents::world::GridView map;
  map.width = 400;
  map.height = 100;
  map.resolution_m = 0.05;
  map.origin_y_m = -1.0;
  map.cells = cells.data();
  std::vector<nav::testing::Wall> w;
  nav::testing::add_rect(w, 0.0, -1.0, 20.0, -0.9);
  nav::testing::add_rect(w, 0.0, 0.9, 20.0, 1.0);
  nav::testing::add_rect(w, 6.0, 0.15, 6.5, 0.65);  // the person (a box on the laser)
  const nav::Pose2 pose{4.0, 0.0, 0.0};
  const marca::hal::LaserScan scan = nav::testing::cast(pose, w);
  const std::array<nav::Point2, 2> route{nav::Point2{0.0, 0.0}, nav::Point2{19.0, 0.0}};
  static nav::LocalPlanner lp;  // 0.4 MB: not on the stack
  nav::LocalPath path;
  int ok = 0;
  for (auto _ : state) {
    path = nav::LocalPath{};
    ok += lp.plan(&map, scan, pose, route.data(), route.size(), path) ==
          marca::agents::planner::GridStatus::kOk;
    benchmark::DoNotOptimize(path.count);
  }
  if (ok == 0) {
    path = nav::LocalPath{};
    const auto st = lp.plan(&map, scan, pose, route.data(), route.size(), path);
    state.SkipWithError(
        ("no way round the person: " + std::string(marca::agents::planner::to_string(st))).c_str());
  }
  state.counters["waypoints"] = static_cast<double>(path.count);
}
BENCHMARK(BM_LocalReplan)
    ->Name("Nav/LocalPlanner/replan_round_a_person")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_VfhStep)->Name("Vfh/Step/with_narrow_fallback")->Arg(1);

void BM_RearSwing(benchmark::State& state) {
  const marca::agents::testing::TestGrid m = marca::agents::testing::doorway_grid();
  sentry::SentryConfig c;
  c.footprint.front_m = 0.60;
  c.footprint.rear_m = 0.50;
  c.map = &m.grid;
  // Just through the door, turning on the spot: free, so every sample is looked up.
  const sentry::Pose p{3.0, 11.0, 1.5708};
  const sentry::Twist t{0.0, 0.8};
  for (auto _ : state) {
    bool b = sentry::rear_swing_blocked(c, p, t);
    benchmark::DoNotOptimize(b);
  }
}
BENCHMARK(BM_RearSwing)->Name("Sentry/RearSwing/turn_on_the_spot");

}  // namespace
#endif
