// The experiment command's job (app.hpp): files, plots, report, progress.
#include "marca/version.hpp"
#include "marca/experiment/app.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "marca/simrun/mission.hpp"

namespace marca::experiment {

namespace fs = std::filesystem;

namespace {

std::string fmt_duration(double s) {
  if (!(s >= 0.0)) return "?";
  const long t = static_cast<long>(s + 0.5);
  char b[32];
  if (t >= 3600) std::snprintf(b, sizeof b, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60) std::snprintf(b, sizeof b, "%ldm%02lds", t / 60, t % 60);
  else std::snprintf(b, sizeof b, "%lds", t);
  return b;
}

bool write_json(const std::string& path, const nlohmann::json& j, std::string& error) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    if (!f) {
      error = "cannot write " + tmp;
      return false;
    }
    f << j.dump(1) << "\n";
    if (!f.good()) {
      error = "cannot write " + tmp;
      return false;
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    error = "cannot rename " + tmp + " to " + path + ": " + ec.message();
    return false;
  }
  return true;
}

ProgressFn make_progress(bool quiet) {
  if (quiet) return {};
  const bool tty = isatty(STDERR_FILENO) != 0;
  return [tty](const ProgressEvent& e) {
    const double eta = e.done > 0 ? e.elapsed_s / static_cast<double>(e.done) * static_cast<double>(e.total - e.done) : -1.0;
    std::fprintf(stderr, "%s[experiment] %-10.*s seed %llu episode %zu/%zu%s reward %9.2f  mean %9.2f  | %zu/%zu  ETA %s%s",
                 tty ? "\r" : "", static_cast<int>(e.policy.size()), e.policy.data(),
                 static_cast<unsigned long long>(e.seed), e.episode + 1, e.episodes, e.evaluation ? " (eval)" : "",
                 e.reward, e.running_mean, e.done, e.total, fmt_duration(eta).c_str(), tty ? "   " : "\n");
    if (tty && e.done == e.total) std::fprintf(stderr, "\n");
  };
}

}  // namespace

std::vector<std::string> default_worlds() {
  const std::string dir = simrun::find_sim_dir();
  if (dir.empty()) return {};
  std::vector<std::string> out;
  for (const char* n : {"default", "critical_door", "local_minimum", "person_crossing"}) {
    out.push_back(dir + "/scenarios/" + n + ".yaml");
  }
  return out;
}

int finish_outputs(const ExperimentConfig& cfg, const std::vector<ShardFile>& shards, bool write_shard_file) {
  std::error_code ec;
  fs::create_directories(cfg.out_dir, ec);
  if (ec) {
    std::fprintf(stderr, "marca experiment: cannot create %s: %s\n", cfg.out_dir.c_str(), ec.message().c_str());
    return 1;
  }
  std::string err;
  if (write_shard_file) {
    const std::string path = cfg.out_dir + "/" + shard_file_name(cfg.shard);
    if (!write_json(path, shard_to_json(shards.front()), err)) {
      std::fprintf(stderr, "marca experiment: %s\n", err.c_str());
      return 1;
    }
    if (!cfg.quiet) std::fprintf(stderr, "marca experiment: wrote %s\n", path.c_str());
    if (cfg.shard.count > 1) {
      std::printf("shard %zu/%zu done (%zu runs); combine all shards with: marca experiment merge DIR... --out DIR\n",
                  cfg.shard.index, cfg.shard.count, shards.front().runs.size());
      return 0;
    }
  }
  nlohmann::json results;
  if (!build_results(shards, results, err)) {
    std::fprintf(stderr, "marca experiment: %s\n", err.c_str());
    return 2;
  }
  results["version"] = std::string(marca::version::text());
  if (!write_json(cfg.out_dir + "/results.json", results, err)) {
    std::fprintf(stderr, "marca experiment: %s\n", err.c_str());
    return 1;
  }
  print_report(results, stdout);
  if (cfg.plot) {
    const std::string tool = simrun::find_toolchain_dir();
    if (tool.empty()) {
      std::fprintf(stderr, "marca experiment: no plots: the toolchain/ folder (gnuplot scripts) is not found\n");
    } else if (!write_plots(results, cfg.out_dir, tool, err)) {
      std::fprintf(stderr, "marca experiment: no plots: %s\n", err.c_str());
    }
  }
  std::printf("results: %s/results.json\n", cfg.out_dir.c_str());
  if (cfg.require_pass && !goal_passed(results)) return 1;
  return 0;
}

int run_experiment(ExperimentConfig cfg, EpisodeRunner& runner, const PolicyFactory& factory) {
  if (auto e = validate(cfg)) {
    std::fprintf(stderr, "marca experiment: %s\n", e->c_str());
    return 2;
  }
  ShardFile shard;
  std::string err;
  if (!run_shard(cfg, runner, factory, make_progress(cfg.quiet), shard, err)) {
    std::fprintf(stderr, "marca experiment: %s\n", err.c_str());
    return 1;
  }
  if (!cfg.quiet) {
    std::fprintf(stderr, "marca experiment: %zu runs in %.1f s wall\n", shard.runs.size(), shard.wall_time_s);
  }
  return finish_outputs(cfg, {shard}, true);
}

int run_experiment(ExperimentConfig cfg) {
  if (cfg.worlds.empty()) cfg.worlds = default_worlds();
  if (cfg.worlds.empty()) {
    std::fprintf(stderr, "marca experiment: cannot find the repository's sim/ folder; pass --world SCENARIO.yaml\n");
    return 2;
  }
  VariantGenerator gen;
  std::string err;
  if (!gen.load(cfg.worlds, err)) {
    std::fprintf(stderr, "marca experiment: %s\n", err.c_str());
    return 2;
  }
  SimEpisodeRunner runner(gen, cfg.max_episode_s);
  if (!cfg.traces.empty()) runner.set_traces(cfg.traces, cfg.out_dir + "/trace");
  PolicyFactory factory;
  if (!policy_factory_for(cfg, factory, err)) {
    std::fprintf(stderr, "marca experiment: %s\n", err.c_str());
    return 2;
  }
  return run_experiment(std::move(cfg), runner, factory);
}

int run_merge(const std::vector<std::string>& dirs, const ExperimentConfig& out_cfg) {
  std::vector<ShardFile> shards;
  std::string err;
  if (!load_shards(dirs, shards, err)) {
    std::fprintf(stderr, "marca experiment merge: %s\n", err.c_str());
    return 2;
  }
  ExperimentConfig cfg = shards.front().cfg;
  cfg.out_dir = out_cfg.out_dir;
  cfg.plot = out_cfg.plot;
  cfg.require_pass = out_cfg.require_pass;
  cfg.quiet = out_cfg.quiet;
  cfg.shard = Shard{0, 1};
  return finish_outputs(cfg, shards, false);
}

}  // namespace marca::experiment
