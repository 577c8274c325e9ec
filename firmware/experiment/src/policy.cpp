// The experiment's policies on marca::learning and the CAS rule (policy.hpp).
#include "marca/experiment/policy.hpp"

#include "marca/agents/learning/slot.hpp"
#include "marca/experiment/variant.hpp"

namespace marca::experiment {

namespace {

namespace learning = agents::learning;

class LearnerPolicy final : public Policy {
 public:
  [[nodiscard]] bool init(std::string_view name, std::uint64_t seed, const learning::LearnerConfig& base) noexcept {
    learning::LearnerConfig cfg = base;
    cfg.seed = mix_seed(seed, 0, 0x4c524e52ULL);  // independent of the variants' streams
    return slot_.emplace(name, cfg);
  }
  agents::cas::SmartSelector& selector() noexcept override { return slot_.selector(); }
  bool learns() const noexcept override { return true; }
  double q(std::size_t state, std::size_t action) const noexcept override {
    return slot_.learner().q(state, action);
  }
  void set_evaluation(bool on) noexcept override { slot_.learner().set_frozen(on); }
  void end_episode() noexcept override { slot_.learner().end_episode(); }

 private:
  learning::LearnerSlot slot_{};
};

class RulePolicy final : public Policy {
 public:
  agents::cas::SmartSelector& selector() noexcept override { return rule_; }
  bool learns() const noexcept override { return false; }
  double q(std::size_t, std::size_t) const noexcept override { return 0.0; }
  void set_evaluation(bool) noexcept override {}
  void end_episode() noexcept override {}

 private:
  agents::cas::RuleSelector rule_{agents::cas::SelectorRule{&agents::cas::intuitive_navigation_rule}};
};

}  // namespace

std::unique_ptr<Policy> make_policy(std::string_view name, std::uint64_t seed, std::string& error) {
  return make_policy_with(name, seed, learning::nav_learner_config(), error);
}

std::unique_ptr<Policy> make_policy_with(std::string_view name, std::uint64_t seed,
                                         const learning::LearnerConfig& base, std::string& error) {
  if (name == "intuitive") return std::make_unique<RulePolicy>();
  auto p = std::make_unique<LearnerPolicy>();
  if (!p->init(name, seed, base)) {
    error = "unknown policy \"" + std::string(name) + "\" (known: q-learning, intuitive, sarsa, double-q, ucb)";
    return nullptr;
  }
  return p;
}

}  // namespace marca::experiment
