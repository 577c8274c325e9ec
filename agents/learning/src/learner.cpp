// TabularLearner: unit<->action mapping, state encoding, epsilon-greedy choice
// and the bookkeeping every learning Smart Selector shares.
#include "marca/agents/learning/learner.hpp"

#include <algorithm>
#include <cmath>

namespace marca::agents::learning {

namespace {

constexpr std::string_view kExplore = "explore";
constexpr std::string_view kExploit = "exploit";
constexpr std::string_view kOnlyEligible = "only eligible";
constexpr std::string_view kNoEligible = "no eligible unit";
constexpr std::string_view kUnlearnt = "not learnt: first eligible";
constexpr std::string_view kHold = "hold";

// Out-of-range settings are pulled into the range where the update rules are
// defined: omega in (0.5, 1] (Even-Dar & Mansour), gamma below 1 (the task
// never ends, so gamma = 1 would let Q grow without bound).
LearnerConfig sanitized(LearnerConfig c) noexcept {
  const LearnerConfig d{};
  if (!std::isfinite(c.gamma)) c.gamma = d.gamma;
  c.gamma = std::clamp(c.gamma, 0.0, 0.999);
  if (!std::isfinite(c.omega)) c.omega = d.omega;
  c.omega = std::clamp(c.omega, 0.501, 1.0);
  if (!std::isfinite(c.epsilon0)) c.epsilon0 = d.epsilon0;
  c.epsilon0 = std::clamp(c.epsilon0, 0.0, 1.0);
  if (!std::isfinite(c.epsilon_min)) c.epsilon_min = d.epsilon_min;
  c.epsilon_min = std::clamp(c.epsilon_min, 0.0, c.epsilon0);
  if (!std::isfinite(c.epsilon_decay)) c.epsilon_decay = d.epsilon_decay;
  c.epsilon_decay = std::clamp(c.epsilon_decay, 0.0, 1.0);
  if (!std::isfinite(c.ucb_c) || c.ucb_c < 0.0) c.ucb_c = d.ucb_c;
  return c;
}

}  // namespace

std::string_view to_string(Algorithm a) noexcept {
  switch (a) {
    case Algorithm::kQLearning:
      return "q-learning";
    case Algorithm::kSarsa:
      return "sarsa";
    case Algorithm::kDoubleQ:
      return "double-q";
    case Algorithm::kUcb:
      return "ucb";
  }
  return "?";
}

bool algorithm_from_name(std::string_view name, Algorithm& out) noexcept {
  constexpr Algorithm kAll[] = {Algorithm::kQLearning, Algorithm::kSarsa, Algorithm::kDoubleQ,
                                Algorithm::kUcb};
  for (Algorithm a : kAll) {
    if (to_string(a) == name) {
      out = a;
      return true;
    }
  }
  return false;
}

std::size_t ActionSet::find(std::string_view name) const noexcept {
  for (std::size_t a = 0; a < count && a < kMaxActions; ++a) {
    if (names[a] == name) return a;
  }
  return count;
}

TabularLearner::TabularLearner(Algorithm algorithm, std::size_t table_count,
                               const StateSpace& space, const ActionSet& actions,
                               const LearnerConfig& cfg) noexcept
    : cfg_(sanitized(cfg)),
      rng_(cfg.seed),
      algorithm_(algorithm),
      table_count_(table_count < 1 ? 1 : (table_count > 2 ? 2 : table_count)),
      space_(space),
      actions_(actions) {
  if (actions_.count > kMaxActions) actions_.count = kMaxActions;
  unit_action_.fill(kNoAction);
  install_default();
}

void TabularLearner::clear_learnt() noexcept {
  for (Table& t : tables_) t.clear();
  for (auto& row : spread_) row.fill(Spread{});
}

void TabularLearner::install_default() noexcept {
  clear_learnt();
  if (cfg_.prior != nullptr) {
    for (std::size_t s = 0; s < space_.size(); ++s) {
      const cas::SelectorState st = space_.decode(s);
      for (std::size_t a = 0; a < actions_.count; ++a) {
        const double v = cfg_.prior(st, a);
        for (std::size_t k = 0; k < table_count_; ++k)
          tables_[k].set_q(s, a, std::isfinite(v) ? v : 0.0);
      }
    }
  }
  epsilon_ = cfg_.epsilon0;
}

void TabularLearner::reset() noexcept {
  install_default();
  counters_ = LearnerCounters{};
  rng_.seed(cfg_.seed);
  last_reason_ = {};
  open_ = Open{};
  last_ = Last{};
  on_reset();
}

void TabularLearner::bind_units(
    const std::array<cas::SkillUnit*, cas::kSkillUnits>& units) noexcept {
  for (std::size_t k = 0; k < cas::kSkillUnits; ++k) {
    if (units[k] == nullptr) {
      unit_action_[k] = kNoAction;
      continue;
    }
    const std::size_t a = actions_.find(units[k]->name());
    unit_action_[k] = a < actions_.count ? static_cast<std::uint8_t>(a) : kNoAction;
  }
}

std::uint8_t TabularLearner::action_of_unit(std::size_t unit) const noexcept {
  return unit < cas::kSkillUnits ? unit_action_[unit] : kNoAction;
}

std::size_t TabularLearner::encode(const cas::SelectorState& s) noexcept {
  const StateIndex i = space_.index(s);
  if (i.bad_features != 0) ++counters_.bad_states;
  return i.index;
}

cas::UnitChoice TabularLearner::select(
    const cas::SelectorState& state, cas::ActionKind,
    const std::array<cas::SkillUnit*, cas::kSkillUnits>& units,
    const std::array<bool, cas::kSkillUnits>& eligible) noexcept {
  bind_units(units);
  std::array<bool, kMaxActions> able{};
  std::array<std::uint8_t, kMaxActions> unit_of{};
  unit_of.fill(kNoAction);
  std::uint8_t first_unlearnt = kNoAction;
  std::uint32_t unknown = 0;
  for (std::size_t k = 0; k < cas::kSkillUnits; ++k) {
    if (!eligible[k] || units[k] == nullptr) continue;
    const std::uint8_t a = unit_action_[k];
    if (a == kNoAction) {
      if (first_unlearnt == kNoAction) first_unlearnt = static_cast<std::uint8_t>(k);
      ++unknown;
      continue;
    }
    // Two units with one name: the first registered carries the action.
    if (!able[a]) {
      able[a] = true;
      unit_of[a] = static_cast<std::uint8_t>(k);
    }
  }
  bool any_learnt = false;
  for (bool b : able) any_learnt = any_learnt || b;
  if (!any_learnt && first_unlearnt != kNoAction) {
    // Not the learner's business (an action only such a unit handles, like
    // (stop)): behave like RuleSelector's fallback rather than fail it.
    ++counters_.unlearnt_choices;
    last_reason_ = kUnlearnt;
    return cas::UnitChoice{first_unlearnt, last_reason_};
  }
  counters_.unknown_units += unknown;
  const std::size_t s = encode(state);
  const std::uint8_t a = choose_action(s, able);
  if (a == kNoAction) return cas::UnitChoice{0xFF, last_reason_};
  return cas::UnitChoice{unit_of[a], last_reason_};
}

std::uint8_t TabularLearner::choose_action(std::size_t state,
                                           const std::array<bool, kMaxActions>& eligible) noexcept {
  std::array<bool, kMaxActions> able{};
  std::size_t n = 0;
  std::uint8_t only = kNoAction;
  // An invalid space has no rows: nothing can be chosen or learnt.
  const std::size_t usable = space_.valid() ? actions_.count : 0U;
  for (std::size_t a = 0; a < usable; ++a) {
    able[a] = eligible[a];
    if (able[a]) {
      ++n;
      only = static_cast<std::uint8_t>(a);
    }
  }
  if (n == 0) {
    ++counters_.no_eligible;
    last_reason_ = kNoEligible;
    return kNoAction;
  }
  if (state >= space_.size()) {
    ++counters_.bad_states;
    state = space_.size() - 1U;
  }
  ++counters_.decisions;
  std::uint8_t a = only;
  if (n == 1) {
    ++counters_.only_eligible;
    last_reason_ = kOnlyEligible;
  } else if (!cfg_.frozen && open_.valid && open_.s == state && open_.a < kMaxActions &&
             able[open_.a]) {
    // The state has not changed since the held choice: keep it.
    ++counters_.holds;
    last_reason_ = kHold;
    a = static_cast<std::uint8_t>(open_.a);
  } else if (cfg_.frozen) {
    ++counters_.exploitations;
    last_reason_ = kExploit;
    a = greedy(state, able, false);
  } else {
    a = choose(state, able);
    epsilon_ = std::max(cfg_.epsilon_min, epsilon_ * cfg_.epsilon_decay);
  }
  on_chosen(state, a);
  return a;
}

std::uint8_t TabularLearner::choose(std::size_t state,
                                    const std::array<bool, kMaxActions>& eligible) noexcept {
  if (rng_.uniform() < epsilon_) {
    ++counters_.explorations;
    last_reason_ = kExplore;
    return random_eligible(eligible);
  }
  ++counters_.exploitations;
  last_reason_ = kExploit;
  return greedy(state, eligible, true);
}

void TabularLearner::reward(const cas::SelectorState& state, std::uint8_t unit, double reward,
                            const cas::SelectorState& next) noexcept {
  if (unit >= cas::kSkillUnits) {
    ++counters_.bad_units;
    return;
  }
  const std::uint8_t a = unit_action_[unit];
  if (a == kNoAction) {
    ++counters_.unlearnt_rewards;
    return;
  }
  const std::size_t s = encode(state);
  const std::size_t nx = encode(next);
  if (nx < space_.size()) last_ = Last{true, nx, a};
  if (cfg_.hold_max_rewards == 0 || cfg_.frozen || !std::isfinite(reward) || s >= space_.size() ||
      nx >= space_.size()) {
    learn_action(s, a, reward, nx);  // counts what is wrong, or learns one period
    return;
  }
  // A reward that does not continue the held stretch (another state or unit,
  // or the stretch was left) closes it first.
  if (open_.valid && (open_.s != s || open_.a != a || open_.next != s)) close_open(false);
  if (!open_.valid) open_ = Open{true, s, a, 0.0, 1.0, 0, s};
  open_.reward += (cfg_.discount_per_decision ? 1.0 : open_.discount) * reward;
  open_.discount = cfg_.discount_per_decision ? cfg_.gamma : open_.discount * cfg_.gamma;
  ++open_.rewards;
  ++counters_.held_rewards;
  open_.next = nx;
  if (nx != s || open_.rewards >= cfg_.hold_max_rewards) close_open(false);
}

void TabularLearner::close_open(bool terminal) noexcept {
  if (!open_.valid) return;
  const Open o = open_;
  open_ = Open{};
  learn_action(o.s, o.a, o.reward, o.next, terminal ? 0.0 : o.discount);
}

void TabularLearner::learn_action(std::size_t state, std::size_t action, double reward,
                                  std::size_t next) noexcept {
  learn_action(state, action, reward, next, cfg_.gamma);
}

void TabularLearner::learn_action(std::size_t state, std::size_t action, double reward,
                                  std::size_t next, double discount) noexcept {
  if (!std::isfinite(reward) || !std::isfinite(discount)) {
    ++counters_.bad_rewards;
    return;
  }
  if (action >= actions_.count) {
    ++counters_.bad_units;
    return;
  }
  if (state >= space_.size() || next >= space_.size()) {
    ++counters_.bad_states;
    return;
  }
  if (cfg_.frozen) {
    ++counters_.frozen_rewards;
    return;
  }
  const double d = std::clamp(discount, 0.0, 1.0);
  if (cfg_.spread_pessimism > 0.0) note_target(state, action, spread_target(reward, next, d));
  learn(state, action, reward, next, d);
}

void TabularLearner::note_target(std::size_t state, std::size_t action, double target) noexcept {
  if (!std::isfinite(target)) return;
  Spread& p = spread_[state][action];
  if (p.n == UINT32_MAX) return;
  ++p.n;
  const double delta = target - p.mean;
  p.mean += delta / static_cast<double>(p.n);
  p.m2 += delta * (target - p.mean);
}

double TabularLearner::target_sd(std::size_t state, std::size_t action) const noexcept {
  const double w = std::max(0.0, cfg_.spread_prior_weight);
  if (state >= kMaxStates || action >= kMaxActions) return cfg_.spread_prior_sd;
  const Spread& p = spread_[state][action];
  const double n = static_cast<double>(p.n);
  const double denom = w + (n > 1.0 ? n - 1.0 : 0.0);
  if (!(denom > 0.0)) return cfg_.spread_prior_sd;
  const double var = (w * cfg_.spread_prior_sd * cfg_.spread_prior_sd + (n > 1.0 ? p.m2 : 0.0)) / denom;
  return std::sqrt(std::max(0.0, var));
}

void TabularLearner::end_episode(double terminal_reward) noexcept {
  const Last last = last_;
  last_ = Last{};
  if (cfg_.frozen) {
    open_ = Open{};
    return;
  }
  if (!std::isfinite(terminal_reward)) {
    ++counters_.bad_rewards;
    terminal_reward = 0.0;
  }
  if (terminal_reward != 0.0) {
    if (open_.valid) {
      // The end comes after the stretch's last period: discounted like a
      // period that followed it (per decision: not at all).
      open_.reward += (cfg_.discount_per_decision ? 1.0 : open_.discount) * terminal_reward;
    } else if (last.valid) {
      learn_action(last.next, last.a, terminal_reward, last.next, 0.0);
    }
  }
  close_open(true);
  on_end_episode();
}

double TabularLearner::q(std::size_t state, std::size_t action) const noexcept {
  if (table_count_ == 2) return 0.5 * (tables_[0].q(state, action) + tables_[1].q(state, action));
  return tables_[0].q(state, action);
}

std::uint32_t TabularLearner::visits(std::size_t state, std::size_t action) const noexcept {
  std::uint64_t n = tables_[0].visits(state, action);
  if (table_count_ == 2) n += tables_[1].visits(state, action);
  return n > UINT32_MAX ? UINT32_MAX : static_cast<std::uint32_t>(n);
}

double TabularLearner::value(std::size_t state, std::size_t action) const noexcept {
  return tables_[0].q(state, action);
}

double TabularLearner::spread_target(double reward, std::size_t next, double discount) const noexcept {
  return reward + discount * max_q(tables_[0], next);
}

double TabularLearner::greedy_score(std::size_t state, std::size_t action) const noexcept {
  double v = value(state, action);
  const double root_n = std::sqrt(1.0 + static_cast<double>(visits(state, action)));
  if (cfg_.pessimism > 0.0) v -= cfg_.pessimism / root_n;
  if (cfg_.spread_pessimism > 0.0) v -= cfg_.spread_pessimism * target_sd(state, action) / root_n;
  return v;
}

std::uint8_t TabularLearner::best_action(std::size_t state) const noexcept {
  if (actions_.count == 0) return kNoAction;
  std::uint8_t best = 0;
  for (std::size_t a = 1; a < actions_.count; ++a) {
    if (greedy_score(state, a) > greedy_score(state, best)) best = static_cast<std::uint8_t>(a);
  }
  return best;
}

double TabularLearner::alpha(std::size_t state, std::size_t action) const noexcept {
  return rate(tables_[0], state, action);
}

double TabularLearner::rate(const Table& t, std::size_t state, std::size_t action) const noexcept {
  return 1.0 / std::pow(1.0 + static_cast<double>(t.visits(state, action)), cfg_.omega);
}

double TabularLearner::max_q(const Table& t, std::size_t state) const noexcept {
  return t.q(state, argmax(t, state));
}

std::uint8_t TabularLearner::argmax(const Table& t, std::size_t state) const noexcept {
  std::uint8_t best = 0;
  for (std::size_t a = 1; a < actions_.count; ++a) {
    if (t.q(state, a) > t.q(state, best)) best = static_cast<std::uint8_t>(a);
  }
  return best;
}

std::uint8_t TabularLearner::greedy(std::size_t state,
                                    const std::array<bool, kMaxActions>& eligible,
                                    bool random_ties) noexcept {
  std::uint8_t best = kNoAction;
  std::uint32_t ties = 0;
  for (std::size_t a = 0; a < actions_.count; ++a) {
    if (!eligible[a]) continue;
    const double v = greedy_score(state, a);
    if (best == kNoAction || v > greedy_score(state, best)) {
      best = static_cast<std::uint8_t>(a);
      ties = 1;
    } else if (v == greedy_score(state, best) && random_ties) {
      // Reservoir choice among equal values: an untrained table explores
      // evenly instead of always taking the first action.
      ++ties;
      if (rng_.below(ties) == 0) best = static_cast<std::uint8_t>(a);
    }
  }
  return best;
}

std::uint8_t TabularLearner::random_eligible(
    const std::array<bool, kMaxActions>& eligible) noexcept {
  std::uint32_t n = 0;
  for (std::size_t a = 0; a < actions_.count; ++a) n += eligible[a] ? 1U : 0U;
  std::uint32_t pick = rng_.below(n);
  for (std::size_t a = 0; a < actions_.count; ++a) {
    if (!eligible[a]) continue;
    if (pick == 0) return static_cast<std::uint8_t>(a);
    --pick;
  }
  return kNoAction;
}

}  // namespace marca::agents::learning
