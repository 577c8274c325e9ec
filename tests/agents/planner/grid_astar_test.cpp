// Grid A* on synthetic grids: detours, unreachable goals, inflation and the
// clearance of the shortcut path.
#include "marca/agents/planner/grid_astar.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

namespace marca::agents::planner {
namespace {

struct Grid {
  std::vector<std::int8_t> cells;
  world::GridView view;
  Grid(std::uint32_t w, std::uint32_t h, double res = 0.1) : cells(std::size_t{w} * h, 0) {
    view.width = w;
    view.height = h;
    view.resolution_m = res;
    view.cells = cells.data();
  }
  void wall_x(std::uint32_t col, std::uint32_t row0, std::uint32_t row1) {
    for (std::uint32_t r = row0; r <= row1; ++r) cells[std::size_t{r} * view.width + col] = 100;
  }
};

using Ws = GridWorkspace<100 * 100>;

struct GridAStar : ::testing::Test {
  std::unique_ptr<Ws> ws = std::make_unique<Ws>();
  GridPlanner planner{ws->view()};
};

TEST_F(GridAStar, StraightLineInFreeSpaceIsOneSegment) {
  Grid g(50, 50);
  ASSERT_EQ(planner.configure(g.view, 0.4), GridStatus::kOk);
  GridPath p;
  ASSERT_EQ(planner.plan(1.0, 1.0, 4.0, 1.0, p), GridStatus::kOk);
  ASSERT_EQ(p.count, 2);
  EXPECT_DOUBLE_EQ(p.points[1].x_m, 4.0);
  EXPECT_NEAR(p.length_m, 3.0, 0.11);
}

TEST_F(GridAStar, GoesAroundAWallAndKeepsTheRadiusOfClearance) {
  Grid g(60, 60);
  g.wall_x(30, 0, 44);  // a wall from the bottom up to y = 4.5 m
  ASSERT_EQ(planner.configure(g.view, 0.4), GridStatus::kOk);
  GridPath p;
  ASSERT_EQ(planner.plan(1.0, 1.0, 5.0, 1.0, p), GridStatus::kOk);
  ASSERT_GE(p.count, 3);
  EXPECT_GT(p.length_m, 8.0);  // up and over the wall end, not through it
  // Every segment keeps out of the inflated zone: sample them against the wall.
  for (std::size_t k = 1; k < p.count; ++k) {
    EXPECT_TRUE(planner.line_of_sight(p.points[k - 1].x_m, p.points[k - 1].y_m, p.points[k].x_m,
                                      p.points[k].y_m));
    for (int s = 0; s <= 100; ++s) {
      const double t = s / 100.0;
      const double x = p.points[k - 1].x_m + (p.points[k].x_m - p.points[k - 1].x_m) * t;
      const double y = p.points[k - 1].y_m + (p.points[k].y_m - p.points[k - 1].y_m) * t;
      // Wall cells span x in [3.0, 3.1), y in [0, 4.5).
      const double dx = x < 3.0 ? 3.0 - x : (x > 3.1 ? x - 3.1 : 0.0);
      const double dy = y > 4.5 ? y - 4.5 : 0.0;
      EXPECT_GT(std::hypot(dx, dy), 0.35) << "segment " << k << " at " << x << "," << y;
    }
  }
}

TEST_F(GridAStar, NoPathIsAFailureWithItsReason) {
  Grid g(40, 40);
  g.wall_x(20, 0, 39);
  ASSERT_EQ(planner.configure(g.view, 0.2), GridStatus::kOk);
  GridPath p;
  const GridStatus s = planner.plan(0.5, 0.5, 3.5, 0.5, p);
  EXPECT_EQ(s, GridStatus::kNoPath);
  EXPECT_EQ(to_string(s), "no grid path");
  EXPECT_EQ(p.count, 0);
  EXPECT_EQ(planner.counters().failures, 1U);
}

TEST_F(GridAStar, InflationClosesAGapNarrowerThanTheChair) {
  Grid g(40, 40);
  g.wall_x(20, 0, 17);  // gap of 4 cells = 0.4 m between y = 1.8 and 2.2
  g.wall_x(20, 22, 39);
  ASSERT_EQ(planner.configure(g.view, 0.4), GridStatus::kOk);
  GridPath p;
  EXPECT_EQ(planner.plan(0.5, 2.0, 3.5, 2.0, p), GridStatus::kNoPath);
  // A thin chair fits through the same gap.
  ASSERT_EQ(planner.configure(g.view, 0.1), GridStatus::kOk);
  EXPECT_EQ(planner.plan(0.5, 2.0, 3.5, 2.0, p), GridStatus::kOk);
}

TEST_F(GridAStar, GoalNextToAWallAndUnknownCellsAreRefused) {
  Grid g(40, 40);
  g.wall_x(20, 0, 39);
  g.cells[30 * 40 + 10] = world::GridView::kUnknown;
  ASSERT_EQ(planner.configure(g.view, 0.4), GridStatus::kOk);
  GridPath p;
  EXPECT_EQ(planner.plan(0.5, 0.5, 1.9, 3.0, p), GridStatus::kGoalBlocked);
  EXPECT_TRUE(planner.blocked(10, 30));
  EXPECT_EQ(planner.plan(0.5, 0.5, 1.05, 3.05, p), GridStatus::kGoalBlocked);
  EXPECT_EQ(planner.plan(0.5, 0.5, 9.0, 0.5, p), GridStatus::kGoalOutside);
}

TEST_F(GridAStar, GridLargerThanTheWorkspaceIsRefused) {
  Grid g(200, 200);
  EXPECT_EQ(planner.configure(g.view, 0.4), GridStatus::kTooLarge);
  GridPath p;
  EXPECT_EQ(planner.plan(0.5, 0.5, 1.0, 1.0, p), GridStatus::kNoGrid);
}

// ---------------------------------------------------------------------------
// The footprint-aware costmap, on maps in metres (as SLAM gives them).

struct MetricMap {
  std::vector<std::int8_t> cells;
  world::GridView view;
  MetricMap(double w_m, double h_m, double res)
      : cells(static_cast<std::size_t>(std::lround(w_m / res)) *
                  static_cast<std::size_t>(std::lround(h_m / res)),
              0) {
    view.width = static_cast<std::uint32_t>(std::lround(w_m / res));
    view.height = static_cast<std::uint32_t>(std::lround(h_m / res));
    view.resolution_m = res;
    view.cells = cells.data();
  }
  // Cells whose centres lie in [x0, x1) x [y0, y1) get `value`.
  void fill(double x0, double y0, double x1, double y1, std::int8_t value = 100) {
    for (std::uint32_t r = 0; r < view.height; ++r) {
      const double y = (r + 0.5) * view.resolution_m;
      if (y < y0 || y >= y1) continue;
      for (std::uint32_t c = 0; c < view.width; ++c) {
        const double x = (c + 0.5) * view.resolution_m;
        if (x >= x0 && x < x1) cells[std::size_t{r} * view.width + c] = value;
      }
    }
  }
  void border() {
    const double w = view.width * view.resolution_m;
    const double h = view.height * view.resolution_m;
    fill(0, 0, w, 0.1);
    fill(0, h - 0.1, w, h);
    fill(0, 0, 0.1, h);
    fill(w - 0.1, 0, w, h);
  }
};

struct Costmap : ::testing::Test {
  PlannerBuffers buffers;
  std::unique_ptr<GridPlanner> planner;
  CostmapConfig cfg{};  // the chair: 1.1 x 0.7 m about the axle, 0.80 ahead; 10 cm planning cells
  Costmap() { cfg.cell_m = 0.10; }
  GridStatus configure(const MetricMap& m) {
    const PlanGridSize pg = plan_grid_size(m.view, cfg.cell_m);
    EXPECT_TRUE(buffers.allocate(pg.cells(), m.view.size(), std::max(m.view.width, m.view.height)));
    planner = std::make_unique<GridPlanner>(buffers.view());
    return planner->configure(m.view, cfg);
  }
};

TEST_F(Costmap, ACartInA22mCorridorLeaves15mAndThePathKeepsToItsMiddle) {
  // The hospital corridor: 2.2 m between the walls, a cart 0.7 m deep against
  // the south wall from x = 4 to 5.5 m, 1.5 m free beside it. 3 cm cells.
  MetricMap m(10.0, 2.4, 0.03);
  m.fill(0, 0, 10, 0.1);
  m.fill(0, 2.3, 10, 2.4);
  m.fill(4.0, 0.1, 5.5, 0.8);  // the cart
  ASSERT_EQ(configure(m), GridStatus::kOk);
  GridPath p;
  ASSERT_EQ(planner->plan(1.0, 1.2, 9.0, 1.2, p), GridStatus::kOk);
  EXPECT_GE(p.min_clearance_m, cfg.inscribed_m() - 0.03);
  // Abreast of the cart the axle is near the middle of the free 1.5 m (y = 1.55).
  for (std::size_t k = 1; k < p.count; ++k) {
    const Waypoint& a = p.points[k - 1];
    const Waypoint& b = p.points[k];
    if ((a.x_m - 4.75) * (b.x_m - 4.75) > 0.0) continue;
    const double t = (4.75 - a.x_m) / (b.x_m - a.x_m);
    EXPECT_NEAR(a.y_m + t * (b.y_m - a.y_m), 1.55, 0.15);
  }
}

TEST_F(Costmap, ShelfAislesOf15mAnd18mArePlannedThrough) {
  // Two shelves 6 m long, 1.5 m apart; then 1.8 m apart. 3 cm cells.
  for (const double aisle : {1.5, 1.8}) {
    MetricMap m(10.0, 4.0 + aisle, 0.03);
    m.border();
    m.fill(2.0, 0.1, 8.0, 2.0);                  // shelf below the aisle
    m.fill(2.0, 2.0 + aisle, 8.0, 3.9 + aisle);  // shelf above
    ASSERT_EQ(configure(m), GridStatus::kOk);
    GridPath p;
    // From the aisle's middle to the far end: no way round (the shelves reach the walls? no: round
    // the ends is longer than through).
    ASSERT_EQ(planner->plan(1.0, 2.0 + aisle / 2, 9.0, 2.0 + aisle / 2, p), GridStatus::kOk)
        << aisle;
    EXPECT_LT(p.length_m, 8.5) << aisle << " m aisle: the path goes through it";
  }
}

// Narrows a gap in a wall across a room until the planner refuses it: the
// narrowest straight gap the chair passes. 2 cm cells, so the steps are 2 cm.
TEST_F(Costmap, TheNarrowestStraightGapIsFoundByNarrowingItUntilRefused) {
  double narrowest = 0.0;
  bool refused_before = false;
  for (int mm = 1200; mm >= 600; mm -= 20) {
    const double gap = mm / 1000.0;
    MetricMap m(6.0, 4.0, 0.02);
    m.border();
    m.fill(2.95, 0.0, 3.05, 2.0 - gap / 2);
    m.fill(2.95, 2.0 + gap / 2, 3.05, 4.0);
    ASSERT_EQ(configure(m), GridStatus::kOk);
    GridPath p;
    const GridStatus s = planner->plan(1.0, 2.0, 5.0, 2.0, p);
    if (s == GridStatus::kOk) {
      EXPECT_FALSE(refused_before) << "a " << gap << " m gap passes after a wider one was refused";
      narrowest = gap;
    } else {
      EXPECT_EQ(s, GridStatus::kNoPath) << gap;
      refused_before = true;
    }
  }
  std::printf("narrowest straight gap planned through: %.2f m (chair 0.70 m wide)\n", narrowest);
  RecordProperty("narrowest_straight_gap_m", std::to_string(narrowest));
  // Every gap of the chair's width plus 2 x 0.10 m passes; none narrower than the chair.
  EXPECT_LE(narrowest, 0.90);
  EXPECT_GE(narrowest, 0.70 + 2 * cfg.lethal_margin_m - 0.02);
}

// A door in the side wall of a 1.2 m corridor, narrowed until the planner
// refuses: the chair must turn 90 degrees into it on the spot.
TEST_F(Costmap, TheNarrowestDoorFromA12mCorridorIsFoundByNarrowingItUntilRefused) {
  double narrowest = 0.0;
  bool refused_before = false;
  GridStatus first_refusal = GridStatus::kOk;
  for (int mm = 1400; mm >= 700; mm -= 20) {
    const double door = mm / 1000.0;
    MetricMap m(8.0, 5.0, 0.02);
    m.border();
    m.fill(0.0, 1.3, 8.0, 1.4);                           // the corridor's north wall, y 1.3 .. 1.4
    m.fill(4.0 - door / 2, 1.3, 4.0 + door / 2, 1.4, 0);  // the door in it
    ASSERT_EQ(configure(m), GridStatus::kOk);
    GridPath p;
    // The corridor is y 0.1 .. 1.3 (1.2 m); the room beyond the door.
    const GridStatus s = planner->plan(1.0, 0.7, 4.0, 3.2, p);
    if (s == GridStatus::kOk) {
      EXPECT_FALSE(refused_before)
          << "a " << door << " m door passes after a wider one was refused";
      narrowest = door;
      // Every turn of the result fits the footprint.
      for (std::size_t k = 1; k + 1 < p.count; ++k) {
        const double hin = std::atan2(p.points[k].y_m - p.points[k - 1].y_m,
                                      p.points[k].x_m - p.points[k - 1].x_m);
        const double hout = std::atan2(p.points[k + 1].y_m - p.points[k].y_m,
                                       p.points[k + 1].x_m - p.points[k].x_m);
        EXPECT_TRUE(planner->turn_fits(p.points[k].x_m, p.points[k].y_m, hin, hout)) << door;
      }
    } else {
      if (!refused_before) first_refusal = s;
      refused_before = true;
    }
  }
  std::printf("narrowest door turned into from a 1.2 m corridor: %.2f m (refused below: %s)\n",
              narrowest, std::string(to_string(first_refusal)).c_str());
  RecordProperty("narrowest_door_from_1_2m_corridor_m", std::to_string(narrowest));
  EXPECT_GT(narrowest, 0.0);
  EXPECT_EQ(first_refusal, GridStatus::kNoTurnRoom) << "refused for the turn, not the width";
}

TEST_F(Costmap, TheAxleFitsAnL09mWideButTheChairCannotTurnInItsCorner) {
  // An L of 0.9 m wide corridors: the axle's 0.76 m lethal band fits, the
  // 1.1 m chair turning on the spot in a 0.9 x 0.9 m corner does not.
  MetricMap m(6.0, 6.0, 0.02);
  m.fill(0, 0, 6, 6);
  m.fill(0.5, 0.5, 5.0, 1.4, 0);  // east-west leg, y 0.5 .. 1.4
  m.fill(4.1, 0.5, 5.0, 5.5, 0);  // north-south leg, x 4.1 .. 5.0
  ASSERT_EQ(configure(m), GridStatus::kOk);
  GridPath p;
  EXPECT_EQ(planner->plan(1.0, 0.95, 4.55, 5.0, p), GridStatus::kNoTurnRoom);
  EXPECT_NEAR(planner->turn_x_m(), 4.55, 0.5);
  EXPECT_NEAR(planner->turn_y_m(), 0.95, 0.5);
  // A round robot of the same width has no such problem.
  CostmapConfig round = cfg;
  round.check_turns = false;
  ASSERT_EQ(planner->configure(m.view, round), GridStatus::kOk);
  EXPECT_EQ(planner->plan(1.0, 0.95, 4.55, 5.0, p), GridStatus::kOk);
}

TEST_F(Costmap, UnknownSpaceIsAnObstacleUnlessAllowedAndThePathSaysItCrossedIt) {
  MetricMap m(8.0, 3.0, 0.05);
  m.border();
  m.fill(3.5, 0.1, 4.5, 2.9, world::GridView::kUnknown);  // unmapped across the room
  ASSERT_EQ(configure(m), GridStatus::kOk);
  GridPath p;
  EXPECT_EQ(planner->plan(1.0, 1.5, 7.0, 1.5, p), GridStatus::kNoPath);
  ASSERT_EQ(planner->plan(1.0, 1.5, 7.0, 1.5, p, true), GridStatus::kOk);
  EXPECT_TRUE(p.through_unknown);
  // Where mapped space joins them, the same call does not cross unknown cells.
  m.fill(3.5, 1.0, 4.5, 2.0, 0);
  ASSERT_EQ(configure(m), GridStatus::kOk);
  ASSERT_EQ(planner->plan(1.0, 1.5, 7.0, 1.5, p, true), GridStatus::kOk);
  EXPECT_FALSE(p.through_unknown);
}

TEST_F(Costmap, TheFootprintIsTheChairsRectangleAboutTheAxle) {
  MetricMap m(4.0, 4.0, 0.02);
  m.border();
  ASSERT_EQ(configure(m), GridStatus::kOk);
  // Facing the east wall (inner face x = 3.9): the footrests reach 0.80 m ahead.
  EXPECT_TRUE(planner->footprint_fits(2.9, 2.0, 0.0));
  EXPECT_FALSE(planner->footprint_fits(3.2, 2.0, 0.0));
  // Backing onto it: only 0.30 m behind the axle.
  EXPECT_TRUE(planner->footprint_fits(3.5, 2.0, 3.14159));
  // Turning on the spot needs the circumscribed radius (0.87 m) all round.
  EXPECT_TRUE(planner->turn_fits(2.0, 2.0, 0.0, 3.0));
  EXPECT_FALSE(planner->turn_fits(3.5, 2.0, 3.14159, 0.0));
  EXPECT_NEAR(cfg.footprint.circumscribed_m(), 0.873, 0.001);
}

TEST_F(Costmap, ASpotTheLaserFoundBlockedIsPlannedAroundUntilCleared) {
  // A 3 m wide hall: a person marked off its middle is passed on the wide
  // side; two more marks close the hall; clearing restores it.
  MetricMap m(10.0, 3.2, 0.05);
  m.border();
  ASSERT_EQ(configure(m), GridStatus::kOk);
  GridPath p;
  ASSERT_EQ(planner->plan(1.0, 1.6, 9.0, 1.6, p), GridStatus::kOk);
  EXPECT_EQ(p.count, 2);
  ASSERT_TRUE(planner->mark_blocked(5.0, 1.1, 0.3));
  ASSERT_EQ(planner->plan(1.0, 1.6, 9.0, 1.6, p), GridStatus::kOk);
  EXPECT_GT(p.count, 2);
  for (std::size_t k = 1; k < p.count; ++k) {  // never within the mark plus the half width
    for (int s2 = 0; s2 <= 50; ++s2) {
      const double t = s2 / 50.0;
      const double x = p.points[k - 1].x_m + (p.points[k].x_m - p.points[k - 1].x_m) * t;
      const double y = p.points[k - 1].y_m + (p.points[k].y_m - p.points[k - 1].y_m) * t;
      EXPECT_GT(std::hypot(x - 5.0, y - 1.1), 0.3 + 0.35);
    }
  }
  EXPECT_TRUE(planner->mark_blocked(5.0, 2.1, 0.3));  // and two more across the hall
  EXPECT_TRUE(planner->mark_blocked(5.0, 2.9, 0.3));
  EXPECT_EQ(planner->plan(1.0, 1.6, 9.0, 1.6, p), GridStatus::kNoPath);
  planner->clear_marks();
  EXPECT_EQ(planner->marked_cells(), 0U);
  ASSERT_EQ(planner->plan(1.0, 1.6, 9.0, 1.6, p), GridStatus::kOk);
  EXPECT_EQ(p.count, 2);
}

TEST_F(Costmap, AMapOf4MCellsIsPlannedAcrossAtTenCentimetres) {
  // 100 x 100 m at 5 cm: 4 M map cells, 1 M planning cells; walls with gaps.
  MetricMap m(100.0, 100.0, 0.05);
  m.border();
  for (int k = 1; k < 10; ++k) {
    const double x = k * 10.0;
    m.fill(x, k % 2 == 1 ? 0.0 : 3.0, x + 0.2, k % 2 == 1 ? 97.0 : 100.0);
  }
  ASSERT_EQ(configure(m), GridStatus::kOk);
  EXPECT_EQ(planner->plan_grid().cells(), 1000U * 1000U);
  GridPath p;
  ASSERT_EQ(planner->plan(5.0, 50.0, 95.0, 50.0, p), GridStatus::kOk);
  EXPECT_GT(p.length_m, 9 * 90.0);  // snakes through every gap
}

}  // namespace
}  // namespace marca::agents::planner
