// LearnerSlot: holds one of the four learners in place (no heap), chosen at
// set-up by algorithm or name; selector() is what CasAgent::set_selector takes.
#pragma once

#include <string_view>
#include <variant>

#include "marca/agents/cas/selector.hpp"
#include "marca/agents/learning/learners.hpp"

namespace marca::agents::learning {

class LearnerSlot {
 public:
  // Q-learning with the Navigational defaults.
  LearnerSlot() noexcept = default;
  LearnerSlot(const LearnerSlot&) = delete;
  LearnerSlot& operator=(const LearnerSlot&) = delete;

  // Replaces the held learner (its table is lost: save first). False for an
  // invalid space or action set (the held learner is then left as it was).
  [[nodiscard]] bool emplace(Algorithm algorithm, const LearnerConfig& cfg = nav_learner_config(),
                             const StateSpace& space = kNavStateSpace,
                             const ActionSet& actions = kNavActions) noexcept;
  // By name: "q-learning", "sarsa", "double-q", "ucb"; false for another name.
  [[nodiscard]] bool emplace(std::string_view name, const LearnerConfig& cfg = nav_learner_config(),
                             const StateSpace& space = kNavStateSpace,
                             const ActionSet& actions = kNavActions) noexcept;

  [[nodiscard]] cas::SmartSelector& selector() noexcept { return learner(); }
  [[nodiscard]] TabularLearner& learner() noexcept;
  [[nodiscard]] const TabularLearner& learner() const noexcept;
  [[nodiscard]] Algorithm algorithm() const noexcept { return learner().algorithm(); }

 private:
  std::variant<QLearning, Sarsa, DoubleQ, Ucb1> v_{};
};

}  // namespace marca::agents::learning
