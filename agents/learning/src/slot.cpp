// LearnerSlot: in-place choice among the four learners.
#include "marca/agents/learning/slot.hpp"

namespace marca::agents::learning {

bool LearnerSlot::emplace(Algorithm algorithm, const LearnerConfig& cfg, const StateSpace& space,
                          const ActionSet& actions) noexcept {
  if (!space.valid() || actions.count == 0 || actions.count > kMaxActions) return false;
  switch (algorithm) {
    case Algorithm::kQLearning:
      v_.emplace<QLearning>(cfg, space, actions);
      return true;
    case Algorithm::kSarsa:
      v_.emplace<Sarsa>(cfg, space, actions);
      return true;
    case Algorithm::kDoubleQ:
      v_.emplace<DoubleQ>(cfg, space, actions);
      return true;
    case Algorithm::kUcb:
      v_.emplace<Ucb1>(cfg, space, actions);
      return true;
  }
  return false;
}

bool LearnerSlot::emplace(std::string_view name, const LearnerConfig& cfg, const StateSpace& space,
                          const ActionSet& actions) noexcept {
  Algorithm a{};
  return algorithm_from_name(name, a) && emplace(a, cfg, space, actions);
}

TabularLearner& LearnerSlot::learner() noexcept {
  return std::visit([](auto& l) -> TabularLearner& { return l; }, v_);
}

const TabularLearner& LearnerSlot::learner() const noexcept {
  return std::visit([](const auto& l) -> const TabularLearner& { return l; }, v_);
}

}  // namespace marca::agents::learning
