// The four learning Smart Selectors on TabularLearner:
//  QLearning  rule (4) of the paper, off-policy, epsilon-greedy;
//  Sarsa      on-policy: bootstraps on the action actually taken next;
//  DoubleQ    two tables, each updated toward the other's value of its own
//             greedy action (van Hasselt 2010), against Q-learning's max bias;
//  Ucb1       a bandit per state (Auer et al. 2002): mean reward + exploration
//             bonus, ignores s'.
// Every one defaults to the Navigational Agent's 72 states and 3 actions.
#pragma once

#include <cstddef>
#include <cstdint>

#include "marca/agents/learning/learner.hpp"
#include "marca/agents/learning/nav.hpp"

namespace marca::agents::learning {

class QLearning final : public TabularLearner {
 public:
  explicit QLearning(const QLearningConfig& cfg = nav_learner_config(),
                     const StateSpace& space = kNavStateSpace,
                     const ActionSet& actions = kNavActions) noexcept
      : TabularLearner(Algorithm::kQLearning, 1, space, actions, cfg) {}

 protected:
  void learn(std::size_t s, std::size_t a, double r, std::size_t next, double discount) noexcept override;
};

class Sarsa final : public TabularLearner {
 public:
  explicit Sarsa(const SarsaConfig& cfg = nav_learner_config(),
                 const StateSpace& space = kNavStateSpace,
                 const ActionSet& actions = kNavActions) noexcept
      : TabularLearner(Algorithm::kSarsa, 1, space, actions, cfg) {}
  // A transition waits for the next action before it is learnt.
  [[nodiscard]] bool pending() const noexcept { return pending_.valid; }

 protected:
  // The transition (s, a, r, s') is held until the next one (s', a', ...)
  // shows which action was taken in s'; when the next experience starts
  // elsewhere, the last action chosen in s' is used, else the greedy one.
  void learn(std::size_t s, std::size_t a, double r, std::size_t next, double discount) noexcept override;
  void on_chosen(std::size_t s, std::uint8_t a) noexcept override;
  void on_end_episode() noexcept override;
  void on_reset() noexcept override;

 private:
  struct Pending {
    bool valid{false};
    std::size_t s{0};
    std::size_t a{0};
    double r{0.0};
    std::size_t next{0};
    double discount{0.0};
  };
  void update(const Pending& p, double bootstrap) noexcept;
  Pending pending_{};
  std::size_t last_choice_state_{0};
  std::uint8_t last_choice_{kNoAction};
};

class DoubleQ final : public TabularLearner {
 public:
  explicit DoubleQ(const DoubleQConfig& cfg = nav_learner_config(),
                   const StateSpace& space = kNavStateSpace,
                   const ActionSet& actions = kNavActions) noexcept
      : TabularLearner(Algorithm::kDoubleQ, 2, space, actions, cfg) {}

 protected:
  void learn(std::size_t s, std::size_t a, double r, std::size_t next, double discount) noexcept override;
  [[nodiscard]] double value(std::size_t s, std::size_t a) const noexcept override;
  // value() is the sum of two estimates: twice (reward + discount * max of their mean at next).
  [[nodiscard]] double spread_target(double reward, std::size_t next, double discount) const noexcept override;
};

class Ucb1 final : public TabularLearner {
 public:
  explicit Ucb1(const UcbConfig& cfg = nav_learner_config(),
                const StateSpace& space = kNavStateSpace,
                const ActionSet& actions = kNavActions) noexcept
      : TabularLearner(Algorithm::kUcb, 1, space, actions, cfg) {}
  // The index the next choice compares; untried actions: +infinity.
  [[nodiscard]] double index(std::size_t s, std::size_t a) const noexcept;

 protected:
  // Q holds the sample mean of the rewards (alpha = 1/n), n(s,a) the plays.
  void learn(std::size_t s, std::size_t a, double r, std::size_t next, double discount) noexcept override;
  // Q is the mean reward of one decision: the spread is of the rewards.
  [[nodiscard]] double spread_target(double reward, std::size_t, double) const noexcept override { return reward; }
  [[nodiscard]] std::uint8_t choose(
      std::size_t s, const std::array<bool, kMaxActions>& eligible) noexcept override;
};

}  // namespace marca::agents::learning
