// The experiment's policies on marca::learning and the CAS rule (policy.hpp).
#include "marca/experiment/policy.hpp"

#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

#include "marca/agents/learning/slot.hpp"
#include "marca/experiment/config.hpp"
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
  void end_episode(double terminal_reward) noexcept override { slot_.learner().end_episode(terminal_reward); }
  bool load_table(const std::string& path, std::string& error) override {
    const learning::PersistResult r = slot_.learner().load(path);
    if (!r.ok) error = "--warm-start: " + r.message;
    return r.ok;
  }
  bool save_table(const std::string& path, std::string& error) override {
    const learning::PersistResult r = slot_.learner().save(path);
    if (!r.ok) error = "--save-tables: " + r.message;
    return r.ok;
  }

 private:
  learning::LearnerSlot slot_{};
};

// The intuitive rule, except that a clear way drives REACTIVE.
agents::cas::UnitChoice rule_reactive(const agents::cas::SelectorState& s, agents::cas::ActionKind a,
                                      const std::array<agents::cas::SkillUnit*, agents::cas::kSkillUnits>& units,
                                      const std::array<bool, agents::cas::kSkillUnits>& eligible) noexcept {
  const agents::cas::UnitChoice c = agents::cas::intuitive_navigation_rule(s, a, units, eligible);
  if (c.unit >= units.size() || units[c.unit] == nullptr || units[c.unit]->name() != "deliberative") return c;
  for (std::size_t k = 0; k < units.size(); ++k) {
    if (eligible[k] && units[k] != nullptr && units[k]->name() == "reactive") {
      return agents::cas::UnitChoice{static_cast<std::uint8_t>(k), "clear way: reactive (rule-reactive)"};
    }
  }
  return c;
}

class RulePolicy final : public Policy {
 public:
  explicit RulePolicy(agents::cas::SelectorRule rule) noexcept : rule_(rule) {}
  agents::cas::SmartSelector& selector() noexcept override { return rule_; }
  bool learns() const noexcept override { return false; }
  double q(std::size_t, std::size_t) const noexcept override { return 0.0; }
  void set_evaluation(bool) noexcept override {}
  void end_episode(double) noexcept override {}

 private:
  agents::cas::RuleSelector rule_;
};

}  // namespace

std::unique_ptr<Policy> make_policy(std::string_view name, std::uint64_t seed, std::string& error) {
  return make_policy_with(name, seed, learning::nav_learner_config(), error);
}

std::unique_ptr<Policy> make_policy_with(std::string_view name, std::uint64_t seed,
                                         const learning::LearnerConfig& base, std::string& error) {
  if (name == "intuitive") {
    return std::make_unique<RulePolicy>(agents::cas::SelectorRule{&agents::cas::intuitive_navigation_rule});
  }
  if (name == "rule-reactive") return std::make_unique<RulePolicy>(agents::cas::SelectorRule{&rule_reactive});
  auto p = std::make_unique<LearnerPolicy>();
  if (!p->init(name, seed, base)) {
    error = "unknown policy \"" + std::string(name) + "\" (known: " + known_policies_text() + ")";
    return nullptr;
  }
  return p;
}

bool apply_learner_setting(learning::LearnerConfig& cfg, std::string_view text, std::string& error) {
  const std::string t(text);
  const std::size_t eq = t.find('=');
  const auto fail = [&](const std::string& why) {
    error = "--learner-set " + t + ": " + why;
    return false;
  };
  if (eq == std::string::npos || eq == 0) return fail("expected KEY=VALUE, e.g. spread_pessimism=2");
  const std::string key = t.substr(0, eq);
  const std::string value = t.substr(eq + 1);
  double v = 0.0;
  std::size_t used = 0;
  try {
    v = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (value.empty() || used != value.size() || !std::isfinite(v)) return fail("\"" + value + "\" is not a number");
  struct Key {
    const char* name;
    double learning::LearnerConfig::*field;
    double lo;
    double hi;
  };
  static constexpr Key kKeys[] = {
      {"gamma", &learning::LearnerConfig::gamma, 0.0, 1.0},
      {"omega", &learning::LearnerConfig::omega, 0.5, 1.0},
      {"epsilon0", &learning::LearnerConfig::epsilon0, 0.0, 1.0},
      {"epsilon_min", &learning::LearnerConfig::epsilon_min, 0.0, 1.0},
      {"epsilon_decay", &learning::LearnerConfig::epsilon_decay, 0.0, 1.0},
      {"ucb_c", &learning::LearnerConfig::ucb_c, 0.0, 1e6},
      {"pessimism", &learning::LearnerConfig::pessimism, 0.0, 1e6},
      {"spread_pessimism", &learning::LearnerConfig::spread_pessimism, 0.0, 100.0},
      {"spread_prior_sd", &learning::LearnerConfig::spread_prior_sd, 0.0, 1e6},
      {"spread_prior_weight", &learning::LearnerConfig::spread_prior_weight, 0.0, 1e6},
  };
  const auto range = [&](double lo, double hi) {
    char b[96];
    std::snprintf(b, sizeof b, "%s must be in [%g, %g]", key.c_str(), lo, hi);
    return fail(b);
  };
  for (const Key& k : kKeys) {
    if (key != k.name) continue;
    if (v < k.lo || v > k.hi) return range(k.lo, k.hi);
    cfg.*k.field = v;
    return true;
  }
  if (key == "hold_max_rewards") {
    if (v < 0.0 || v > 100000.0 || v != std::floor(v)) return fail("hold_max_rewards must be a whole number in [0, 100000]");
    cfg.hold_max_rewards = static_cast<std::uint32_t>(v);
    return true;
  }
  if (key == "discount_per_decision") {
    if (v != 0.0 && v != 1.0) return fail("discount_per_decision must be 0 or 1");
    cfg.discount_per_decision = v == 1.0;
    return true;
  }
  std::string known;
  for (const Key& k : kKeys) known += std::string(k.name) + ", ";
  return fail("unknown key \"" + key + "\" (known: " + known + "hold_max_rewards, discount_per_decision)");
}

bool learner_config_with(const std::vector<std::string>& settings, learning::LearnerConfig& out, std::string& error,
                         learning::NavLearnerReward form) {
  learning::LearnerConfig c = learning::nav_learner_config(form);
  for (const std::string& s : settings) {
    if (!apply_learner_setting(c, s, error)) return false;
  }
  out = c;
  return true;
}

bool policy_factory_for(const ExperimentConfig& cfg, PolicyFactory& out, std::string& error) {
  learning::LearnerConfig learner;
  if (!learner_config_with(cfg.learner_set, learner, error, cfg.learner_reward)) return false;
  out = [learner](std::string_view name, std::uint64_t seed, std::string& err) {
    return make_policy_with(name, seed, learner, err);
  };
  return true;
}

}  // namespace marca::experiment
