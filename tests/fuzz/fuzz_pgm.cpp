// libFuzzer harness for the PGM parser: any bytes must give either an image
// whose size matches its header or a LoadError with a message; never a crash,
// an out-of-bounds read or an unbounded allocation.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "marca/maps/map.hpp"
#include "marca/maps/pgm.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto r = marca::maps::parse_pgm(std::span<const std::uint8_t>(data, size), "fuzz.pgm");
  if (!r.ok()) {
    if (r.error().what.empty()) std::abort();
    return 0;
  }
  const auto& img = r.value();
  if (img.width <= 0 || img.height <= 0 || img.maxval == 0) std::abort();
  if (img.samples.size() != static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height)) std::abort();
  for (const auto s : img.samples) {
    if (s > img.maxval) std::abort();
  }
  // The map_server semantics and box merging must cope with whatever parsed.
  if (img.samples.size() <= 4096) {
    marca::maps::MapInfo info;
    const auto grid = marca::maps::grid_from_image(img, info);
    std::size_t covered = 0;
    for (const auto& b : marca::maps::merge_boxes(grid)) covered += static_cast<std::size_t>(b.cells());
    std::size_t blocking = 0;
    for (int y = 0; y < grid.height(); ++y) {
      for (int x = 0; x < grid.width(); ++x) blocking += grid.blocking(x, y) ? 1u : 0u;
    }
    if (covered != blocking) std::abort();
  }
  return 0;
}
