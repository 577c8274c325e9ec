// The experiment of Figs 6 and 7: for each seed of the shard and each policy,
// a fresh policy (seeded by the seed) runs the training episodes and then the
// evaluation episodes, every episode in the world variant of (seed, episode).
// The per-run records go to shard-I-of-M.json; results.json is built from the
// shard files alone, so one unsharded run and the merge of its shards give the
// same results.json. docs/experiment.md.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "marca/experiment/config.hpp"
#include "marca/experiment/episode.hpp"
#include "marca/experiment/policy.hpp"

namespace marca::experiment {

// Bumped whenever the variant generator's draws or the record layout change:
// merge refuses to mix shards of different versions.
inline constexpr int kFormatVersion = 1;
inline constexpr std::size_t kNavStates = 72;
// Per run, at most this many decision-step Q samples of the Fig 7 states.
inline constexpr std::size_t kMaxQSteps = 20000;

struct EpisodeRecord {
  double reward{0.0};
  std::uint64_t collisions{0};
  bool arrived{false};
  std::uint64_t human_interventions{0};
  double sim_time_s{0.0};
  std::uint64_t decisions{0};
  std::array<std::uint64_t, 3> unit_choices{};  // kNavUnits order
  std::string stop_reason;
  std::string variant;
  // Learners: Q of the two Fig 7 states after the episode, [state][action].
  std::array<std::array<double, 3>, 2> fig7_q{};
};

// One Q sample of a Fig 7 state, taken when a decision step updated it.
struct QStep {
  std::uint64_t step{0};     // learning steps (rewards) of the run so far
  std::uint32_t episode{0};
  std::uint8_t which{0};     // 0 or 1: which Fig 7 state
  std::array<double, 3> q{};
};

struct RunRecord {
  std::string policy;
  std::uint64_t seed{0};
  bool learns{false};
  std::vector<EpisodeRecord> episodes;  // training, then evaluation
  std::array<std::uint64_t, kNavStates> state_visits{};  // decisions taken in each state
  std::vector<QStep> q_steps;
  std::uint64_t q_steps_dropped{0};
  // Learners: the table after training, Q[state][action] (HUMAN, DELIBERATIVE, REACTIVE).
  std::vector<std::array<double, 3>> final_q;
};

struct ShardFile {
  ExperimentConfig cfg;     // only the fields that define the experiment are stored
  std::vector<RunRecord> runs;
  double wall_time_s{0.0};  // this shard's wall time (not in results.json)
};

// Called after each episode (from worker threads, serialised by the harness).
struct ProgressEvent {
  std::string_view policy;
  std::uint64_t seed{0};
  std::size_t episode{0};        // 0-based
  std::size_t episodes{0};       // training + evaluation per run
  bool evaluation{false};
  double reward{0.0};
  double running_mean{0.0};      // this policy, all its episodes so far
  std::size_t done{0};           // episodes finished in this shard
  std::size_t total{0};
  double elapsed_s{0.0};
};
using ProgressFn = std::function<void(const ProgressEvent&)>;

// Runs the shard's seeds; false with `error` (a failed mission stops the run:
// an episode is never dropped silently).
[[nodiscard]] bool run_shard(const ExperimentConfig& cfg, EpisodeRunner& runner, const PolicyFactory& factory,
                             const ProgressFn& progress, ShardFile& out, std::string& error);

[[nodiscard]] std::string shard_file_name(Shard s);  // "shard-0-of-1.json"
[[nodiscard]] nlohmann::json shard_to_json(const ShardFile& s);
[[nodiscard]] bool shard_from_json(const nlohmann::json& j, ShardFile& out, std::string& error);

// The shard files found in `dirs` (shard-*.json), loaded; false with the file and reason.
[[nodiscard]] bool load_shards(const std::vector<std::string>& dirs, std::vector<ShardFile>& out, std::string& error);

// results.json from complete shards: every seed of the experiment exactly
// once, the same config everywhere, the same variants for every policy.
[[nodiscard]] bool build_results(const std::vector<ShardFile>& shards, nlohmann::json& results, std::string& error);

// The PASS/FAIL lines of the goal (results["comparison"]["checks"]) and the headline.
void print_report(const nlohmann::json& results, std::FILE* out);
// True when every goal check passed.
[[nodiscard]] bool goal_passed(const nlohmann::json& results);

// Writes the plot data (fig6.dat, fig7.dat, curves.dat) and renders
// fig6_reward.png, fig7_qvalues.png, learning_curves.png with the gnuplot
// scripts in `toolchain_dir`; false with the reason (the data files stay).
[[nodiscard]] bool write_plots(const nlohmann::json& results, const std::string& out_dir,
                               const std::string& toolchain_dir, std::string& error);

}  // namespace marca::experiment
