// The default world is what the scenarios need: the mission is feasible for
// the chair's width, the critical door is narrow, the U in the lab is a trap
// for a reactive navigator heading for door-lab.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>

#include "marca/sim/map.hpp"
#include "marca/sim/places.hpp"
#include "marca/sim/scenario.hpp"
#include "test_files.hpp"

namespace marca::sim {
namespace {

class LabWorld : public ::testing::Test {
 protected:
  void SetUp() override {
    auto m = load_map(test::kSimDir + "/worlds/lab/lab.yaml");
    ASSERT_TRUE(m.ok()) << m.error().message();
    map_ = std::move(*m);
    auto p = load_places(test::kSimDir + "/worlds/lab/places.yaml");
    ASSERT_TRUE(p.ok()) << p.error().message();
    places_ = std::move(*p);
    field_ = DistanceField(map_.grid);
  }

  // Breadth-first search over cells whose centre is at least `half_width_m`
  // from every obstacle: can a disc of that radius go from a to b?
  bool reachable(Point2 a, Point2 b, double half_width_m) const {
    const auto& g = map_.grid;
    int ax = 0;
    int ay = 0;
    int bx = 0;
    int by = 0;
    if (!g.world_to_cell(a, ax, ay) || !g.world_to_cell(b, bx, by)) return false;
    const double need = half_width_m + 0.5 * g.resolution_m();
    auto ok = [&](int x, int y) { return g.in_bounds(x, y) && field_.cell_distance_m(x, y) >= need; };
    if (!ok(ax, ay) || !ok(bx, by)) return false;
    std::vector<std::uint8_t> seen(static_cast<std::size_t>(g.width() * g.height()), 0);
    std::deque<std::pair<int, int>> q{{ax, ay}};
    seen[static_cast<std::size_t>(ay * g.width() + ax)] = 1;
    while (!q.empty()) {
      const auto [x, y] = q.front();
      q.pop_front();
      if (x == bx && y == by) return true;
      const int dx[4] = {1, -1, 0, 0};
      const int dy[4] = {0, 0, 1, -1};
      for (int k = 0; k < 4; ++k) {
        const int nx = x + dx[k];
        const int ny = y + dy[k];
        if (!ok(nx, ny)) continue;
        auto& s = seen[static_cast<std::size_t>(ny * g.width() + nx)];
        if (s == 0) {
          s = 1;
          q.emplace_back(nx, ny);
        }
      }
    }
    return false;
  }

  Point2 at(const std::string& place) const {
    const Place* p = places_.find_place(place);
    EXPECT_NE(p, nullptr) << place;
    return p == nullptr ? Point2{} : Point2{p->pose.x_m, p->pose.y_m};
  }

  Map map_;
  Places places_;
  DistanceField field_;
};

TEST_F(LabWorld, EveryPlaceIsReachableForTheChairsWidth) {
  for (const auto& p : places_.places) {
    EXPECT_TRUE(reachable(at("lab"), {p.pose.x_m, p.pose.y_m}, 0.35)) << p.name;
  }
}

TEST_F(LabWorld, TheMeetingRoomDoorIsCriticalAndAChairFitsThroughSquareOn) {
  // Critical: heavy, the chair cannot open it; a person must (critical_door.yaml
  // closes it). Wide enough (1.2 m) for the 0.7 m chair to pass once it is open.
  const Door* d = places_.find_door("door-meeting");
  ASSERT_NE(d, nullptr);
  EXPECT_TRUE(d->critical);
  EXPECT_FALSE(d->opener);
  EXPECT_GT(d->width_m(), 1.0);
  EXPECT_TRUE(reachable(at("corridor-1"), at("meeting room"), 0.35));
  // Ana's door is a normal one.
  EXPECT_TRUE(reachable(at("corridor-2"), at("Ana's office"), 0.45));
}

TEST_F(LabWorld, TheLabsUFacesTheLocalMinimumStart) {
  auto s = load_scenario(test::kSimDir + "/scenarios/local_minimum.yaml");
  ASSERT_TRUE(s.ok()) << s.error().message();
  const Point2 start{s->start.x_m, s->start.y_m};
  const Point2 goal = at(s->goal);  // corridor-1, through door-lab straight north
  const Door* door = places_.find_door("door-lab");
  ASSERT_NE(door, nullptr);
  // The start is south of door-lab and looks north at it.
  EXPECT_NEAR(start.x_m, 0.5 * (door->segment[0].x_m + door->segment[1].x_m), 0.05);
  EXPECT_NEAR(s->start.theta_rad, M_PI / 2, 1e-3);
  // Straight ahead the U's closed end blocks the way (at y = 6.0), well before the door.
  EXPECT_NEAR(cast_ray_grid(map_.grid, start, M_PI / 2, 20.0), 6.0 - start.y_m, 0.051);
  // From inside the U, everything ahead and to both sides is the U: a pocket.
  const Point2 inside{start.x_m, 5.0};
  for (const double a_deg : {0.0, 30.0, 60.0, 90.0, 120.0, 150.0, 180.0}) {
    EXPECT_LT(cast_ray_grid(map_.grid, inside, a_deg * M_PI / 180.0, 20.0), 2.0) << a_deg;
  }
  // Yet the goal is reachable going round the U.
  EXPECT_TRUE(reachable(start, goal, 0.35));
}

}  // namespace
}  // namespace marca::sim
