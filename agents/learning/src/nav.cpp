// The Navigational Agent's learning defaults and the intuitive rule as a Q prior.
#include "marca/agents/learning/nav.hpp"

namespace marca::agents::learning {

namespace {
// The action the intuitive rule picks in `s`.
NavAction rule_action(const cas::SelectorState& s) noexcept {
  // Same reading as cas::intuitive_navigation_rule; a missing feature is absent.
  auto f = [&s](std::size_t k) { return k < s.count && s.features[k] != 0; };
  NavAction pick = NavAction::kReactive;
  if (f(cas::kFeatureCriticalObstacle)) {
    pick = NavAction::kHuman;
  } else if (!f(cas::kFeatureObstacle) && !f(cas::kFeatureLocalMinimum)) {
    pick = NavAction::kDeliberative;
  }
  return pick;
}
}  // namespace

double nav_intuitive_prior(const cas::SelectorState& s, std::size_t action) noexcept {
  return action == static_cast<std::size_t>(rule_action(s)) ? kNavPriorQ : kNavPriorOtherQ;
}

double nav_intuitive_prior_cost_to_go(const cas::SelectorState& s, std::size_t action) noexcept {
  return action == static_cast<std::size_t>(rule_action(s)) ? kNavPriorQ : kNavPriorOtherQCostToGo;
}

LearnerConfig nav_learner_config() noexcept {
  LearnerConfig c{};
  c.prior = &nav_intuitive_prior;
  c.pessimism = kNavPessimism;
  c.spread_pessimism = kNavSpreadPessimism;
  c.spread_prior_sd = kNavSpreadPriorSd;
  c.spread_prior_weight = kNavSpreadPriorWeight;
  c.hold_max_rewards = kNavHoldMaxRewards;
  c.discount_per_decision = true;
  c.epsilon_decay = kNavEpsilonDecay;
  return c;
}

LearnerConfig nav_learner_config(NavLearnerReward form) noexcept {
  LearnerConfig c = nav_learner_config();
  if (form == NavLearnerReward::kCostToGo) c.prior = &nav_intuitive_prior_cost_to_go;
  return c;
}

}  // namespace marca::agents::learning
