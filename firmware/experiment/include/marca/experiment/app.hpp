// What `marca experiment` does once its arguments are parsed: run this
// process's shard with the simulated missions (or merge shard files), write
// shard-I-of-M.json, and for a complete experiment results.json, the plots
// and the PASS/FAIL lines. Exit codes as the host tool's: 0 ran, 1 the job
// failed (or --require-pass and a check failed), 2 bad input.
#pragma once

#include <string>
#include <vector>

#include "marca/experiment/config.hpp"
#include "marca/experiment/episode.hpp"
#include "marca/experiment/experiment.hpp"

namespace marca::experiment {

// sim/scenarios/{default,critical_door,local_minimum,person_crossing}.yaml;
// empty when the sim folder is not found.
[[nodiscard]] std::vector<std::string> default_worlds();

// Writes `shard` and, when it is the whole experiment (shard 0/1), results.json
// and the plots into cfg.out_dir; prints the report. Used by run and merge.
[[nodiscard]] int finish_outputs(const ExperimentConfig& cfg, const std::vector<ShardFile>& shards,
                                 bool write_shard_file);

// Run with an injected runner and policy factory (the tests' fake) or, with
// the overload below, the simulated missions and marca::learning.
[[nodiscard]] int run_experiment(ExperimentConfig cfg, EpisodeRunner& runner, const PolicyFactory& factory);
[[nodiscard]] int run_experiment(ExperimentConfig cfg);
[[nodiscard]] int run_merge(const std::vector<std::string>& dirs, const ExperimentConfig& out_cfg);

}  // namespace marca::experiment
