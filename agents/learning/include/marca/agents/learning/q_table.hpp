// QTable<States, Actions>: inline action values (double) and per-pair visit
// counts for a tabular learner. No heap; out-of-range indices read as 0 and
// writes to them are dropped (callers index through StateSpace, so that only
// guards against a programming error).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace marca::agents::learning {

template <std::size_t States, std::size_t Actions>
class QTable {
 public:
  static constexpr std::size_t kStates = States;
  static constexpr std::size_t kActions = Actions;

  [[nodiscard]] double q(std::size_t s, std::size_t a) const noexcept {
    return in(s, a) ? q_[s][a] : 0.0;
  }
  void set_q(std::size_t s, std::size_t a, double v) noexcept {
    if (in(s, a)) q_[s][a] = v;
  }
  [[nodiscard]] std::uint32_t visits(std::size_t s, std::size_t a) const noexcept {
    return in(s, a) ? n_[s][a] : 0U;
  }
  void set_visits(std::size_t s, std::size_t a, std::uint32_t n) noexcept {
    if (in(s, a)) n_[s][a] = n;
  }
  // Saturates instead of wrapping (a wrapped count would reset the learning rate).
  void visit(std::size_t s, std::size_t a) noexcept {
    if (in(s, a) && n_[s][a] != UINT32_MAX) ++n_[s][a];
  }
  void clear() noexcept {
    for (auto& row : q_) row.fill(0.0);
    for (auto& row : n_) row.fill(0U);
  }

 private:
  [[nodiscard]] static constexpr bool in(std::size_t s, std::size_t a) noexcept {
    return s < States && a < Actions;
  }
  std::array<std::array<double, Actions>, States> q_{};
  std::array<std::array<std::uint32_t, Actions>, States> n_{};
};

}  // namespace marca::agents::learning
