// What one `marca experiment` run is: episodes, seeds, the shard of the
// seeds this process runs, the policies, the worlds, the Fig 7 states; and
// the command line that fills it (shared by `marca experiment` and the tests,
// so every bad argument gets the same message in both). docs/experiment.md.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

#include "marca/agents/learning/nav_reward.hpp"

namespace marca::experiment {

// The policies the harness knows: the learners of marca::learning, the
// paper's intuitive rule, and "rule-reactive", the rule with REACTIVE for a
// clear way (a diagnostic: what REACTIVE is worth where the rule plans).
inline constexpr std::array<std::string_view, 6> kPolicyNames{"q-learning", "intuitive", "sarsa",
                                                              "double-q",   "ucb",       "rule-reactive"};
[[nodiscard]] bool known_policy(std::string_view name) noexcept;
// "q-learning, intuitive, ...": for the error messages.
[[nodiscard]] std::string known_policies_text();
// The results.json key of a policy: "q-learning" -> "q_learning".
[[nodiscard]] std::string policy_key(std::string_view name);

// Shard I of M: this process runs the seeds whose 0-based position p in the
// seed list has p % M == I (round-robin, so shards stay balanced).
struct Shard {
  std::size_t index{0};
  std::size_t count{1};
  friend bool operator==(const Shard&, const Shard&) = default;
};
// "I/M"; false with `error` naming what was wrong.
[[nodiscard]] bool parse_shard(std::string_view text, Shard& out, std::string& error);
[[nodiscard]] std::vector<std::uint64_t> shard_seeds(std::uint64_t first_seed, std::size_t seeds, Shard shard);

// Navigational state as the five factors O, LM, CO (0/1), RE, HE (0 low,
// 1 medium, 2 high), the order of FactorValues::state().
using NavState = std::array<std::uint8_t, 5>;
[[nodiscard]] std::string format_state(const NavState& s);  // "O=0 LM=0 CO=1 RE=high HE=high"
[[nodiscard]] std::string format_state_arg(const NavState& s);  // "0,0,1,2,2"
// "O,LM,CO,RE,HE/O,LM,CO,RE,HE" (digits); false with the reason.
[[nodiscard]] bool parse_fig7_states(std::string_view text, std::array<NavState, 2>& out, std::string& error);
// The index of a state in the Navigational learners' table (kNavStateSpace).
[[nodiscard]] std::size_t nav_state_index(const NavState& s) noexcept;

// The default Fig 7 pair: an unexpected obstacle (no local minimum, no
// critical obstacle) with the robot's energy high and low, human energy high
// in both. Chosen on the tuning seeds 1..10 (docs/experiment.md says why).
inline constexpr std::array<NavState, 2> kDefaultFig7States{NavState{1, 0, 0, 2, 2}, NavState{1, 0, 0, 0, 2}};

// One episode whose mission report the run also writes (--trace): the
// policy, the seed and the episode (0-based here; 1-based on the command
// line, as the progress lines count).
struct TraceSpec {
  std::string policy;
  std::uint64_t seed{0};
  std::size_t episode{0};
  friend bool operator==(const TraceSpec&, const TraceSpec&) = default;
};
// "POLICY:SEED:EPISODE"; false with `error` naming what was wrong.
[[nodiscard]] bool parse_trace(std::string_view text, TraceSpec& out, std::string& error);

struct ExperimentConfig {
  std::size_t episodes{100};       // training episodes per seed and policy
  std::size_t seeds{30};
  std::uint64_t first_seed{1};     // seeds are first_seed, first_seed + 1, ...
  std::size_t eval_episodes{10};   // greedy, frozen episodes after training (0: none)
  std::vector<std::string> worlds;  // scenario files; empty = the defaults (resolved by the caller)
  std::vector<std::string> policies{"q-learning", "intuitive"};
  Shard shard{};
  std::size_t jobs{1};
  double max_episode_s{150.0};     // an episode's simulated time is capped here
  std::array<NavState, 2> fig7_states{kDefaultFig7States};
  std::string out_dir{"out/experiment"};
  bool plot{true};
  bool quiet{false};
  bool require_pass{false};        // exit 1 when a goal check fails
  std::vector<TraceSpec> traces;   // episodes whose report goes to <out>/trace/
  // Changes to the learners' Navigational defaults, "KEY=VALUE" in the order
  // given (--learner-set; apply_learner_setting() lists the keys). Part of
  // the recorded configuration, so shards run with other settings never merge.
  std::vector<std::string> learner_set;
  // Every learner starts from the table saved at `<warm_start>/<policy>`
  // (.a / .b) instead of the prior: a chair that ships with a table learnt
  // elsewhere. Empty: the prior. Part of the recorded configuration.
  std::string warm_start;
  // What the learners are given as reward (--learner-reward; docs/learning.md,
  // "The learner's reward"): the full Navigational reward, or its cost-to-go
  // form with the unfinished route paid at each episode's end. The measure
  // (every policy's reward per episode) is the full reward either way. Part
  // of the recorded configuration.
  agents::learning::NavLearnerReward learner_reward{agents::learning::NavLearnerReward::kCostToGo};
  // Each learner's table after its training episodes is saved to
  // `<save_tables>/seed-<S>/<policy>` (a folder --warm-start reads). Empty: none.
  std::string save_tables;
};

// Everything else that can be wrong with a config (ranges, duplicates).
[[nodiscard]] std::optional<std::string> validate(const ExperimentConfig& c);

// The command line. `texts` keep what the user typed for the fields that
// need parsing after CLI11 (shard, policies, Fig 7 states).
struct CliArgs {
  ExperimentConfig cfg{};
  std::string shard_text;
  std::string policies_text;
  std::string fig7_text;
  std::vector<std::string> trace_texts;
  std::string learner_reward_text;
  bool no_plot{false};
  // `marca experiment merge DIR... --out DIR` (or --merge DIR...).
  std::vector<std::string> merge_dirs;
  bool merge{false};
};

// Adds the options of `marca experiment` (and its `merge` subcommand) to `sub`.
// Returns the merge subcommand.
CLI::App* add_cli_options(CLI::App& sub, CliArgs& args);
// After CLI11 parsed: turns the texts into the config and validates it.
[[nodiscard]] std::optional<std::string> finish_cli(CliArgs& args);

}  // namespace marca::experiment
