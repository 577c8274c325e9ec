// One episode of the experiment behind an interface: the harness asks an
// EpisodeRunner to run episode `episode` of seed `seed` with a Smart
// Selector and gets the outcome. The real runner (SimEpisodeRunner) draws the
// world variant from (seed, episode) and runs simrun::run_mission; the tests
// inject a small deterministic fake. run() is called from several threads at
// once (--jobs): implementations keep no mutable shared state.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <vector>

#include "marca/agents/cas/selector.hpp"
#include "marca/experiment/config.hpp"
#include "marca/experiment/variant.hpp"

namespace marca::experiment {

struct EpisodeSpec {
  std::string_view policy;
  std::uint64_t seed{0};
  std::size_t episode{0};  // 0-based; evaluation episodes follow the training ones
  bool evaluation{false};
  // What the Navigational Agent gives the selector (ExperimentConfig::learner_reward).
  agents::learning::NavLearnerReward learner_reward{agents::learning::NavLearnerReward::kFull};
};

// Skill units in the paper's order (HUMAN, DELIBERATIVE, REACTIVE), as
// marca::learning's NavAction numbers them.
inline constexpr std::array<std::string_view, 3> kNavUnits{"human", "deliberative", "reactive"};

struct EpisodeOutcome {
  bool ok{false};
  std::string error;               // !ok: what failed (the harness stops)
  double reward{0.0};              // sum of the Navigational reward over the decision steps
  double remaining_route_m{0.0};   // the way to the goal left at the end (0 when arrived)
  std::uint64_t collisions{0};
  bool arrived{false};
  std::uint64_t human_interventions{0};
  double sim_time_s{0.0};
  double wall_time_s{0.0};         // not part of results.json (it would differ between runs)
  std::uint64_t decisions{0};
  std::array<std::uint64_t, 3> unit_choices{};  // per kNavUnits
  std::string stop_reason;
  std::string variant;             // WorldVariant::describe()
  std::string trace_dir;           // where its report went (--trace), else empty
};

class EpisodeRunner {
 public:
  virtual ~EpisodeRunner() = default;
  [[nodiscard]] virtual EpisodeOutcome run(const EpisodeSpec& spec, agents::cas::SmartSelector& selector) = 0;
};

// The real one: simrun::run_mission on the variant, no output files, quiet.
class SimEpisodeRunner final : public EpisodeRunner {
 public:
  SimEpisodeRunner(const VariantGenerator& generator, double max_episode_s) noexcept
      : gen_(generator), max_episode_s_(max_episode_s) {}
  [[nodiscard]] EpisodeOutcome run(const EpisodeSpec& spec, agents::cas::SmartSelector& selector) override;
  // Episodes whose full mission report goes to `dir`/<policy>-seed<S>-ep<E>/.
  void set_traces(std::vector<TraceSpec> traces, std::string dir) {
    traces_ = std::move(traces);
    trace_dir_ = std::move(dir);
  }

 private:
  const VariantGenerator& gen_;
  double max_episode_s_;
  std::vector<TraceSpec> traces_;
  std::string trace_dir_;
};

}  // namespace marca::experiment
