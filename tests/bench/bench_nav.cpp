// Navigation and Sentry geometry on the 10 ms cycle: one VFH+ step with the
// narrow-passage fallback against the same step without it (the fallback
// builds a second histogram), and the Sentry's rear-swing check in a doorway
// (docs/navigation.md, docs/sentry.md). Peer: the 10 ms cycle, and the
// full-only VFH+ step in the same run.
#if __has_include("marca/agents/navigational/vfh.hpp") && \
                  __has_include("marca/agents/sentry/sentry.hpp")
#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "../agents/navigational/world.hpp"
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
BENCHMARK(BM_VfhStep)->Name("Vfh/Step/with_narrow_fallback")->Arg(1);

// 6 m x 12 m at 0.05 m, a 0.2 m wall along y = 10 with a door from x 2.5 to 3.5.
struct DoorMap {
  std::vector<std::int8_t> cells = std::vector<std::int8_t>(120 * 240, 0);
  marca::agents::world::GridView grid{};
  DoorMap() {
    for (std::uint32_t row = 198; row < 202; ++row) {
      for (std::uint32_t col = 0; col < 120; ++col) {
        const double x = (col + 0.5) * 0.05;
        if (x < 2.5 || x > 3.5) cells[row * 120 + col] = 100;
      }
    }
    grid = {120, 240, 0.05, 0.0, 0.0, 0.0, cells.data()};
  }
};

void BM_RearSwing(benchmark::State& state) {
  const DoorMap m;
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
