// Tabular state encoding for a learning Smart Selector: a SelectorState of
// discrete features (each 0..cardinality-1) <-> one index in [0, size()).
// Mixed radix, feature 0 most significant. A feature beyond its cardinality
// (or missing) never indexes out of range: it takes the feature's documented
// fallback value and is reported, so the caller can count it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>

#include "marca/agents/cas/capacity.hpp"
#include "marca/agents/cas/selector.hpp"

namespace marca::agents::learning {

// Largest table a learner holds (states x actions); a StateSpace must fit.
inline constexpr std::size_t kMaxStates = 256;
inline constexpr std::size_t kMaxActions = cas::kSkillUnits;
inline constexpr std::size_t kMaxFeatures = cas::kSelectorFeatures;

struct StateIndex {
  std::size_t index{0};
  // Features that were out of range or missing and took their fallback.
  std::uint8_t bad_features{0};
};

class StateSpace {
 public:
  constexpr StateSpace() noexcept = default;
  // `cardinalities`: values per feature (each >= 1); `fallbacks`: the value a
  // bad feature takes (clamped into range). Too many features, a zero
  // cardinality or a product above kMaxStates leave the space invalid (size 0).
  constexpr StateSpace(std::initializer_list<std::uint8_t> cardinalities,
                       std::initializer_list<std::uint8_t> fallbacks = {}) noexcept {
    if (cardinalities.size() == 0 || cardinalities.size() > kMaxFeatures) return;
    std::size_t k = 0;
    std::size_t n = 1;
    for (std::uint8_t c : cardinalities) {
      if (c == 0) return;
      card_[k++] = c;
      n *= c;
      if (n > kMaxStates) return;
    }
    k = 0;
    for (std::uint8_t f : fallbacks) {
      if (k == cardinalities.size()) break;
      fallback_[k] = f < card_[k] ? f : static_cast<std::uint8_t>(card_[k] - 1U);
      ++k;
    }
    features_ = static_cast<std::uint8_t>(cardinalities.size());
    size_ = n;
  }

  [[nodiscard]] constexpr bool valid() const noexcept { return size_ != 0; }
  [[nodiscard]] constexpr std::size_t size() const noexcept { return size_; }
  [[nodiscard]] constexpr std::size_t features() const noexcept { return features_; }
  [[nodiscard]] constexpr std::uint8_t cardinality(std::size_t f) const noexcept {
    return f < features_ ? card_[f] : 0;
  }
  [[nodiscard]] constexpr std::uint8_t fallback(std::size_t f) const noexcept {
    return f < features_ ? fallback_[f] : 0;
  }

  // Never out of range; bad or missing features take their fallback.
  [[nodiscard]] constexpr StateIndex index(const cas::SelectorState& s) const noexcept {
    StateIndex out{};
    std::size_t idx = 0;
    for (std::size_t f = 0; f < features_; ++f) {
      std::uint8_t v = f < s.count ? s.features[f] : fallback_[f];
      if (f >= s.count || v >= card_[f]) {
        v = fallback_[f];
        ++out.bad_features;
      }
      idx = idx * card_[f] + v;
    }
    out.index = idx;
    return out;
  }

  // The state of an index; an index beyond size() decodes as size()-1.
  [[nodiscard]] constexpr cas::SelectorState decode(std::size_t index) const noexcept {
    cas::SelectorState s{};
    if (size_ == 0) return s;
    if (index >= size_) index = size_ - 1U;
    s.count = features_;
    for (std::size_t k = features_; k > 0; --k) {
      const std::size_t f = k - 1U;
      s.features[f] = static_cast<std::uint8_t>(index % card_[f]);
      index /= card_[f];
    }
    return s;
  }

 private:
  std::array<std::uint8_t, kMaxFeatures> card_{};
  std::array<std::uint8_t, kMaxFeatures> fallback_{};
  std::uint8_t features_{0};
  std::size_t size_{0};
};

}  // namespace marca::agents::learning
