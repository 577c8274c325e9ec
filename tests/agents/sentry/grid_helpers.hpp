// Small occupancy grids for the Sentry's map checks (tests and benchmarks):
// 0.05 m cells from the origin, occupied where a predicate of the cell centre
// says so.
#pragma once

#include <cstdint>
#include <vector>

#include "marca/agents/world/world.hpp"

namespace marca::agents::testing {

struct TestGrid {
  std::vector<std::int8_t> cells;
  world::GridView grid{};
  // `wall(x, y)`: the cell centred at (x, y) metres is occupied.
  template <class Wall>
  TestGrid(std::uint32_t width, std::uint32_t height, Wall wall) : cells(std::size_t{width} * height, 0) {
    for (std::uint32_t row = 0; row < height; ++row) {
      for (std::uint32_t col = 0; col < width; ++col) {
        if (wall((col + 0.5) * 0.05, (row + 0.5) * 0.05)) cells[std::size_t{row} * width + col] = 100;
      }
    }
    grid = {width, height, 0.05, 0.0, 0.0, 0.0, cells.data()};
  }
  TestGrid(const TestGrid&) = delete;  // `grid` points into `cells`
  TestGrid& operator=(const TestGrid&) = delete;
};

// 4 m x 4 m, free but for a wall along y = 1.0 (the row from 1.0 to 1.05 m).
inline TestGrid wall_grid() {
  return TestGrid(80, 80, [](double, double y) { return y > 1.0 && y < 1.05; });
}

// 6 m x 12 m, a 0.2 m wall along y = 10 (9.90 to 10.10) with a 1.0 m door
// from x 2.5 to 3.5: Juan's office door in the lab world.
inline TestGrid doorway_grid() {
  return TestGrid(120, 240, [](double x, double y) { return y > 9.9 && y < 10.1 && (x < 2.5 || x > 3.5); });
}

}  // namespace marca::agents::testing
