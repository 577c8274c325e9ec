// SimEpisodeRunner: one episode = one lockstep simulated mission (episode.hpp).
#include "marca/experiment/episode.hpp"

#include <cstdio>
#include <mutex>

#include "marca/simrun/mission.hpp"

namespace marca::experiment {

namespace {
// Missions run one at a time in a process. sim::World gives every world its
// own ODE step threading implementation, which stopped the abort two missions
// used to hit in ReleaseAJob(), but ODE keeps more process-wide state (its
// collision scratch data, its random number generator): with two missions
// stepping at once an experiment's results depended on --jobs (a run with
// --jobs 2 counted 2 collisions that the same run with --jobs 1 does not have).
// Parallelism comes from shards in separate processes (docs/experiment.md).
std::mutex g_ode_mutex;
}  // namespace

EpisodeOutcome SimEpisodeRunner::run(const EpisodeSpec& spec, agents::cas::SmartSelector& selector) {
  EpisodeOutcome out;
  const WorldVariant v = gen_.generate(spec.seed, spec.episode, max_episode_s_);
  out.variant = v.describe();
  if (v.world >= gen_.paths().size()) {
    out.error = "no worlds loaded";
    return out;
  }
  simrun::MissionOptions o;
  o.scenario_path = gen_.paths()[v.world];
  o.seed = v.mission_seed;
  o.duration_s = v.duration_s;
  o.quiet = true;
  o.progress = false;
  o.plot = false;
  o.write_files = false;
  o.nav_selector = &selector;
  o.nav_learner_reward = spec.learner_reward;
  o.tweak = [&v](sim::ScenarioWorld& w) { v.apply(w); };
  for (const TraceSpec& t : traces_) {
    if (t.policy != spec.policy || t.seed != spec.seed || t.episode != spec.episode) continue;
    o.write_files = true;
    o.plot = true;
    o.out_dir = trace_dir_ + "/" + t.policy + "-seed" + std::to_string(t.seed) + "-ep" +
                std::to_string(t.episode + 1U);
    out.trace_dir = o.out_dir;
  }
  simrun::MissionResult r;
  {
    const std::lock_guard<std::mutex> lock(g_ode_mutex);
    r = simrun::run_mission(o);
  }
  if (r.exit_code != 0) {
    out.error = "episode " + std::to_string(spec.episode) + " of seed " + std::to_string(spec.seed) + " (" +
                std::string(spec.policy) + ", " + out.variant + "): " + r.error;
    return out;
  }
  const simrun::MissionSummary& s = r.summary;
  // A runner that ignored the tweak would make every policy's "variants" the
  // base scenario while the records claim otherwise.
  if (s.goal != v.goal) {
    out.error = "episode " + std::to_string(spec.episode) + " of seed " + std::to_string(spec.seed) +
                ": run_mission did not apply the world variant (its goal is \"" + s.goal + "\", the variant's \"" +
                v.goal + "\"): MissionOptions::tweak is not honoured";
    return out;
  }
  out.ok = true;
  out.reward = s.total_reward;
  out.remaining_route_m = s.remaining_route_m;
  out.collisions = s.collisions;
  out.arrived = s.arrived;
  out.human_interventions = s.human_interventions;
  out.sim_time_s = s.sim_time_s;
  out.wall_time_s = s.wall_time_s;
  out.decisions = s.decisions;
  for (const auto& [name, n] : s.unit_choices) {
    for (std::size_t k = 0; k < kNavUnits.size(); ++k) {
      if (name == kNavUnits[k]) out.unit_choices[k] += n;
    }
  }
  out.stop_reason = s.stop_reason;
  if (!out.trace_dir.empty()) {
    std::fprintf(stderr, "[experiment] %.*s seed %llu episode %zu: report in %s/\n", static_cast<int>(spec.policy.size()),
                 spec.policy.data(), static_cast<unsigned long long>(spec.seed), spec.episode + 1U, out.trace_dir.c_str());
  }
  return out;
}

}  // namespace marca::experiment
