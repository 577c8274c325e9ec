// Running a shard: the (seed, policy) chains on --jobs threads, each chain a
// fresh policy through its episodes, with a recording wrapper around the
// selector for the state visits and the Fig 7 Q samples (experiment.hpp).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <thread>

#include "marca/experiment/experiment.hpp"

namespace marca::experiment {

namespace {

namespace cas = agents::cas;

NavState nav_state(const cas::SelectorState& s) {
  NavState n{};
  for (std::size_t k = 0; k < n.size(); ++k) n[k] = k < s.count ? s.features[k] : 0;
  return n;
}

bool valid_nav_state(const cas::SelectorState& s) {
  static constexpr std::array<std::uint8_t, 5> kCard{2, 2, 2, 3, 3};
  if (s.count < 5) return false;
  for (std::size_t k = 0; k < 5; ++k) {
    if (s.features[k] >= kCard[k]) return false;
  }
  return true;
}

// Forwards to the policy's selector; counts the states decided in and samples
// the Q of the Fig 7 states whenever a reward updated one of them.
class RecordingSelector final : public cas::SmartSelector {
 public:
  RecordingSelector(Policy& p, RunRecord& rec, const std::array<std::size_t, 2>& fig7)
      : p_(p), rec_(rec), fig7_(fig7) {}
  void set_episode(std::uint32_t e) noexcept { episode_ = e; }

  cas::UnitChoice select(const cas::SelectorState& state, cas::ActionKind action,
                         const std::array<cas::SkillUnit*, cas::kSkillUnits>& units,
                         const std::array<bool, cas::kSkillUnits>& eligible) noexcept override {
    if (valid_nav_state(state)) ++rec_.state_visits[nav_state_index(nav_state(state))];
    return p_.selector().select(state, action, units, eligible);
  }
  void reward(const cas::SelectorState& state, std::uint8_t unit, double r,
              const cas::SelectorState& next) noexcept override {
    p_.selector().reward(state, unit, r, next);
    ++steps_;
    if (!p_.learns() || !valid_nav_state(state)) return;
    const std::size_t idx = nav_state_index(nav_state(state));
    for (std::uint8_t w = 0; w < 2; ++w) {
      if (idx != fig7_[w]) continue;
      if (rec_.q_steps.size() >= kMaxQSteps) {
        ++rec_.q_steps_dropped;
        return;
      }
      QStep q;
      q.step = steps_;
      q.episode = episode_;
      q.which = w;
      for (std::size_t a = 0; a < 3; ++a) q.q[a] = p_.q(idx, a);
      rec_.q_steps.push_back(q);
    }
  }

 private:
  Policy& p_;
  RunRecord& rec_;
  std::array<std::size_t, 2> fig7_;
  std::uint64_t steps_{0};
  std::uint32_t episode_{0};
};

// --save-tables: the learner's table to DIR/seed-S/POLICY (.a / .b).
bool save_table_of(const std::string& root, const RunRecord& rec, Policy& policy, std::string& error) {
  const std::filesystem::path dir = std::filesystem::path(root) / ("seed-" + std::to_string(rec.seed));
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    error = "--save-tables: cannot create " + dir.string() + ": " + ec.message();
    return false;
  }
  return policy.save_table((dir / rec.policy).string(), error);
}

struct Chain {
  std::size_t run;  // index into ShardFile::runs
};

}  // namespace

bool run_shard(const ExperimentConfig& cfg, EpisodeRunner& runner, const PolicyFactory& factory,
               const ProgressFn& progress, ShardFile& out, std::string& error) {
  if (auto e = validate(cfg)) {
    error = *e;
    return false;
  }
  out = ShardFile{};
  out.cfg = cfg;
  const std::vector<std::uint64_t> seeds = shard_seeds(cfg.first_seed, cfg.seeds, cfg.shard);
  // Runs in (seed, policy) order; each chain is independent, so the results
  // do not depend on --jobs or on which thread ran what.
  for (std::uint64_t s : seeds) {
    for (const std::string& p : cfg.policies) {
      RunRecord r;
      r.policy = p;
      r.seed = s;
      out.runs.push_back(std::move(r));
    }
  }
  const std::size_t per_run = cfg.episodes + cfg.eval_episodes;
  const std::size_t total = out.runs.size() * per_run;
  const std::array<std::size_t, 2> fig7{nav_state_index(cfg.fig7_states[0]), nav_state_index(cfg.fig7_states[1])};
  const auto t0 = std::chrono::steady_clock::now();

  std::mutex mu;  // progress, the running means and the first error
  std::string first_error;
  std::atomic<bool> failed{false};
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::vector<std::pair<double, std::size_t>> sums(cfg.policies.size(), {0.0, 0});

  // The first error of any chain is the run's; every chain stops at the next episode.
  const auto fail = [&](const std::string& why) {
    std::lock_guard<std::mutex> lk(mu);
    if (first_error.empty()) first_error = why;
    failed = true;
  };

  auto run_chain = [&](std::size_t ri) {
    RunRecord& rec = out.runs[ri];
    std::string perr;
    std::unique_ptr<Policy> policy = factory(rec.policy, rec.seed, perr);
    if (!policy) {
      fail(perr);
      return;
    }
    rec.learns = policy->learns();
    if (rec.learns && !cfg.warm_start.empty() &&
        !policy->load_table((std::filesystem::path(cfg.warm_start) / rec.policy).string(), perr)) {
      fail(perr);
      return;
    }
    RecordingSelector sel(*policy, rec, fig7);
    const std::size_t pi = static_cast<std::size_t>(
        std::find(cfg.policies.begin(), cfg.policies.end(), rec.policy) - cfg.policies.begin());
    rec.episodes.reserve(per_run);
    for (std::size_t e = 0; e < per_run && !failed.load(); ++e) {
      const bool eval = e >= cfg.episodes;
      policy->set_evaluation(eval);
      sel.set_episode(static_cast<std::uint32_t>(e));
      const EpisodeOutcome o = runner.run(EpisodeSpec{rec.policy, rec.seed, e, eval, cfg.learner_reward}, sel);
      // The cost-to-go form pays the route an episode left at its end; the
      // full reward already paid (or missed) its progress period by period.
      policy->end_episode(cfg.learner_reward == agents::learning::NavLearnerReward::kCostToGo
                              ? agents::learning::nav_unfinished_route_reward(o.remaining_route_m)
                              : 0.0);
      if (!o.ok) {
        fail(o.error.empty() ? "an episode failed without a reason" : o.error);
        return;
      }
      EpisodeRecord er;
      er.reward = o.reward;
      er.collisions = o.collisions;
      er.arrived = o.arrived;
      er.human_interventions = o.human_interventions;
      er.sim_time_s = o.sim_time_s;
      er.decisions = o.decisions;
      er.unit_choices = o.unit_choices;
      er.stop_reason = o.stop_reason;
      er.variant = o.variant;
      if (policy->learns()) {
        for (std::size_t w = 0; w < 2; ++w) {
          for (std::size_t a = 0; a < 3; ++a) er.fig7_q[w][a] = policy->q(fig7[w], a);
        }
      }
      rec.episodes.push_back(std::move(er));
      if (policy->learns() && e + 1 == cfg.episodes) {
        rec.final_q.assign(kNavStates, std::array<double, 3>{});
        for (std::size_t k = 0; k < kNavStates; ++k) {
          for (std::size_t a = 0; a < 3; ++a) rec.final_q[k][a] = policy->q(k, a);
        }
        if (!cfg.save_tables.empty() && !save_table_of(cfg.save_tables, rec, *policy, perr)) {
          fail(perr);
          return;
        }
      }
      ProgressEvent ev;
      {
        std::lock_guard<std::mutex> lk(mu);
        sums[pi].first += o.reward;
        ++sums[pi].second;
        ++done;
        ev.running_mean = sums[pi].first / static_cast<double>(sums[pi].second);
        ev.done = done;
      }
      if (progress) {
        ev.policy = rec.policy;
        ev.seed = rec.seed;
        ev.episode = e;
        ev.episodes = per_run;
        ev.evaluation = eval;
        ev.reward = o.reward;
        ev.total = total;
        ev.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::lock_guard<std::mutex> lk(mu);
        progress(ev);
      }
    }
  };

  auto worker = [&] {
    for (;;) {
      const std::size_t ri = next.fetch_add(1);
      if (ri >= out.runs.size() || failed.load()) return;
      run_chain(ri);
    }
  };
  const std::size_t threads = std::min(cfg.jobs, std::max<std::size_t>(out.runs.size(), 1));
  if (threads <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(threads);
    for (std::size_t t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (std::thread& t : pool) t.join();
  }
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (failed) {
    error = first_error;
    return false;
  }
  return true;
}

}  // namespace marca::experiment
