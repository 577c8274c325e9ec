// Shard files, results.json and the goal checks (experiment.hpp). results.json
// is a function of the shard files only: runs are put in (policy, seed) order
// before anything is summed, so the merge of shards equals an unsharded run.
#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <type_traits>

#include "marca/agents/learning/nav.hpp"
#include "marca/experiment/experiment.hpp"
#include "marca/experiment/stats.hpp"

namespace marca::experiment {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// The inverse of nav_state_index: the learners' own state space decodes.
NavState decode_state(std::size_t k) {
  const agents::cas::SelectorState st = agents::learning::kNavStateSpace.decode(k);
  NavState n{};
  for (std::size_t f = 0; f < n.size(); ++f) n[f] = st.features[f];
  return n;
}

// The paper's Fig 6 numbers (section 5).
constexpr double kPaperLearnedMean = 3167.0;
constexpr double kPaperLearnedSd = 29.4;
constexpr double kPaperIntuitiveMean = 2812.0;
constexpr double kPaperIntuitiveSd = 37.9;
constexpr std::size_t kMinSeeds = 30;

double paper_margin_pct() { return (kPaperLearnedMean - kPaperIntuitiveMean) / kPaperIntuitiveMean * 100.0; }

json stats_json(const Stats& s) {
  return json{{"n", s.n}, {"mean", s.mean}, {"sd", s.sd}, {"ci95", s.ci95}, {"min", s.min}, {"max", s.max}};
}

json config_json(const ExperimentConfig& c) {
  json states = json::array();
  for (const NavState& s : c.fig7_states) states.push_back(format_state_arg(s));
  return json{{"format_version", kFormatVersion},
              {"episodes", c.episodes},
              {"eval_episodes", c.eval_episodes},
              {"seeds", c.seeds},
              {"first_seed", c.first_seed},
              {"policies", c.policies},
              {"worlds", c.worlds},
              {"max_episode_s", c.max_episode_s},
              {"fig7_states", states},
              {"learner_set", c.learner_set},
              {"warm_start", c.warm_start},
              {"learner_reward", std::string(agents::learning::to_string(c.learner_reward))}};
}

template <typename T>
struct is_std_array : std::false_type {};
template <typename U, std::size_t N>
struct is_std_array<std::array<U, N>> : std::true_type {};
template <typename T>
struct is_std_vector : std::false_type {};
template <typename U, typename A>
struct is_std_vector<std::vector<U, A>> : std::true_type {};

// Whether every number in `v` is representable in T (integers: integral and
// in range; containers: element by element). Other types are left to get<T>().
template <typename T>
bool fits(const json& v) {
  if constexpr (std::is_same_v<T, bool>) {
    return true;
  } else if constexpr (std::is_integral_v<T>) {
    if (v.is_number_unsigned()) return v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max());
    if (v.is_number_integer()) {
      const std::int64_t x = v.get<std::int64_t>();
      if constexpr (std::is_unsigned_v<T>) {
        return x >= 0 && static_cast<std::uint64_t>(x) <= static_cast<std::uint64_t>(std::numeric_limits<T>::max());
      } else {
        return x >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
               x <= static_cast<std::int64_t>(std::numeric_limits<T>::max());
      }
    }
    return !v.is_number();  // a float is refused here; a non-number by get<T>()
  } else if constexpr (is_std_array<T>::value || is_std_vector<T>::value) {
    if (!v.is_array()) return true;  // get<T>() reports the wrong type
    for (const json& e : v) {
      if (!fits<typename T::value_type>(e)) return false;
    }
    return true;
  } else {
    return true;
  }
}

template <typename T>
bool get(const json& j, const char* key, T& out, std::string& error, const std::string& where) {
  auto it = j.find(key);
  if (it == j.end()) {
    error = where + ": missing \"" + key + "\"";
    return false;
  }
  // nlohmann converts a float such as 5.1e238 to an integer without a check
  // (undefined behaviour, found by fuzz_experiment_shard): the numbers must
  // fit the field's type before the conversion.
  if (!fits<T>(*it)) {
    error = where + ": \"" + key + "\" holds a number outside its field's type (" + it->dump().substr(0, 60) + ")";
    return false;
  }
  try {
    out = it->get<T>();
  } catch (const json::exception& e) {
    error = where + ": \"" + key + "\" has the wrong type (" + e.what() + ")";
    return false;
  }
  return true;
}

bool config_from_json(const json& j, ExperimentConfig& c, std::string& error, const std::string& where) {
  int version = 0;
  if (!get(j, "format_version", version, error, where)) return false;
  if (version != kFormatVersion) {
    error = where + ": format_version " + std::to_string(version) + ", this marca reads " +
            std::to_string(kFormatVersion) + " (rerun the shard with this build)";
    return false;
  }
  std::vector<std::string> states;
  if (!get(j, "episodes", c.episodes, error, where) || !get(j, "eval_episodes", c.eval_episodes, error, where) ||
      !get(j, "seeds", c.seeds, error, where) || !get(j, "first_seed", c.first_seed, error, where) ||
      !get(j, "policies", c.policies, error, where) || !get(j, "worlds", c.worlds, error, where) ||
      !get(j, "max_episode_s", c.max_episode_s, error, where) || !get(j, "fig7_states", states, error, where)) {
    return false;
  }
  // Optional: shards written before --learner-set ran the defaults.
  c.learner_set.clear();
  if (j.contains("learner_set") && !get(j, "learner_set", c.learner_set, error, where)) return false;
  c.warm_start.clear();
  if (j.contains("warm_start") && !get(j, "warm_start", c.warm_start, error, where)) return false;
  // Optional: shards written before --learner-reward gave the learners the full reward.
  c.learner_reward = agents::learning::NavLearnerReward::kFull;
  if (j.contains("learner_reward")) {
    std::string name;
    if (!get(j, "learner_reward", name, error, where)) return false;
    if (!agents::learning::nav_learner_reward_from_name(name, c.learner_reward)) {
      error = where + ": learner_reward \"" + name + "\": expected full or cost-to-go";
      return false;
    }
  }
  if (states.size() != 2 || !parse_fig7_states(states[0] + "/" + states[1], c.fig7_states, error)) {
    error = where + ": bad fig7_states" + (error.empty() ? "" : " (" + error + ")");
    return false;
  }
  if (auto e = validate(c)) {
    error = where + ": " + *e;
    return false;
  }
  return true;
}

json run_json(const RunRecord& r) {
  json eps = json::array();
  for (const EpisodeRecord& e : r.episodes) {
    eps.push_back(json{{"reward", e.reward},
                       {"collisions", e.collisions},
                       {"arrived", e.arrived},
                       {"human_interventions", e.human_interventions},
                       {"sim_time_s", e.sim_time_s},
                       {"decisions", e.decisions},
                       {"unit_choices", e.unit_choices},
                       {"stop_reason", e.stop_reason},
                       {"variant", e.variant},
                       {"fig7_q", e.fig7_q}});
  }
  json steps = json::array();
  for (const QStep& q : r.q_steps) steps.push_back(json{q.step, q.episode, q.which, q.q[0], q.q[1], q.q[2]});
  return json{{"policy", r.policy},  {"seed", r.seed},       {"learns", r.learns},
              {"episodes", eps},     {"state_visits", r.state_visits},
              {"q_steps", steps},    {"q_steps_dropped", r.q_steps_dropped},
              {"final_q", r.final_q}};
}

bool run_from_json(const json& j, RunRecord& r, std::string& error, const std::string& where) {
  json eps, steps;
  if (!get(j, "policy", r.policy, error, where) || !get(j, "seed", r.seed, error, where) ||
      !get(j, "learns", r.learns, error, where) || !get(j, "episodes", eps, error, where) ||
      !get(j, "state_visits", r.state_visits, error, where) || !get(j, "q_steps", steps, error, where) ||
      !get(j, "q_steps_dropped", r.q_steps_dropped, error, where)) {
    return false;
  }
  // Optional (older shard files have none): the learnt table.
  if (j.contains("final_q") && !get(j, "final_q", r.final_q, error, where)) return false;
  if (!r.final_q.empty() && r.final_q.size() != kNavStates) {
    error = where + ": final_q has " + std::to_string(r.final_q.size()) + " states, expected " +
            std::to_string(kNavStates);
    return false;
  }
  const std::string w = where + " (" + r.policy + ", seed " + std::to_string(r.seed) + ")";
  for (const json& e : eps) {
    EpisodeRecord er;
    if (!get(e, "reward", er.reward, error, w) || !get(e, "collisions", er.collisions, error, w) ||
        !get(e, "arrived", er.arrived, error, w) || !get(e, "human_interventions", er.human_interventions, error, w) ||
        !get(e, "sim_time_s", er.sim_time_s, error, w) || !get(e, "decisions", er.decisions, error, w) ||
        !get(e, "unit_choices", er.unit_choices, error, w) || !get(e, "stop_reason", er.stop_reason, error, w) ||
        !get(e, "variant", er.variant, error, w) || !get(e, "fig7_q", er.fig7_q, error, w)) {
      return false;
    }
    r.episodes.push_back(std::move(er));
  }
  for (const json& s : steps) {
    if (!s.is_array() || s.size() != 6) {
      error = w + ": a q_steps entry is not [step, episode, which, qH, qD, qR]";
      return false;
    }
    QStep q;
    try {
      q.step = s[0].get<std::uint64_t>();
      q.episode = s[1].get<std::uint32_t>();
      q.which = s[2].get<std::uint8_t>();
      for (std::size_t a = 0; a < 3; ++a) q.q[a] = s[3 + a].get<double>();
    } catch (const json::exception& e) {
      error = w + ": bad q_steps entry (" + e.what() + ")";
      return false;
    }
    r.q_steps.push_back(q);
  }
  return true;
}

std::size_t argmax3(const std::array<double, 3>& q) {
  std::size_t b = 0;
  for (std::size_t a = 1; a < 3; ++a) {
    if (q[a] > q[b]) b = a;
  }
  return b;
}

// The block of one policy in results.json.
json policy_block(const ExperimentConfig& cfg, const std::vector<const RunRecord*>& runs) {
  const bool eval = cfg.eval_episodes > 0;
  const std::size_t first = eval ? cfg.episodes : 0;
  const std::size_t last = eval ? cfg.episodes + cfg.eval_episodes : cfg.episodes;
  const std::size_t per_run = cfg.episodes + cfg.eval_episodes;
  std::vector<double> rewards, seed_means, times;
  std::uint64_t collisions_all = 0, collisions_measured = 0, arrivals = 0, interventions = 0, decisions = 0;
  std::array<std::uint64_t, 3> units{};
  std::map<std::string, std::uint64_t> stops;
  std::array<std::uint64_t, kNavStates> visits{};
  json series = json::array();
  for (const RunRecord* r : runs) {
    std::vector<double> mine;
    json s{{"seed", r->seed}};
    json rw = json::array(), col = json::array(), arr = json::array(), hi = json::array(), st = json::array(),
         dec = json::array(), uc = json::array();
    for (std::size_t e = 0; e < r->episodes.size(); ++e) {
      const EpisodeRecord& x = r->episodes[e];
      collisions_all += x.collisions;
      rw.push_back(x.reward);
      col.push_back(x.collisions);
      arr.push_back(x.arrived);
      hi.push_back(x.human_interventions);
      st.push_back(x.sim_time_s);
      dec.push_back(x.decisions);
      uc.push_back(x.unit_choices);
      if (e < first || e >= last) continue;
      rewards.push_back(x.reward);
      mine.push_back(x.reward);
      times.push_back(x.sim_time_s);
      collisions_measured += x.collisions;
      arrivals += x.arrived ? 1U : 0U;
      interventions += x.human_interventions;
      decisions += x.decisions;
      for (std::size_t k = 0; k < 3; ++k) units[k] += x.unit_choices[k];
      ++stops[x.stop_reason];
    }
    for (std::size_t k = 0; k < kNavStates; ++k) visits[k] += r->state_visits[k];
    seed_means.push_back(summarize(mine).mean);
    s["reward"] = rw;
    s["collisions"] = col;
    s["arrived"] = arr;
    s["human_interventions"] = hi;
    s["sim_time_s"] = st;
    s["decisions"] = dec;
    s["unit_choices"] = uc;
    series.push_back(std::move(s));
  }
  const Stats rs = summarize(rewards);
  const Stats sm = summarize(seed_means);
  json b;
  b["policy"] = runs.empty() ? "" : runs.front()->policy;
  b["learns"] = !runs.empty() && runs.front()->learns;
  b["measured_on"] = eval ? "evaluation episodes (greedy, no learning)" : "training episodes";
  b["mean_reward"] = rs.mean;
  b["sd_reward"] = rs.sd;
  b["ci95_reward"] = rs.ci95;
  b["sd_seed_means"] = sm.sd;
  b["ci95_seed_means"] = sm.ci95;
  b["episodes"] = rs.n;
  b["episodes_per_seed"] = json{{"training", cfg.episodes}, {"evaluation", cfg.eval_episodes}};
  b["seeds"] = runs.size();
  json seed_list = json::array();
  for (const RunRecord* r : runs) seed_list.push_back(r->seed);
  b["seed_list"] = seed_list;
  b["collisions"] = collisions_all;
  b["collisions_measured"] = collisions_measured;
  b["arrivals"] = arrivals;
  b["arrival_rate"] = rs.n ? static_cast<double>(arrivals) / static_cast<double>(rs.n) : 0.0;
  b["human_interventions"] = interventions;
  b["mean_time_s"] = summarize(times).mean;
  b["mean_decisions"] = rs.n ? static_cast<double>(decisions) / static_cast<double>(rs.n) : 0.0;
  const double total_units = static_cast<double>(units[0] + units[1] + units[2]);
  json share;
  for (std::size_t k = 0; k < 3; ++k) {
    share[std::string(kNavUnits[k])] = total_units > 0 ? static_cast<double>(units[k]) / total_units : 0.0;
  }
  b["unit_share"] = share;
  b["stop_reasons"] = stops;
  b["state_visits"] = visits;
  // The learnt policy: for every state decided in, the mean Q across seeds of
  // each action and the greedy action of that mean (learners only).
  if (!runs.empty() && runs.front()->learns) {
    json pol = json::array();
    for (std::size_t k = 0; k < kNavStates; ++k) {
      if (visits[k] == 0) continue;
      std::array<double, 3> mean{};
      std::size_t n = 0;
      for (const RunRecord* r : runs) {
        if (r->final_q.size() != kNavStates) continue;
        for (std::size_t a = 0; a < 3; ++a) mean[a] += r->final_q[k][a];
        ++n;
      }
      if (n == 0) continue;
      std::size_t best = 0;
      for (std::size_t a = 0; a < 3; ++a) {
        mean[a] /= static_cast<double>(n);
        if (mean[a] > mean[best]) best = a;
      }
      pol.push_back(json{{"state", format_state(decode_state(k))},
                         {"visits", visits[k]},
                         {"q", mean},
                         {"best", kNavUnits[best]}});
    }
    b["policy_table"] = pol;
  }
  // Learning curve across seeds, episode by episode (training then evaluation).
  json cm = json::array(), csd = json::array(), cci = json::array();
  for (std::size_t e = 0; e < per_run; ++e) {
    std::vector<double> v;
    for (const RunRecord* r : runs) {
      if (e < r->episodes.size()) v.push_back(r->episodes[e].reward);
    }
    const Stats s = summarize(v);
    cm.push_back(s.mean);
    csd.push_back(s.sd);
    cci.push_back(s.ci95);
  }
  b["per_episode"] = json{{"mean", cm}, {"sd", csd}, {"ci95", cci}};
  b["series"] = series;
  if (b["learns"].get<bool>()) {
    // Fig 7: the Q of the two states after every episode, mean over seeds.
    json qm = json::array();
    std::array<std::array<double, 3>, 2> final_q{};
    for (std::size_t e = 0; e < per_run; ++e) {
      json per_state = json::array();
      for (std::size_t w = 0; w < 2; ++w) {
        json per_action = json::array();
        for (std::size_t a = 0; a < 3; ++a) {
          std::vector<double> v;
          for (const RunRecord* r : runs) {
            if (e < r->episodes.size()) v.push_back(r->episodes[e].fig7_q[w][a]);
          }
          const double m = summarize(v).mean;
          per_action.push_back(m);
          if (e + 1 == cfg.episodes) final_q[w][a] = m;  // after training
        }
        per_state.push_back(per_action);
      }
      qm.push_back(per_state);
    }
    std::size_t differs = 0;
    for (const RunRecord* r : runs) {
      if (cfg.episodes == 0 || r->episodes.size() < cfg.episodes) continue;
      const auto& q = r->episodes[cfg.episodes - 1].fig7_q;
      if (argmax3(q[0]) != argmax3(q[1])) ++differs;
    }
    json fig7;
    json names = json::array(), args = json::array(), vis = json::array(), best = json::array();
    for (std::size_t w = 0; w < 2; ++w) {
      names.push_back(format_state(cfg.fig7_states[w]));
      args.push_back(format_state_arg(cfg.fig7_states[w]));
      vis.push_back(visits[nav_state_index(cfg.fig7_states[w])]);
      best.push_back(std::string(kNavUnits[argmax3(final_q[w])]));
    }
    fig7["states"] = names;
    fig7["state_args"] = args;
    fig7["actions"] = kNavUnits;
    fig7["visits"] = vis;
    fig7["q_mean"] = qm;
    fig7["final_q_mean"] = final_q;
    fig7["best_action"] = best;
    fig7["seeds_best_differs"] = differs;
    // Decision-step samples of the lowest seed (one learning run, as the paper plots it).
    json steps = json::array();
    if (!runs.empty()) {
      for (const QStep& q : runs.front()->q_steps) steps.push_back(json{q.step, q.episode, q.which, q.q[0], q.q[1], q.q[2]});
      fig7["q_steps_seed"] = runs.front()->seed;
      fig7["q_steps_dropped"] = runs.front()->q_steps_dropped;
    }
    fig7["q_steps"] = steps;
    b["fig7"] = fig7;
  }
  return b;
}

json check(const std::string& name, bool pass, const std::string& detail) {
  return json{{"name", name}, {"pass", pass}, {"detail", detail}};
}

__attribute__((format(printf, 1, 2))) std::string fmt(const char* f, ...) {
  char buf[256];
  va_list ap;
  va_start(ap, f);
  std::vsnprintf(buf, sizeof buf, f, ap);
  va_end(ap);
  return buf;
}

json comparison_block(const ExperimentConfig& cfg, const json& results, const std::string& learned,
                      const std::vector<const RunRecord*>& lr, const std::vector<const RunRecord*>& ir) {
  const json& L = results[policy_key(learned)];
  const json& I = results["intuitive"];
  const double lm = L["mean_reward"], ls = L["sd_reward"], im = I["mean_reward"], is = I["sd_reward"];
  json c;
  c["learned"] = learned;
  c["baseline"] = "intuitive";
  const bool im_ok = std::fabs(im) > 1e-12;
  const bool is_ok = is > 1e-12;
  c["ours"] = json{{"learned_mean", lm},
                   {"learned_sd", ls},
                   {"intuitive_mean", im},
                   {"intuitive_sd", is},
                   {"ratio", im_ok ? json(lm / im) : json(nullptr)},
                   {"diff_pct", im_ok ? json((lm - im) / std::fabs(im) * 100.0) : json(nullptr)},
                   {"sd_ratio", is_ok ? json(ls / is) : json(nullptr)}};
  c["paper"] = json{{"learned_mean", kPaperLearnedMean},
                    {"learned_sd", kPaperLearnedSd},
                    {"intuitive_mean", kPaperIntuitiveMean},
                    {"intuitive_sd", kPaperIntuitiveSd},
                    {"ratio", kPaperLearnedMean / kPaperIntuitiveMean},
                    {"diff_pct", paper_margin_pct()},
                    {"sd_ratio", kPaperLearnedSd / kPaperIntuitiveSd}};
  // Paired by seed: both policies met the same variants, so the per-seed
  // difference of the means removes the variants' own spread.
  std::vector<double> diffs;
  const bool eval = cfg.eval_episodes > 0;
  const std::size_t first = eval ? cfg.episodes : 0;
  const std::size_t last = eval ? cfg.episodes + cfg.eval_episodes : cfg.episodes;
  for (std::size_t k = 0; k < lr.size() && k < ir.size(); ++k) {
    double d = 0.0;
    for (std::size_t e = first; e < last; ++e) d += lr[k]->episodes[e].reward - ir[k]->episodes[e].reward;
    diffs.push_back(d / static_cast<double>(last - first));
  }
  const Stats ds = summarize(diffs);
  c["paired_seed_diff"] = stats_json(ds);

  json checks = json::array();
  const std::size_t seeds = L["seeds"];
  checks.push_back(check("at least 30 seeds", seeds >= kMinSeeds, std::to_string(seeds) + " seeds"));
  const std::uint64_t lc = L["collisions"], ic = I["collisions"];
  checks.push_back(check("zero collisions (" + learned + ")", lc == 0,
                         std::to_string(lc) + " collisions over all training and evaluation episodes"));
  checks.push_back(check("zero collisions (intuitive)", ic == 0,
                         std::to_string(ic) + " collisions over all episodes"));
  if (!im_ok) {
    checks.push_back(check("mean reward beats the rule by >= the paper's margin", false,
                           "the intuitive rule's mean reward is 0: nothing fills total_reward"));
  } else {
    const double d = (lm - im) / std::fabs(im) * 100.0;
    checks.push_back(check("mean reward beats the rule by >= the paper's margin", d >= paper_margin_pct(),
                           fmt("%+.1f%% (%.1f vs %.1f); paper %+.1f%%", d, lm, im, paper_margin_pct())));
  }
  checks.push_back(check("smaller spread than the rule", ls < is,
                         fmt("sd %.1f vs %.1f (ratio %.2f); paper 29.4 vs 37.9 (0.78)", ls, is, is_ok ? ls / is : 0.0)));
  if (L.contains("fig7")) {
    const json& f = L["fig7"];
    const std::uint64_t v0 = f["visits"][0], v1 = f["visits"][1];
    const std::string b0 = f["best_action"][0], b1 = f["best_action"][1];
    const std::size_t differs = f["seeds_best_differs"];
    const bool visited = v0 > 0 && v1 > 0;
    checks.push_back(check("Fig 7 states converge to different best actions", visited && b0 != b1,
                           std::string(f["states"][0]) + " -> " + b0 + " (" + std::to_string(v0) + " decisions), " +
                               std::string(f["states"][1]) + " -> " + b1 + " (" + std::to_string(v1) +
                               " decisions); differs in " + std::to_string(differs) + " of " +
                               std::to_string(seeds) + " seeds"));
  }
  c["checks"] = checks;
  return c;
}

}  // namespace

std::string shard_file_name(Shard s) {
  return "shard-" + std::to_string(s.index) + "-of-" + std::to_string(s.count) + ".json";
}

json shard_to_json(const ShardFile& s) {
  json runs = json::array();
  for (const RunRecord& r : s.runs) runs.push_back(run_json(r));
  return json{{"kind", "marca-experiment-shard"},
              {"config", config_json(s.cfg)},
              {"shard", json{{"index", s.cfg.shard.index}, {"count", s.cfg.shard.count}}},
              {"wall_time_s", s.wall_time_s},
              {"runs", runs}};
}

bool shard_from_json(const json& j, ShardFile& out, std::string& error) {
  out = ShardFile{};
  const std::string where = "shard file";
  std::string kind;
  if (!j.is_object() || !get(j, "kind", kind, error, where) || kind != "marca-experiment-shard") {
    if (error.empty()) error = where + ": not a marca experiment shard (kind)";
    return false;
  }
  json cfg, shard, runs;
  if (!get(j, "config", cfg, error, where) || !get(j, "shard", shard, error, where) ||
      !get(j, "runs", runs, error, where) || !get(j, "wall_time_s", out.wall_time_s, error, where)) {
    return false;
  }
  if (!get(shard, "index", out.cfg.shard.index, error, where) || !get(shard, "count", out.cfg.shard.count, error, where)) {
    return false;
  }
  const Shard sh = out.cfg.shard;
  if (!config_from_json(cfg, out.cfg, error, where)) return false;
  out.cfg.shard = sh;
  if (sh.count == 0 || sh.index >= sh.count) {
    error = where + ": shard " + std::to_string(sh.index) + "/" + std::to_string(sh.count) + ": index must be < count";
    return false;
  }
  for (const json& r : runs) {
    RunRecord rr;
    if (!run_from_json(r, rr, error, where)) return false;
    out.runs.push_back(std::move(rr));
  }
  return true;
}

bool load_shards(const std::vector<std::string>& dirs, std::vector<ShardFile>& out, std::string& error) {
  out.clear();
  std::vector<std::string> files;
  for (const std::string& d : dirs) {
    std::error_code ec;
    if (!fs::is_directory(d, ec)) {
      error = d + ": not a folder";
      return false;
    }
    std::vector<std::string> here;
    for (const auto& e : fs::directory_iterator(d, ec)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("shard-", 0) == 0 && e.path().extension() == ".json") here.push_back(e.path().string());
    }
    std::sort(here.begin(), here.end());
    if (here.empty()) {
      error = d + ": no shard-*.json files";
      return false;
    }
    files.insert(files.end(), here.begin(), here.end());
  }
  for (const std::string& f : files) {
    std::ifstream in(f);
    json j;
    try {
      in >> j;
    } catch (const json::exception& e) {
      error = f + ": not valid JSON (" + e.what() + ")";
      return false;
    }
    ShardFile s;
    if (!shard_from_json(j, s, error)) {
      error = f + ": " + error;
      return false;
    }
    out.push_back(std::move(s));
  }
  return true;
}

bool build_results(const std::vector<ShardFile>& shards, json& results, std::string& error) {
  if (shards.empty()) {
    error = "no shards";
    return false;
  }
  const ExperimentConfig& cfg = shards.front().cfg;
  const json c0 = config_json(cfg);
  for (const ShardFile& s : shards) {
    if (config_json(s.cfg) != c0) {
      error = "shard " + std::to_string(s.cfg.shard.index) + "/" + std::to_string(s.cfg.shard.count) +
              " was run with another configuration (" + config_json(s.cfg).dump() + " vs " + c0.dump() + ")";
      return false;
    }
  }
  // Every (policy, seed) exactly once, complete.
  std::map<std::pair<std::string, std::uint64_t>, const RunRecord*> by;
  for (const ShardFile& s : shards) {
    for (const RunRecord& r : s.runs) {
      auto key = std::make_pair(r.policy, r.seed);
      if (by.count(key)) {
        error = "seed " + std::to_string(r.seed) + " of " + r.policy + " appears in more than one shard";
        return false;
      }
      if (r.episodes.size() != cfg.episodes + cfg.eval_episodes) {
        error = "seed " + std::to_string(r.seed) + " of " + r.policy + " has " + std::to_string(r.episodes.size()) +
                " episodes, expected " + std::to_string(cfg.episodes + cfg.eval_episodes);
        return false;
      }
      by[key] = &r;
    }
  }
  const std::vector<std::uint64_t> seeds = shard_seeds(cfg.first_seed, cfg.seeds, Shard{0, 1});
  std::vector<std::string> missing;
  for (const std::string& p : cfg.policies) {
    for (std::uint64_t s : seeds) {
      if (!by.count({p, s})) missing.push_back(p + " seed " + std::to_string(s));
    }
  }
  if (!missing.empty()) {
    error = std::to_string(missing.size()) + " runs missing (first: " + missing.front() +
            "): merge every shard of the experiment";
    return false;
  }
  if (by.size() != cfg.policies.size() * seeds.size()) {
    error = "runs of seeds or policies outside the experiment's configuration";
    return false;
  }
  // The same variant sequence for every policy (the point of the comparison).
  for (std::uint64_t s : seeds) {
    const RunRecord* ref = by[{cfg.policies.front(), s}];
    for (const std::string& p : cfg.policies) {
      const RunRecord* r = by[{p, s}];
      for (std::size_t e = 0; e < r->episodes.size(); ++e) {
        if (r->episodes[e].variant != ref->episodes[e].variant) {
          error = "seed " + std::to_string(s) + " episode " + std::to_string(e) + ": " + p + " ran \"" +
                  r->episodes[e].variant + "\" but " + cfg.policies.front() + " ran \"" + ref->episodes[e].variant + "\"";
          return false;
        }
      }
    }
  }
  results = json::object();
  results["config"] = config_json(cfg);
  std::map<std::string, std::vector<const RunRecord*>> runs;
  for (const std::string& p : cfg.policies) {
    for (std::uint64_t s : seeds) runs[p].push_back(by[{p, s}]);
    results[policy_key(p)] = policy_block(cfg, runs[p]);
  }
  json variants = json::object();
  for (std::uint64_t s : seeds) {
    json v = json::array();
    for (const EpisodeRecord& e : by[{cfg.policies.front(), s}]->episodes) v.push_back(e.variant);
    variants[std::to_string(s)] = v;
  }
  results["variants"] = variants;
  std::string learned;
  for (const std::string& p : cfg.policies) {
    if (p != "intuitive") {
      learned = p;
      break;
    }
  }
  const bool have_rule = std::find(cfg.policies.begin(), cfg.policies.end(), "intuitive") != cfg.policies.end();
  if (!learned.empty() && have_rule) {
    results["comparison"] = comparison_block(cfg, results, learned, runs[learned], runs["intuitive"]);
    json others = json::object();
    const double im = results["intuitive"]["mean_reward"], is = results["intuitive"]["sd_reward"];
    for (const std::string& p : cfg.policies) {
      if (p == "intuitive") continue;
      const json& b = results[policy_key(p)];
      const double m = b["mean_reward"], sd = b["sd_reward"];
      others[p] = json{{"mean_reward", m},
                       {"sd_reward", sd},
                       {"diff_pct", std::fabs(im) > 1e-12 ? json((m - im) / std::fabs(im) * 100.0) : json(nullptr)},
                       {"sd_ratio", is > 1e-12 ? json(sd / is) : json(nullptr)}};
    }
    results["comparison"]["policies_vs_intuitive"] = others;
  }
  return true;
}

bool goal_passed(const json& results) {
  if (!results.contains("comparison")) return false;
  for (const json& c : results["comparison"]["checks"]) {
    if (!c["pass"].get<bool>()) return false;
  }
  return true;
}

void print_report(const json& results, std::FILE* out) {
  const json& cfg = results["config"];
  std::fprintf(out, "experiment: %zu seeds x %zu training + %zu evaluation episodes\n",
               cfg["seeds"].get<std::size_t>(), cfg["episodes"].get<std::size_t>(),
               cfg["eval_episodes"].get<std::size_t>());
  for (const std::string& p : cfg["policies"].get<std::vector<std::string>>()) {
    const json& b = results[policy_key(p)];
    std::fprintf(out,
                 "  %-11s reward %9.2f +- %7.2f (sd; 95%% CI +-%.2f)  arrivals %llu/%zu  collisions %llu  "
                 "human interventions %llu  mean time %.1f s\n",
                 p.c_str(), b["mean_reward"].get<double>(), b["sd_reward"].get<double>(),
                 b["ci95_reward"].get<double>(), b["arrivals"].get<unsigned long long>(),
                 b["episodes"].get<std::size_t>(), b["collisions"].get<unsigned long long>(),
                 b["human_interventions"].get<unsigned long long>(), b["mean_time_s"].get<double>());
  }
  if (!results.contains("comparison")) {
    std::fprintf(out, "  (no comparison: it needs the intuitive rule and a learner)\n");
    return;
  }
  const json& c = results["comparison"];
  const json& ours = c["ours"];
  const json& paper = c["paper"];
  if (!ours["diff_pct"].is_null()) {
    std::fprintf(out, "  %s vs intuitive: %+.1f%% mean (paper %+.1f%%), sd ratio %s (paper %.2f)\n",
                 c["learned"].get<std::string>().c_str(), ours["diff_pct"].get<double>(),
                 paper["diff_pct"].get<double>(),
                 ours["sd_ratio"].is_null() ? "n/a" : fmt("%.2f", ours["sd_ratio"].get<double>()).c_str(),
                 paper["sd_ratio"].get<double>());
  }
  const json& d = c["paired_seed_diff"];
  std::fprintf(out, "  INFO paired per-seed difference %.2f +- %.2f (95%% CI)\n", d["mean"].get<double>(),
               d["ci95"].get<double>());
  for (const json& k : c["checks"]) {
    std::fprintf(out, "%s %s: %s\n", k["pass"].get<bool>() ? "PASS" : "FAIL", k["name"].get<std::string>().c_str(),
                 k["detail"].get<std::string>().c_str());
  }
  std::fprintf(out, "GOAL %s\n", goal_passed(results) ? "PASS" : "FAIL");
}

}  // namespace marca::experiment
