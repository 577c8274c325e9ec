// PGM (Netpbm greyscale) parser: P5 binary and P2 ASCII, maxval 1..65535
// (16-bit big-endian samples in P5 when maxval > 255), '#' comments in the
// header. Row 0 is the TOP row of the picture, as in the file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "marca/maps/result.hpp"

namespace marca::maps {

struct PgmImage {
  int width{0};
  int height{0};
  std::uint16_t maxval{0};
  std::vector<std::uint16_t> samples;  // row-major, row 0 = top, width*height entries

  [[nodiscard]] std::uint16_t at(int x, int y) const {
    return samples[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                   static_cast<std::size_t>(x)];
  }
};

// Guards against absurd headers (and the fuzzer's huge allocations).
inline constexpr std::size_t kPgmMaxPixels = std::size_t{1} << 26;

// `name` is only used in error messages (usually the file path).
Result<PgmImage> parse_pgm(std::span<const std::uint8_t> bytes, const std::string& name);
Result<PgmImage> load_pgm(const std::string& path);

// Writes a P5 image (8-bit when maxval <= 255). Used by the world generator
// tests and tools; returns false when the file cannot be written.
[[nodiscard]] bool write_pgm(const std::string& path, const PgmImage& image);

}  // namespace marca::maps
