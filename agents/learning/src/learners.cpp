// Update rules of the four learners: Q-learning (rule (4) of the paper), SARSA,
// Double Q-learning and UCB1.
#include "marca/agents/learning/learners.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace marca::agents::learning {

// ---- Q-learning ----

void QLearning::learn(std::size_t s, std::size_t a, double r, std::size_t next,
                      double discount) noexcept {
  Table& t = tables_[0];
  const double alpha = rate(t, s, a);
  const double target = r + discount * max_q(t, next);
  t.set_q(s, a, (1.0 - alpha) * t.q(s, a) + alpha * target);
  t.visit(s, a);
  ++counters_.updates;
}

// ---- SARSA ----

void Sarsa::on_chosen(std::size_t s, std::uint8_t a) noexcept {
  last_choice_state_ = s;
  last_choice_ = a;
}

void Sarsa::learn(std::size_t s, std::size_t a, double r, std::size_t next,
                  double discount) noexcept {
  if (pending_.valid) {
    const Table& t = tables_[0];
    double boot = 0.0;
    if (s == pending_.next) {
      boot = t.q(s, a);  // the action actually run in s'
    } else if (last_choice_ != kNoAction && last_choice_state_ == pending_.next) {
      boot = t.q(pending_.next, last_choice_);
    } else {
      boot = max_q(t, pending_.next);
    }
    update(pending_, boot);
  }
  pending_ = Pending{true, s, a, r, next, discount};
}

void Sarsa::update(const Pending& p, double bootstrap) noexcept {
  Table& t = tables_[0];
  const double alpha = rate(t, p.s, p.a);
  t.set_q(p.s, p.a, (1.0 - alpha) * t.q(p.s, p.a) + alpha * (p.r + p.discount * bootstrap));
  t.visit(p.s, p.a);
  ++counters_.updates;
}

void Sarsa::on_end_episode() noexcept {
  if (pending_.valid) update(pending_, 0.0);
  pending_ = Pending{};
  last_choice_ = kNoAction;
}

void Sarsa::on_reset() noexcept {
  pending_ = Pending{};
  last_choice_ = kNoAction;
}

// ---- Double Q-learning ----

void DoubleQ::learn(std::size_t s, std::size_t a, double r, std::size_t next,
                    double discount) noexcept {
  const std::size_t k = (rng_.next() >> 63) != 0 ? 1U : 0U;
  Table& upd = tables_[k];
  const Table& other = tables_[1U - k];
  const double alpha = rate(upd, s, a);
  const double target = r + discount * other.q(next, argmax(upd, next));
  upd.set_q(s, a, (1.0 - alpha) * upd.q(s, a) + alpha * target);
  upd.visit(s, a);
  ++counters_.updates;
}

double DoubleQ::value(std::size_t s, std::size_t a) const noexcept {
  return tables_[0].q(s, a) + tables_[1].q(s, a);
}

double DoubleQ::spread_target(double r, std::size_t next, double discount) const noexcept {
  double best = -std::numeric_limits<double>::infinity();
  for (std::size_t b = 0; b < action_count(); ++b) best = std::max(best, value(next, b));  // >= 1 action: learn_action checked
  return 2.0 * r + discount * best;
}

// ---- UCB1 ----

double Ucb1::index(std::size_t s, std::size_t a) const noexcept {
  const Table& t = tables_[0];
  const std::uint32_t n = t.visits(s, a);
  if (n == 0) return std::numeric_limits<double>::infinity();
  double total = 0.0;
  for (std::size_t b = 0; b < action_count(); ++b) total += static_cast<double>(t.visits(s, b));
  return t.q(s, a) + cfg_.ucb_c * std::sqrt(2.0 * std::log(total) / static_cast<double>(n));
}

std::uint8_t Ucb1::choose(std::size_t s, const std::array<bool, kMaxActions>& eligible) noexcept {
  std::uint8_t best = kNoAction;
  double best_index = 0.0;
  for (std::size_t a = 0; a < action_count(); ++a) {
    if (!eligible[a]) continue;
    const double i = index(s, a);
    if (best == kNoAction || i > best_index) {
      best = static_cast<std::uint8_t>(a);
      best_index = i;
    }
  }
  ++counters_.ucb_choices;
  set_reason("ucb");
  return best;
}

void Ucb1::learn(std::size_t s, std::size_t a, double r, std::size_t, double) noexcept {
  Table& t = tables_[0];
  const std::uint32_t n = t.visits(s, a);
  // The first sample replaces the prior: the mean is of observed rewards only.
  const double mean = n == 0 ? r : t.q(s, a) + (r - t.q(s, a)) / (static_cast<double>(n) + 1.0);
  t.set_q(s, a, mean);
  t.visit(s, a);
  ++counters_.updates;
}

}  // namespace marca::agents::learning
