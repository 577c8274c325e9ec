// TabularLearner: the common base of the learning Smart Selectors (Q-learning,
// SARSA, Double Q-learning, UCB1). It maps the agent's skill units to actions
// by name, encodes the SelectorState through a StateSpace, keeps the table(s),
// visit counts, counters, the seeded PRNG and the last decision's reason, and
// saves/loads the table crash-safely (docs/learning.md). select() and reward()
// are the real-time path: no heap, bounded loops. save()/load() are not.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "marca/agents/cas/selector.hpp"
#include "marca/agents/learning/q_table.hpp"
#include "marca/agents/learning/rng.hpp"
#include "marca/agents/learning/state_space.hpp"

namespace marca::agents::learning {

// The numbers are the persisted algorithm ids: never renumber.
enum class Algorithm : std::uint8_t { kQLearning = 1, kSarsa = 2, kDoubleQ = 3, kUcb = 4 };
// "q-learning", "sarsa", "double-q", "ucb".
[[nodiscard]] std::string_view to_string(Algorithm a) noexcept;
// False (and `out` untouched) for any other name.
[[nodiscard]] bool algorithm_from_name(std::string_view name, Algorithm& out) noexcept;

// The actions a learner chooses between, named like the skill units that
// carry them out (static strings). The agent's unit k is action j when
// units[k]->name() == names[j], whatever order the units were registered in.
struct ActionSet {
  std::array<std::string_view, kMaxActions> names{};
  std::size_t count{0};
  [[nodiscard]] std::size_t find(std::string_view name) const noexcept;  // count when absent
};

// Q prior for the default table: Q0(state, action). nullptr: zeros.
using PriorFn = double (*)(const cas::SelectorState& state, std::size_t action) noexcept;

struct LearnerConfig {
  // Discount of rule (4) (Q-learning, SARSA, Double Q; UCB ignores it).
  double gamma{0.9};
  // Per-pair learning rate alpha = 1 / (1 + n(s,a))^omega, n the updates the
  // pair had before; omega in (0.5, 1] (Even-Dar & Mansour 2003). Values
  // outside are clamped into that range.
  double omega{0.8};
  // epsilon-greedy: epsilon = max(epsilon_min, epsilon0 * epsilon_decay^decisions).
  double epsilon0{0.3};
  double epsilon_min{0.02};
  double epsilon_decay{0.999};
  // UCB1 exploration weight: mean + ucb_c * sqrt(2 ln N(s) / n(s,a)). Its unit
  // is the reward's: about the spread of one decision's reward.
  double ucb_c{2.0};
  std::uint64_t seed{0x4d415243'41524c31ULL};
  // The default table (at construction, reset() and a load with no valid copy).
  PriorFn prior{nullptr};
  // Evaluation: greedy choices, no table updates.
  bool frozen{false};
  // Pessimism of the greedy choice (Q-learning, SARSA, Double Q): an action
  // scores Q(s,a) - pessimism / sqrt(1 + n(s,a)), so a value learnt from a
  // few samples must beat a well-sampled one by more than its uncertainty
  // before the greedy policy takes it. 0: plain argmax. Reward units.
  double pessimism{0.0};
  // Spread-aware pessimism (every greedy choice: Q-learning, SARSA, Double Q,
  // and UCB1's frozen one; UCB1 explores by its index): the greedy score
  // also subtracts spread_pessimism * sd(s,a) / sqrt(1 + n(s,a)), where sd is
  // the spread of the pair's update targets in the greedy score's units
  // (reward + discount * max Q(next); Double Q: of the sum of its two tables;
  // UCB1: of the rewards, whose mean it learns)
  // shrunk toward spread_prior_sd with the weight of spread_prior_weight
  // samples. A unit whose few returns were lucky, in a state where returns
  // scatter by hundreds, must then beat a well-known one by its standard
  // error before the greedy policy takes it: a lower confidence bound. The
  // statistics live in memory only (a loaded table starts them afresh at
  // the prior spread). 0: off. Reward units (spread_prior_sd).
  double spread_pessimism{0.0};
  double spread_prior_sd{100.0};
  double spread_prior_weight{2.0};
  // Decision holding (a semi-Markov decision per stretch of unchanged state):
  // while the encoded state stays the same, select() keeps the unit it chose
  // (reason "hold": no exploration draw) and reward() sums the periods'
  // rewards, discounted by gamma per period, into one transition, learnt when
  // the state changes, after `hold_max_rewards` rewards, or at the episode's
  // end (as terminal). The comparison of two units is then of the stretch
  // each would drive, not of one period's cost. 0: every reward is learnt
  // alone (the one-step rule (4)).
  std::uint32_t hold_max_rewards{0};
  // With holding: discount per decision, not per period. A held stretch's
  // rewards are summed undiscounted and the next decision's value is
  // discounted by gamma once, whatever the stretch's length, so the horizon
  // is about 1 / (1 - gamma) decisions (most of an episode at 0.9), the
  // measure an episode's total reward compares.
  bool discount_per_decision{false};
};
using QLearningConfig = LearnerConfig;
using SarsaConfig = LearnerConfig;
using DoubleQConfig = LearnerConfig;
using UcbConfig = LearnerConfig;

struct LearnerCounters {
  std::uint64_t decisions{0};      // select() calls that chose a unit
  std::uint64_t explorations{0};   // ... at random (epsilon)
  std::uint64_t exploitations{0};  // ... greedily
  std::uint64_t ucb_choices{0};    // ... by the UCB1 index
  std::uint64_t only_eligible{0};  // ... because one unit was eligible
  std::uint64_t no_eligible{0};    // select() with nothing to choose
  // Eligible units whose name is no action, passed over for a learnt one.
  std::uint64_t unknown_units{0};
  // select() calls where no eligible unit was a learnt action (e.g. the
  // Navigational "stop" unit for (stop)): the first eligible unit is chosen.
  std::uint64_t unlearnt_choices{0};
  std::uint64_t unlearnt_rewards{0};  // rewards for such a unit (ignored)
  std::uint64_t updates{0};           // table updates
  std::uint64_t frozen_rewards{0};    // rewards ignored in frozen mode
  std::uint64_t bad_states{0};        // states with a feature out of range or missing
  std::uint64_t bad_units{0};    // rewards for a unit index out of range, or an action out of range
  std::uint64_t bad_rewards{0};  // non-finite rewards (ignored)
  std::uint64_t holds{0};        // select() calls that kept the held unit (hold_max_rewards)
  std::uint64_t held_rewards{0}; // rewards summed into a held transition
};

// Outcome of save()/load(): `message` names the file(s) and what was wrong.
struct PersistResult {
  bool ok{false};
  std::uint64_t seq{0};      // sequence number written / loaded
  std::string file{};        // the copy written / loaded
  bool used_default{false};  // load: no valid copy, the default table is in place
  std::string message{};
};

class TabularLearner : public cas::SmartSelector {
 public:
  static constexpr std::uint8_t kNoAction = 0xFF;
  using Table = QTable<kMaxStates, kMaxActions>;

  TabularLearner(const TabularLearner&) = delete;
  TabularLearner& operator=(const TabularLearner&) = delete;
  ~TabularLearner() override = default;

  // ---- cas::SmartSelector (real-time) ----
  [[nodiscard]] cas::UnitChoice select(
      const cas::SelectorState& state, cas::ActionKind action,
      const std::array<cas::SkillUnit*, cas::kSkillUnits>& units,
      const std::array<bool, cas::kSkillUnits>& eligible) noexcept final;
  void reward(const cas::SelectorState& state, std::uint8_t unit, double reward,
              const cas::SelectorState& next) noexcept final;

  // The same on table indices (tests, offline training).
  // `eligible[a]` for actions; returns the action or kNoAction.
  [[nodiscard]] std::uint8_t choose_action(std::size_t state,
                                           const std::array<bool, kMaxActions>& eligible) noexcept;
  void learn_action(std::size_t state, std::size_t action, double reward,
                    std::size_t next) noexcept;
  // One transition of `discount` (gamma^k for k periods; 0: terminal).
  void learn_action(std::size_t state, std::size_t action, double reward, std::size_t next,
                    double discount) noexcept;
  // A held transition is open (hold_max_rewards > 0).
  [[nodiscard]] bool holding() const noexcept { return open_.valid; }
  // The episode ended: a held stretch closes as terminal (no bootstrap) and
  // SARSA closes its pending transition so. `terminal_reward` is what the
  // end itself is worth (the cost-to-go form's unfinished route,
  // nav_unfinished_route_reward()): it joins the open stretch, or, with none
  // open, is learnt as a terminal transition of the last reward's next state
  // and unit (where the run ended). Non-finite: counted in bad_rewards and
  // ignored. Frozen: nothing is learnt.
  void end_episode(double terminal_reward = 0.0) noexcept;

  // ---- unit <-> action ----
  // Maps units by name (select() does the same on every call).
  void bind_units(const std::array<cas::SkillUnit*, cas::kSkillUnits>& units) noexcept;
  // The action of the agent's unit k, or kNoAction.
  [[nodiscard]] std::uint8_t action_of_unit(std::size_t unit) const noexcept;

  // ---- inspection ----
  [[nodiscard]] Algorithm algorithm() const noexcept { return algorithm_; }
  [[nodiscard]] const StateSpace& space() const noexcept { return space_; }
  [[nodiscard]] const ActionSet& actions() const noexcept { return actions_; }
  [[nodiscard]] const LearnerConfig& config() const noexcept { return cfg_; }
  [[nodiscard]] std::size_t states() const noexcept { return space_.size(); }
  [[nodiscard]] std::size_t action_count() const noexcept { return actions_.count; }
  // The learnt value (Double Q: the mean of both tables; UCB: the mean reward).
  [[nodiscard]] double q(std::size_t state, std::size_t action) const noexcept;
  // Updates of the pair (Double Q: both tables together).
  [[nodiscard]] std::uint32_t visits(std::size_t state, std::size_t action) const noexcept;
  // What the greedy choice compares: q() less the pessimism terms.
  [[nodiscard]] double greedy_score(std::size_t state, std::size_t action) const noexcept;
  // The spread estimate of spread_pessimism (prior-shrunk sd of the targets).
  [[nodiscard]] double target_sd(std::size_t state, std::size_t action) const noexcept;
  // Greedy action over all actions; ties: the lowest index.
  [[nodiscard]] std::uint8_t best_action(std::size_t state) const noexcept;
  // The learning rate the pair's next update uses (table 0).
  [[nodiscard]] double alpha(std::size_t state, std::size_t action) const noexcept;
  [[nodiscard]] double epsilon() const noexcept { return epsilon_; }
  // "explore", "exploit", "ucb", "only eligible", "not learnt: first eligible",
  // "no eligible unit" (static).
  [[nodiscard]] std::string_view last_reason() const noexcept { return last_reason_; }
  [[nodiscard]] const LearnerCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] std::size_t table_count() const noexcept { return table_count_; }
  [[nodiscard]] const Table& table(std::size_t k) const noexcept { return tables_[k < 2 ? k : 0]; }
  [[nodiscard]] Table& table(std::size_t k) noexcept { return tables_[k < 2 ? k : 0]; }

  // ---- modes ----
  void set_frozen(bool frozen) noexcept { cfg_.frozen = frozen; }
  [[nodiscard]] bool frozen() const noexcept { return cfg_.frozen; }
  // Back to the start: the default table (prior or zeros), no visits, epsilon0,
  // the seed, zero counters, nothing pending (the sequence number is kept).
  void reset() noexcept;

  // ---- persistence (not real-time: file I/O, may allocate) ----
  // Writes `<path>.a` or `<path>.b`, whichever does not hold the newest valid
  // table, with the next sequence number; tmp + fsync + rename + fsync(dir).
  [[nodiscard]] PersistResult save(std::string_view path);
  // The newest valid of `<path>.a` / `<path>.b`; with neither valid, the
  // default table is installed, used_default is set and ok is false.
  [[nodiscard]] PersistResult load(std::string_view path);
  [[nodiscard]] std::uint64_t sequence() const noexcept { return seq_; }
  // What save() writes (tables, visits, epsilon, sequence, decisions), copied
  // from a learner of the same algorithm and shape without allocating: the
  // loop copies its learner into a shadow that a non-real-time thread then
  // saves. False (nothing copied) when the two differ in algorithm or shape.
  [[nodiscard]] bool copy_persisted_from(const TabularLearner& other) noexcept;

 protected:
  TabularLearner(Algorithm algorithm, std::size_t table_count, const StateSpace& space,
                 const ActionSet& actions, const LearnerConfig& cfg) noexcept;

  // Called after every choice (any reason), e.g. for SARSA's next action.
  virtual void on_chosen(std::size_t, std::uint8_t) noexcept {}
  // Picks among eligible actions (at least two are eligible; never frozen).
  [[nodiscard]] virtual std::uint8_t choose(std::size_t state,
                                            const std::array<bool, kMaxActions>& eligible) noexcept;
  // One experience tuple (never frozen, reward finite, indices valid);
  // `discount` multiplies the next state's value: gamma for one period,
  // gamma^k for a held stretch of k, 0 at a terminal.
  virtual void learn(std::size_t state, std::size_t action, double reward, std::size_t next,
                     double discount) noexcept = 0;
  virtual void on_end_episode() noexcept {}
  virtual void on_reset() noexcept {}
  // The value select() maximises when greedy (Double Q: the sum of both).
  [[nodiscard]] virtual double value(std::size_t state, std::size_t action) const noexcept;
  // One update's target in value()'s units, whose spread spread_pessimism
  // weighs: reward + discount * max Q(next) for Q-learning and SARSA.
  [[nodiscard]] virtual double spread_target(double reward, std::size_t next, double discount) const noexcept;

  // Helpers for the algorithms.
  [[nodiscard]] double rate(const Table& t, std::size_t state, std::size_t action) const noexcept;
  [[nodiscard]] double max_q(const Table& t, std::size_t state) const noexcept;
  [[nodiscard]] std::uint8_t argmax(const Table& t, std::size_t state) const noexcept;
  [[nodiscard]] std::uint8_t greedy(std::size_t state,
                                    const std::array<bool, kMaxActions>& eligible,
                                    bool random_ties) noexcept;
  [[nodiscard]] std::uint8_t random_eligible(
      const std::array<bool, kMaxActions>& eligible) noexcept;
  void set_reason(std::string_view r) noexcept { last_reason_ = r; }
  [[nodiscard]] std::size_t encode(const cas::SelectorState& s) noexcept;

  LearnerConfig cfg_;
  LearnerCounters counters_{};
  SplitMix64 rng_;
  std::array<Table, 2> tables_{};

 private:
  void install_default() noexcept;
  // Empty tables and spread statistics: what the default and a load start from.
  void clear_learnt() noexcept;
  void close_open(bool terminal) noexcept;

  // The held transition (hold_max_rewards): its discounted reward so far.
  struct Open {
    bool valid{false};
    std::size_t s{0};
    std::size_t a{0};
    double reward{0.0};
    double discount{1.0};  // gamma^rewards
    std::uint32_t rewards{0};
    std::size_t next{0};
  };
  Open open_{};
  // Where the last reward left the episode: its next state and action (for
  // end_episode's terminal reward when no stretch is open).
  struct Last {
    bool valid{false};
    std::size_t next{0};
    std::size_t a{0};
  };
  Last last_{};
  // Welford statistics of each pair's update targets (spread_pessimism).
  struct Spread {
    std::uint32_t n{0};
    double mean{0.0};
    double m2{0.0};
  };
  std::array<std::array<Spread, kMaxActions>, kMaxStates> spread_{};
  static_assert(sizeof(spread_) == 24U * 1024U, "docs/learning.md quotes 24 KiB for the spread statistics");
  void note_target(std::size_t state, std::size_t action, double target) noexcept;

  Algorithm algorithm_;
  std::size_t table_count_;
  StateSpace space_;
  ActionSet actions_;
  std::array<std::uint8_t, cas::kSkillUnits> unit_action_{};
  double epsilon_{0.0};
  std::string_view last_reason_{};
  std::uint64_t seq_{0};
};

}  // namespace marca::agents::learning
