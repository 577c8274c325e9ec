#include "marca/simrun/decision_trace.hpp"

#include <cstdio>

namespace marca::simrun {

namespace cas = agents::cas;

DecisionTrace::DecisionTrace(cas::SmartSelector& inner, std::size_t capacity) : inner_(inner), capacity_(capacity) {
  rows_.reserve(capacity);
}

cas::UnitChoice DecisionTrace::select(const cas::SelectorState& state, cas::ActionKind action,
                                      const std::array<cas::SkillUnit*, cas::kSkillUnits>& units,
                                      const std::array<bool, cas::kSkillUnits>& eligible) noexcept {
  const cas::UnitChoice c = inner_.select(state, action, units, eligible);
  if (rows_.size() >= capacity_) {
    ++dropped_;
    return c;
  }
  DecisionRow r;
  r.t_s = t_s_;
  r.count = static_cast<std::uint8_t>(state.count < 5 ? state.count : 5);
  for (std::size_t k = 0; k < r.count; ++k) r.factors[k] = state.features[k];
  r.unit = c.unit;
  r.reason = c.reason;
  if (c.unit < last_row_.size()) last_row_[c.unit] = rows_.size();
  rows_.push_back(r);  // within the reserved capacity: no allocation
  return c;
}

void DecisionTrace::reward(const cas::SelectorState& state, std::uint8_t unit, double r,
                           const cas::SelectorState& next) noexcept {
  inner_.reward(state, unit, r, next);
  // The reward closes the period of the newest decision for that unit.
  if (unit >= last_row_.size() || last_row_[unit] == kNoRow) return;
  DecisionRow& row = rows_[last_row_[unit]];
  row.reward = row.rewarded ? row.reward + r : r;
  row.rewarded = true;
}

std::string DecisionTrace::csv(const std::array<std::string, cas::kSkillUnits>& names) const {
  std::string out = "t_s,O,LM,CO,RE,HE,unit,reason,reward\n";
  char b[160];
  for (const DecisionRow& r : rows_) {
    const char* unit = r.unit < cas::kSkillUnits && !names[r.unit].empty() ? names[r.unit].c_str() : "none";
    int f[5] = {-1, -1, -1, -1, -1};
    for (std::size_t k = 0; k < r.count; ++k) f[k] = r.factors[k];
    std::snprintf(b, sizeof b, "%.2f,%d,%d,%d,%d,%d,%s,%.*s,", r.t_s, f[0], f[1], f[2], f[3], f[4], unit,
                  static_cast<int>(r.reason.size()), r.reason.data());
    out += b;
    if (r.rewarded) {
      std::snprintf(b, sizeof b, "%.3f", r.reward);
      out += b;
    }
    out += '\n';
  }
  return out;
}

}  // namespace marca::simrun
