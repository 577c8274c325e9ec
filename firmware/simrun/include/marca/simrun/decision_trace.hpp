// DecisionTrace: a Smart Selector wrapper that records every decision of the
// Navigational Agent (the state's five factors, the unit chosen, the reason)
// and the reward of the period that followed, for decisions.csv. It forwards
// to the selector it wraps (the learner, or the intuitive rule) unchanged.
// The buffer is sized before the run; entries past it are counted, not kept
// (no allocation in the loop).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "marca/agents/cas/selector.hpp"

namespace marca::simrun {

struct DecisionRow {
  double t_s{0.0};
  std::uint8_t factors[5]{};  // O, LM, CO, RE, HE (as the state's features)
  std::uint8_t count{0};      // features present
  std::uint8_t unit{0xFF};    // the unit chosen (the agent's unit index)
  std::string_view reason{};  // static text from the selector
  double reward{0.0};         // the period's reward (filled by the next reward())
  bool rewarded{false};
};

class DecisionTrace final : public agents::cas::SmartSelector {
 public:
  // `inner` must outlive the trace; `capacity` rows are reserved now.
  DecisionTrace(agents::cas::SmartSelector& inner, std::size_t capacity);
  void set_time(double t_s) noexcept { t_s_ = t_s; }

  agents::cas::UnitChoice select(const agents::cas::SelectorState& state, agents::cas::ActionKind action,
                                 const std::array<agents::cas::SkillUnit*, agents::cas::kSkillUnits>& units,
                                 const std::array<bool, agents::cas::kSkillUnits>& eligible) noexcept override;
  void reward(const agents::cas::SelectorState& state, std::uint8_t unit, double r,
              const agents::cas::SelectorState& next) noexcept override;

  [[nodiscard]] const std::vector<DecisionRow>& rows() const noexcept { return rows_; }
  [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_; }
  // decisions.csv: t_s,O,LM,CO,RE,HE,unit,reason,reward (unit names from `names`).
  [[nodiscard]] std::string csv(const std::array<std::string, agents::cas::kSkillUnits>& names) const;

 private:
  agents::cas::SmartSelector& inner_;
  std::vector<DecisionRow> rows_;
  std::size_t capacity_;
  std::uint64_t dropped_{0};
  double t_s_{0.0};
  // The newest row of each unit: the one its next reward() closes.
  static constexpr std::size_t kNoRow = static_cast<std::size_t>(-1);
  std::array<std::size_t, agents::cas::kSkillUnits> last_row_{kNoRow, kNoRow, kNoRow, kNoRow};
};

}  // namespace marca::simrun
