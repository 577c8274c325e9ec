// Deterministic, seedable PRNG for exploration: SplitMix64 (Steele, Lea,
// Flood 2014). 8 bytes of state, no heap, same sequence on every platform, so
// a learning run is reproducible from its seed.
#pragma once

#include <cstdint>

namespace marca::agents::learning {

class SplitMix64 {
 public:
  explicit constexpr SplitMix64(std::uint64_t seed = 0x4d415243'41524c31ULL) noexcept : x_(seed) {}
  void seed(std::uint64_t s) noexcept { x_ = s; }
  [[nodiscard]] std::uint64_t state() const noexcept { return x_; }

  [[nodiscard]] constexpr std::uint64_t next() noexcept {
    std::uint64_t z = (x_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1): the top 53 bits.
  [[nodiscard]] double uniform() noexcept { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // Uniform in [0, n) for small n (n == 0 gives 0); the modulo bias is below 2^-60.
  [[nodiscard]] std::uint32_t below(std::uint32_t n) noexcept {
    return n == 0 ? 0U : static_cast<std::uint32_t>(next() % n);
  }

 private:
  std::uint64_t x_;
};

}  // namespace marca::agents::learning
