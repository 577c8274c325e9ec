// Test fixtures for the learners: named fake skill units and a small
// deterministic MDP whose optimal Q is computed by value iteration.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <string_view>

#include "marca/agents/cas/selector.hpp"
#include "marca/agents/learning/learner.hpp"

namespace marca::agents::learning::test {

class NamedUnit final : public cas::SkillUnit {
 public:
  explicit NamedUnit(std::string_view name, cas::SkillKind kind = cas::SkillKind::kRobotic) noexcept
      : name_(name), kind_(kind) {}
  std::string_view name() const noexcept override { return name_; }
  cas::SkillKind kind() const noexcept override { return kind_; }
  bool handles(cas::ActionKind) const noexcept override { return true; }
  bool start(const cas::SkillParams&, std::int64_t) noexcept override { return true; }
  cas::SkillStatus step(std::int64_t) noexcept override { return cas::SkillStatus::kRunning; }
  void cancel() noexcept override {}

 private:
  std::string_view name_;
  cas::SkillKind kind_;
};

// A chain 0..4: "stay" pays 1 and stays; "right" pays 0 and moves on; the
// step into 4 pays 20 and 4 is terminal (never acted in, its Q stays 0).
// With gamma 0.9 going right beats staying from every state, though staying
// pays more at once: a myopic or broken learner gets it wrong.
struct ChainMdp {
  static constexpr std::size_t kStates = 5;
  static constexpr std::size_t kTerminal = 4;
  static constexpr std::size_t kStay = 0;
  static constexpr std::size_t kRight = 1;
  static constexpr double kStayReward = 1.0;
  static constexpr double kGoalReward = 20.0;

  static std::size_t next(std::size_t s, std::size_t a) { return a == kStay ? s : s + 1; }
  static double reward(std::size_t s, std::size_t a) {
    if (a == kStay) return kStayReward;
    return s + 1 == kTerminal ? kGoalReward : 0.0;
  }
  // Q* by value iteration (the terminal's value is 0).
  static std::array<std::array<double, 2>, kStates> optimal_q(double gamma) {
    std::array<std::array<double, 2>, kStates> q{};
    for (int it = 0; it < 2000; ++it) {
      for (std::size_t s = 0; s < kTerminal; ++s) {
        for (std::size_t a = 0; a < 2; ++a) {
          const std::size_t n = next(s, a);
          const double v = n == kTerminal ? 0.0 : std::max(q[n][0], q[n][1]);
          q[s][a] = reward(s, a) + gamma * v;
        }
      }
    }
    return q;
  }
  // Q of the epsilon-greedy policy around "right" (what SARSA learns when
  // its epsilon has reached `eps`): each action with eps/2, right with 1-eps/2.
  static std::array<std::array<double, 2>, kStates> epsilon_greedy_q(double gamma, double eps) {
    std::array<std::array<double, 2>, kStates> q{};
    for (int it = 0; it < 2000; ++it) {
      for (std::size_t s = 0; s < kTerminal; ++s) {
        for (std::size_t a = 0; a < 2; ++a) {
          const std::size_t n = next(s, a);
          const double v =
              n == kTerminal ? 0.0 : (eps / 2.0) * q[n][kStay] + (1.0 - eps / 2.0) * q[n][kRight];
          q[s][a] = reward(s, a) + gamma * v;
        }
      }
    }
    return q;
  }
};

inline constexpr StateSpace kChainSpace{{ChainMdp::kStates}};
inline constexpr ActionSet kChainActions{{"stay", "right"}, 2};

// Episodes from a random non-terminal start, at most 40 steps each.
inline void train_chain(TabularLearner& l, std::size_t episodes, std::uint64_t seed) {
  SplitMix64 rng(seed);
  const std::array<bool, kMaxActions> both{true, true, false, false};
  for (std::size_t e = 0; e < episodes; ++e) {
    std::size_t s = rng.below(ChainMdp::kTerminal);
    for (int step = 0; step < 40 && s != ChainMdp::kTerminal; ++step) {
      const std::uint8_t a = l.choose_action(s, both);
      const std::size_t n = ChainMdp::next(s, a);
      l.learn_action(s, a, ChainMdp::reward(s, a), n);
      s = n;
    }
    l.end_episode();
  }
}

}  // namespace marca::agents::learning::test
