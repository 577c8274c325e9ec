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
#include "../agents/sentry/grid_helpers.hpp"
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
