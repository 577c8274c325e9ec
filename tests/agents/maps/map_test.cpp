// Maps in the map_server format: occupancy semantics, row order, origin,
// modes, errors with file:line, box merging, the distance field and the DDA.
#include "marca/maps/map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <tuple>

#include "../../sim/test_files.hpp"

namespace marca::maps {
namespace {
namespace test = marca::sim::test;

using test::TempDir;

std::string yaml(const std::string& image, const std::string& extra = "") {
  return "image: " + image + "\nresolution: 0.1\norigin: [1.0, 2.0, 0.0]\n" + extra;
}

// 3x2 image, row 0 (top) = 0 254 205, row 1 (bottom) = 254 0 100.
std::string p5_3x2() { return std::string("P5\n3 2\n255\n") + std::string("\x00\xfe\xcd\xfe\x00\x64", 6); }

TEST(Map, TrinaryRowOrderAndOrigin) {
  TempDir d;
  d.write("m.pgm", p5_3x2());
  const auto m = load_map(d.write("m.yaml", yaml("m.pgm")));
  ASSERT_TRUE(m.ok()) << m.error().message();
  const auto& g = m->grid;
  EXPECT_EQ(g.width(), 3);
  EXPECT_EQ(g.height(), 2);
  // Image row 1 is the bottom map row (iy = 0).
  EXPECT_EQ(g.cell(0, 0), CellClass::kFree);      // 254
  EXPECT_EQ(g.cell(1, 0), CellClass::kOccupied);  // 0
  EXPECT_EQ(g.cell(2, 0), CellClass::kUnknown);   // 100: p = 0.61, between the thresholds
  EXPECT_EQ(g.cell(0, 1), CellClass::kOccupied);  // 0
  EXPECT_EQ(g.cell(1, 1), CellClass::kFree);
  EXPECT_EQ(g.cell(2, 1), CellClass::kUnknown);   // 205: p = 0.196..., neither
  EXPECT_EQ(g.value(1, 0), 100);
  EXPECT_EQ(g.value(0, 0), 0);
  EXPECT_EQ(g.value(2, 1), -1);
  // Origin is the lower-left corner of cell (0, 0).
  int ix = -1;
  int iy = -1;
  ASSERT_TRUE(g.world_to_cell({1.05, 2.05}, ix, iy));
  EXPECT_EQ(ix, 0);
  EXPECT_EQ(iy, 0);
  ASSERT_TRUE(g.world_to_cell({1.25, 2.15}, ix, iy));
  EXPECT_EQ(ix, 2);
  EXPECT_EQ(iy, 1);
  EXPECT_FALSE(g.world_to_cell({0.99, 2.05}, ix, iy));
  EXPECT_FALSE(g.world_to_cell({1.31, 2.05}, ix, iy));
  EXPECT_NEAR(g.cell_center(2, 1).x_m, 1.25, 1e-12);
  EXPECT_NEAR(g.cell_center(2, 1).y_m, 2.15, 1e-12);
}

TEST(Map, ThresholdsAreStrict) {
  // value 100: p = 155/255 = 0.6078 -> occupied only when occupied_thresh < 0.6078.
  TempDir d;
  d.write("m.pgm", std::string("P5 1 1 255\n") + std::string("\x64", 1));
  auto m = load_map(d.write("a.yaml", yaml("m.pgm", "occupied_thresh: 0.60\n")));
  ASSERT_TRUE(m.ok()) << m.error().message();
  EXPECT_EQ(m->grid.cell(0, 0), CellClass::kOccupied);
  m = load_map(d.write("b.yaml", yaml("m.pgm", "occupied_thresh: 0.61\n")));
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->grid.cell(0, 0), CellClass::kUnknown);
  m = load_map(d.write("c.yaml", yaml("m.pgm", "occupied_thresh: 0.9\nfree_thresh: 0.61\n")));
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->grid.cell(0, 0), CellClass::kFree);
}

TEST(Map, NegateInvertsOccupancy) {
  TempDir d;
  d.write("m.pgm", p5_3x2());
  const auto m = load_map(d.write("m.yaml", yaml("m.pgm", "negate: 1\n")));
  ASSERT_TRUE(m.ok()) << m.error().message();
  EXPECT_EQ(m->grid.cell(1, 0), CellClass::kFree);      // 0 -> p = 0
  EXPECT_EQ(m->grid.cell(0, 0), CellClass::kOccupied);  // 254 -> p = 0.996
}

TEST(Map, AsciiAnd16Bit) {
  TempDir d;
  d.write("a.pgm", "P2\n# ascii\n2 1\n1000\n0 1000\n");
  const auto m = load_map(d.write("m.yaml", yaml("a.pgm")));
  ASSERT_TRUE(m.ok()) << m.error().message();
  EXPECT_EQ(m->grid.cell(0, 0), CellClass::kOccupied);
  EXPECT_EQ(m->grid.cell(1, 0), CellClass::kFree);
  d.write("b.pgm", std::string("P5 2 1 65535\n") + std::string("\x00\x00\xff\xff", 4));
  const auto m16 = load_map(d.write("n.yaml", yaml("b.pgm")));
  ASSERT_TRUE(m16.ok()) << m16.error().message();
  EXPECT_EQ(m16->grid.cell(0, 0), CellClass::kOccupied);
  EXPECT_EQ(m16->grid.cell(1, 0), CellClass::kFree);
}

TEST(Map, ScaleAndRawModes) {
  TempDir d;
  d.write("m.pgm", std::string("P5 3 1 255\n") + std::string("\x00\xb4\x32", 3));  // 0, 180, 50
  auto m = load_map(d.write("s.yaml", yaml("m.pgm", "mode: scale\n")));
  ASSERT_TRUE(m.ok()) << m.error().message();
  EXPECT_EQ(m->grid.value(0, 0), 100);
  // 180: p = 0.294 -> 99 * (0.294 - 0.196) / (0.65 - 0.196) = 21.4
  EXPECT_EQ(m->grid.value(1, 0), 21);
  EXPECT_EQ(m->grid.cell(1, 0), CellClass::kUnknown);
  m = load_map(d.write("r.yaml", yaml("m.pgm", "mode: raw\n")));
  ASSERT_TRUE(m.ok()) << m.error().message();
  EXPECT_EQ(m->grid.value(0, 0), 0);
  EXPECT_EQ(m->grid.cell(0, 0), CellClass::kFree);
  EXPECT_EQ(m->grid.value(1, 0), 180);
  EXPECT_EQ(m->grid.cell(1, 0), CellClass::kUnknown);  // > 100
  EXPECT_EQ(m->grid.cell(2, 0), CellClass::kUnknown);  // 50 %: between the thresholds
}

TEST(Map, RotatedOrigin) {
  TempDir d;
  d.write("m.pgm", std::string("P5 2 1 255\n") + std::string("\x00\xfe", 2));
  const auto m = load_map(d.write("m.yaml", "image: m.pgm\nresolution: 1.0\norigin: [0, 0, 1.5707963267948966]\n"));
  ASSERT_TRUE(m.ok()) << m.error().message();
  // The grid's x axis points along map +y.
  int ix = -1;
  int iy = -1;
  ASSERT_TRUE(m->grid.world_to_cell({-0.5, 1.5}, ix, iy));
  EXPECT_EQ(ix, 1);
  EXPECT_EQ(iy, 0);
}

TEST(Map, ImagePathIsRelativeToTheYaml) {
  TempDir d;
  std::filesystem::create_directories(d.file("sub/img"));
  d.write("sub/img/m.pgm", p5_3x2());
  const auto m = load_map(d.write("sub/m.yaml", yaml("img/m.pgm")));
  ASSERT_TRUE(m.ok()) << m.error().message();
  EXPECT_EQ(m->info.image_path, d.file("sub/img/m.pgm"));
}

struct MapError {
  std::string yaml;
  std::string expect;
};

TEST(Map, ErrorsNameFileLineAndProblem) {
  TempDir d;
  d.write("ok.pgm", p5_3x2());
  d.write("bad.pgm", "P5 4 4 255\n\x01");
  const std::vector<MapError> cases = {
      {"image: ok.pgm\nresolution: 0.1\norigin: [1, 2]\n", "m.yaml:3: 'origin' must be a sequence of 3 numbers"},
      {"image: ok.pgm\norigin: [1, 2, 0]\n", "m.yaml:1: missing required field 'resolution'"},
      {"image: ok.pgm\nresolution: -1\norigin: [1, 2, 0]\n", "m.yaml:2: 'resolution' must be > 0"},
      {"image: ok.pgm\nresolution: abc\norigin: [1, 2, 0]\n", "m.yaml:2: 'resolution' must be a number"},
      {yaml("ok.pgm", "mode: fancy\n"), "m.yaml:4: 'mode' must be trinary, scale or raw"},
      {yaml("ok.pgm", "negate: maybe\n"), "m.yaml:4: 'negate' must be true or false"},
      {yaml("ok.pgm", "free_thresh: 0.7\n"), "m.yaml:4: 'free_thresh' must be lower"},
      {yaml("ok.pgm", "colour: red\n"), "m.yaml:4: unknown field 'colour'"},
      {"image: ok.pgm\nresolution: [0.1\n", "m.yaml:3: YAML syntax error"},
      {"- just\n- a list\n", "m.yaml:1: expected a YAML map"},
      {yaml("missing.pgm"), "missing.pgm: cannot open image file (image of map"},
      {yaml("bad.pgm"), "bad.pgm: truncated raster"},
  };
  for (const auto& c : cases) {
    const auto m = load_map(d.write("m.yaml", c.yaml));
    ASSERT_FALSE(m.ok()) << c.yaml;
    EXPECT_NE(m.error().message().find(c.expect), std::string::npos)
        << "yaml:\n" << c.yaml << "\ngot: " << m.error().message() << "\nwanted: " << c.expect;
  }
  const auto none = load_map(d.file("nope.yaml"));
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message().find("nope.yaml: cannot open file"), std::string::npos);
}

OccupancyGrid grid_from_rows(const std::vector<std::string>& rows_top_first) {
  const int h = static_cast<int>(rows_top_first.size());
  const int w = static_cast<int>(rows_top_first[0].size());
  OccupancyGrid g(w, h, 0.1, Pose2{});
  for (int r = 0; r < h; ++r) {
    for (int x = 0; x < w; ++x) {
      const char ch = rows_top_first[static_cast<std::size_t>(r)][static_cast<std::size_t>(x)];
      g.set(x, h - 1 - r, ch == '#' ? CellClass::kOccupied : ch == '?' ? CellClass::kUnknown : CellClass::kFree, 0);
    }
  }
  return g;
}

void expect_exact_cover(const OccupancyGrid& g, const std::vector<CellRect>& boxes) {
  std::vector<int> hits(static_cast<std::size_t>(g.width() * g.height()), 0);
  for (const auto& b : boxes) {
    ASSERT_LT(b.ix0, b.ix1);
    ASSERT_LT(b.iy0, b.iy1);
    for (int y = b.iy0; y < b.iy1; ++y) {
      for (int x = b.ix0; x < b.ix1; ++x) ++hits[static_cast<std::size_t>(y * g.width() + x)];
    }
  }
  for (int y = 0; y < g.height(); ++y) {
    for (int x = 0; x < g.width(); ++x) {
      EXPECT_EQ(hits[static_cast<std::size_t>(y * g.width() + x)], g.blocking(x, y) ? 1 : 0) << x << "," << y;
    }
  }
}

TEST(BoxMerge, RoomBecomesFourWalls) {
  const auto g = grid_from_rows({
      "##########",
      "#........#",
      "#........#",
      "#........#",
      "##########",
  });
  const auto boxes = merge_boxes(g);
  expect_exact_cover(g, boxes);
  EXPECT_EQ(boxes.size(), 4u);  // top row, bottom row, two side columns
}

TEST(BoxMerge, IrregularShapesCoveredExactly) {
  auto g = grid_from_rows({
      "#..##.?#..",
      "##.##..#..",
      "##.....#.#",
      ".#?###.#.#",
      "...#.....#",
  });
  expect_exact_cover(g, merge_boxes(g));
  g.set_unknown_is_obstacle(false);
  expect_exact_cover(g, merge_boxes(g));
}

TEST(BoxMerge, DefaultWorldIsFewBoxes) {
  const auto m = load_map(test::kSimDir + "/worlds/lab/lab.yaml");
  ASSERT_TRUE(m.ok()) << m.error().message();
  EXPECT_EQ(m->grid.width(), 820);
  EXPECT_EQ(m->grid.height(), 500);
  const auto boxes = merge_boxes(m->grid);
  expect_exact_cover(m->grid, boxes);
  // 410 000 cells, a few hundred boxes.
  EXPECT_LT(boxes.size(), 400u);
}

TEST(DistanceField, DistancesToNearestObstacle) {
  const auto g = grid_from_rows({
      "#.........",
      "..........",
      "..........",
      "..........",
  });
  const DistanceField f(g);
  // The obstacle is cell (0, 3).
  EXPECT_NEAR(f.cell_distance_m(0, 3), 0.0, 1e-6);
  EXPECT_NEAR(f.cell_distance_m(5, 3), 0.5, 1e-6);
  EXPECT_NEAR(f.cell_distance_m(3, 0), std::hypot(0.3, 0.3), 1e-6);
  EXPECT_NEAR(f.cell_distance_m(9, 0), std::hypot(0.9, 0.3), 1e-6);
  EXPECT_NEAR(f.clearance_m({0.55, 0.35}), 0.45, 1e-6);
  EXPECT_EQ(f.clearance_m({0.05, 0.35}), 0.0);
  EXPECT_EQ(f.clearance_m({-1.0, 0.0}), 0.0);
}

TEST(GridRay, HitsFirstBlockingCell) {
  const auto g = grid_from_rows({
      "##########",
      "#........#",
      "#........#",
      "##########",
  });
  // From the middle of cell (2, 1) eastwards: the wall cell x = 9 starts at 0.9 m.
  EXPECT_NEAR(cast_ray_grid(g, {0.25, 0.15}, 0.0, 5.0), 0.65, 1e-9);
  EXPECT_NEAR(cast_ray_grid(g, {0.25, 0.15}, M_PI, 5.0), 0.15, 1e-9);
  EXPECT_NEAR(cast_ray_grid(g, {0.25, 0.15}, M_PI / 2, 5.0), 0.15, 1e-9);
  EXPECT_NEAR(cast_ray_grid(g, {0.25, 0.15}, 0.0, 0.5), 0.5, 1e-9);  // out of range
  EXPECT_EQ(cast_ray_grid(g, {0.05, 0.05}, 0.0, 5.0), 0.0);           // inside a wall
}

}  // namespace
}  // namespace marca::maps
