// A tiny deterministic stand-in for the simulated missions: each episode is a
// fixed number of decision steps through states drawn from (seed, episode,
// step) alone, with a reward table in which the intuitive rule is beaten
// (a critical obstacle with high robot energy pays more with the
// deliberative unit; an obstacle without a local minimum too). Used to test
// the harness fast; it says nothing about the real chair.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "marca/agents/cas/selector.hpp"
#include "marca/agents/cas/skill_unit.hpp"
#include "marca/experiment/episode.hpp"
#include "marca/experiment/variant.hpp"

namespace marca::experiment::testing {

class FakeUnit final : public agents::cas::SkillUnit {
 public:
  FakeUnit(std::string_view name, agents::cas::SkillKind kind) : name_(name), kind_(kind) {}
  std::string_view name() const noexcept override { return name_; }
  agents::cas::SkillKind kind() const noexcept override { return kind_; }
  bool handles(agents::cas::ActionKind) const noexcept override { return true; }
  bool start(const agents::cas::SkillParams&, std::int64_t) noexcept override { return true; }
  agents::cas::SkillStatus step(std::int64_t) noexcept override { return agents::cas::SkillStatus::kDone; }
  void cancel() noexcept override {}

 private:
  std::string_view name_;
  agents::cas::SkillKind kind_;
};

class FakeRunner final : public EpisodeRunner {
 public:
  static constexpr int kSteps = 30;

  // The agent's unit order, as the Navigational Agent registers them.
  FakeRunner()
      : deliberative_("deliberative", agents::cas::SkillKind::kRobotic),
        reactive_("reactive", agents::cas::SkillKind::kRobotic),
        human_("human", agents::cas::SkillKind::kHuman) {}

  EpisodeOutcome run(const EpisodeSpec& spec, agents::cas::SmartSelector& sel) override {
    const std::array<agents::cas::SkillUnit*, agents::cas::kSkillUnits> units{&deliberative_, &reactive_, &human_,
                                                                             nullptr};
    const std::array<bool, agents::cas::kSkillUnits> eligible{true, true, true, false};
    EpisodeOutcome o;
    o.ok = true;
    const std::uint64_t ep_mix = mix_seed(spec.seed, spec.episode, 7);
    const auto re = static_cast<std::uint8_t>(ep_mix % 3);
    o.variant = "fake " + std::to_string(spec.seed) + "/" + std::to_string(spec.episode) + " RE " + std::to_string(re);
    agents::cas::SelectorState s = state(spec, 0, re);
    for (int k = 0; k < kSteps; ++k) {
      const agents::cas::UnitChoice c = sel.select(s, agents::cas::ActionKind::kGoTo, units, eligible);
      const std::size_t action = c.unit == 2 ? 0 : c.unit == 0 ? 1 : 2;  // human, deliberative, reactive
      const double noise =
          static_cast<double>(mix_seed(spec.seed, spec.episode * 1000U + static_cast<unsigned>(k), 9) % 1000) / 1000.0 - 0.5;
      const double r = reward(s, action) + noise;
      const agents::cas::SelectorState n = state(spec, k + 1, re);
      sel.reward(s, c.unit, r, n);
      o.reward += r;
      ++o.decisions;
      ++o.unit_choices[action];
      if (action == 0) ++o.human_interventions;
      s = n;
    }
    o.arrived = true;
    o.sim_time_s = 0.5 * kSteps;
    o.stop_reason = "arrived";
    return o;
  }

  static double reward(const agents::cas::SelectorState& s, std::size_t action) {
    const bool o = s.features[0] != 0, lm = s.features[1] != 0, co = s.features[2] != 0;
    const bool re_low = s.features[3] == 0;
    static constexpr std::array<double, 3> kCoLow{8, 2, 0}, kCoHigh{2, 9, 1}, kClear{1, 6, 5}, kObst{2, 7, 3},
        kMin{2, 1, 5};
    if (co) return re_low ? kCoLow[action] : kCoHigh[action];
    if (!o && !lm) return kClear[action];
    if (!lm) return kObst[action];
    return kMin[action];
  }

 private:
  static agents::cas::SelectorState state(const EpisodeSpec& spec, int k, std::uint8_t re) {
    const std::uint64_t h = mix_seed(spec.seed, spec.episode * 1000U + static_cast<unsigned>(k), 3);
    agents::cas::SelectorState s;
    s.count = 5;
    s.features[0] = static_cast<std::uint8_t>((h >> 1) % 3 == 0);  // O
    s.features[1] = static_cast<std::uint8_t>((h >> 5) % 5 == 0);  // LM
    s.features[2] = static_cast<std::uint8_t>((h >> 9) % 4 == 0);  // CO
    s.features[3] = re;
    s.features[4] = 2;
    return s;
  }

  FakeUnit deliberative_;
  FakeUnit reactive_;
  FakeUnit human_;
};

}  // namespace marca::experiment::testing
