// The experiment's configuration and command line (config.hpp).
#include "marca/experiment/config.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "marca/agents/learning/nav.hpp"
#include "marca/experiment/policy.hpp"

namespace marca::experiment {

namespace {

// A whole non-negative number that fits T, and nothing else (no sign, no spaces).
template <class T>
bool parse_uint(std::string_view text, T& out) {
  if (text.empty()) return false;
  const char* b = text.data();
  const char* e = b + text.size();
  auto [p, ec] = std::from_chars(b, e, out);
  return ec == std::errc{} && p == e;
}

std::string trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return std::string(s);
}

const char* level_name(std::uint8_t v) {
  switch (v) {
    case 0: return "low";
    case 1: return "medium";
    case 2: return "high";
    default: return "?";
  }
}

bool parse_one_state(std::string_view text, NavState& out, std::string& error) {
  static constexpr std::array<std::uint8_t, 5> kCard{2, 2, 2, 3, 3};
  static constexpr std::array<const char*, 5> kName{"O", "LM", "CO", "RE", "HE"};
  std::size_t k = 0;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= text.size(); ++i) {
    if (i < text.size() && text[i] != ',') continue;
    if (k == 5) {
      error = "\"" + std::string(text) + "\": more than five factors (O,LM,CO,RE,HE)";
      return false;
    }
    std::size_t v = 0;
    if (!parse_uint(trim(text.substr(start, i - start)), v) || v >= kCard[k]) {
      error = "\"" + std::string(text) + "\": factor " + kName[k] + " must be 0.." + std::to_string(kCard[k] - 1U) +
              " (O, LM, CO: 0 no, 1 yes; RE, HE: 0 low, 1 medium, 2 high)";
      return false;
    }
    out[k++] = static_cast<std::uint8_t>(v);
    start = i + 1;
  }
  if (k != 5) {
    error = "\"" + std::string(text) + "\": expected five factors O,LM,CO,RE,HE";
    return false;
  }
  return true;
}

}  // namespace

bool known_policy(std::string_view name) noexcept {
  return std::find(kPolicyNames.begin(), kPolicyNames.end(), name) != kPolicyNames.end();
}

std::string known_policies_text() {
  std::string out;
  for (const std::string_view n : kPolicyNames) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

std::string policy_key(std::string_view name) {
  std::string k(name);
  std::replace(k.begin(), k.end(), '-', '_');
  return k;
}

bool parse_shard(std::string_view text, Shard& out, std::string& error) {
  const std::size_t slash = text.find('/');
  if (slash == std::string_view::npos) {
    error = "--shard " + std::string(text) + ": expected I/M (shard index I of M shards, 0 <= I < M)";
    return false;
  }
  std::size_t i = 0;
  std::size_t m = 0;
  if (!parse_uint(text.substr(0, slash), i) || !parse_uint(text.substr(slash + 1), m)) {
    error = "--shard " + std::string(text) + ": I and M must be non-negative integers (I/M)";
    return false;
  }
  if (m == 0) {
    error = "--shard " + std::string(text) + ": count must be >= 1";
    return false;
  }
  if (i >= m) {
    error = "--shard " + std::string(text) + ": index must be < count";
    return false;
  }
  out = {i, m};
  return true;
}

std::vector<std::uint64_t> shard_seeds(std::uint64_t first_seed, std::size_t seeds, Shard shard) {
  std::vector<std::uint64_t> out;
  if (shard.count == 0) return out;
  for (std::size_t p = shard.index; p < seeds; p += shard.count) out.push_back(first_seed + p);
  return out;
}

std::string format_state(const NavState& s) {
  return "O=" + std::to_string(s[0]) + " LM=" + std::to_string(s[1]) + " CO=" + std::to_string(s[2]) +
         " RE=" + level_name(s[3]) + " HE=" + level_name(s[4]);
}

std::string format_state_arg(const NavState& s) {
  std::string out;
  for (std::size_t k = 0; k < s.size(); ++k) out += (k ? "," : "") + std::to_string(s[k]);
  return out;
}

bool parse_fig7_states(std::string_view text, std::array<NavState, 2>& out, std::string& error) {
  const std::size_t slash = text.find('/');
  if (slash == std::string_view::npos || text.find('/', slash + 1) != std::string_view::npos) {
    error = "--fig7-states " + std::string(text) + ": expected two states O,LM,CO,RE,HE/O,LM,CO,RE,HE";
    return false;
  }
  std::array<NavState, 2> st{};
  if (!parse_one_state(text.substr(0, slash), st[0], error) || !parse_one_state(text.substr(slash + 1), st[1], error)) {
    error = "--fig7-states " + error;
    return false;
  }
  if (st[0] == st[1]) {
    error = "--fig7-states " + std::string(text) + ": the two states must differ";
    return false;
  }
  out = st;
  return true;
}

std::size_t nav_state_index(const NavState& s) noexcept {
  agents::cas::SelectorState st;
  st.count = 5;
  for (std::size_t k = 0; k < 5; ++k) st.features[k] = s[k];
  return agents::learning::kNavStateSpace.index(st).index;
}

std::optional<std::string> validate(const ExperimentConfig& c) {
  if (c.episodes == 0 || c.episodes > 1'000'000) return "--episodes must be in 1..1000000";
  if (c.seeds == 0 || c.seeds > 100'000) return "--seeds must be in 1..100000";
  if (c.eval_episodes > 1'000'000) return "--eval-episodes must be in 0..1000000";
  if (c.jobs == 0 || c.jobs > 256) return "--jobs must be in 1..256";
  if (c.shard.count == 0 || c.shard.index >= c.shard.count) return "--shard: index must be < count";
  if (c.shard.count > c.seeds) {
    return "--shard " + std::to_string(c.shard.index) + "/" + std::to_string(c.shard.count) +
           ": more shards than seeds (" + std::to_string(c.seeds) + "): some shards would run nothing";
  }
  if (!(c.max_episode_s >= 5.0) || c.max_episode_s > 3600.0 || !std::isfinite(c.max_episode_s)) {
    return "--max-episode-s must be in 5..3600";
  }
  {
    agents::learning::LearnerConfig lc;
    std::string err;
    if (!learner_config_with(c.learner_set, lc, err)) return err;
  }
  if (c.policies.empty()) return "--policies: at least one policy";
  for (std::size_t i = 0; i < c.policies.size(); ++i) {
    if (!known_policy(c.policies[i])) {
      return "--policies: unknown policy \"" + c.policies[i] + "\" (known: " + known_policies_text() + ")";
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (c.policies[j] == c.policies[i]) return "--policies: \"" + c.policies[i] + "\" is listed twice";
    }
  }
  if (c.first_seed > UINT64_MAX - c.seeds) return "--first-seed: the seeds would wrap around";
  if (c.out_dir.empty()) return "--out must not be empty";
  for (const TraceSpec& t : c.traces) {
    const std::string what = "--trace " + t.policy + ":" + std::to_string(t.seed) + ":" + std::to_string(t.episode + 1U);
    bool listed = false;
    for (const std::string& p : c.policies) listed = listed || p == t.policy;
    if (!listed) return what + ": the policy is not in --policies";
    if (t.seed < c.first_seed || t.seed - c.first_seed >= c.seeds) {
      return what + ": seed " + std::to_string(t.seed) + " is not run (seeds " + std::to_string(c.first_seed) + ".." +
             std::to_string(c.first_seed + c.seeds - 1U) + ")";
    }
    if (t.episode >= c.episodes + c.eval_episodes) {
      return what + ": a run has " + std::to_string(c.episodes + c.eval_episodes) + " episodes";
    }
  }
  return std::nullopt;
}

bool parse_trace(std::string_view text, TraceSpec& out, std::string& error) {
  const std::string t(text);
  const std::size_t a = t.find(':');
  const std::size_t b = a == std::string::npos ? std::string::npos : t.find(':', a + 1);
  const auto fail = [&](const std::string& why) {
    error = "--trace " + t + ": " + why + " (expected POLICY:SEED:EPISODE, e.g. q-learning:9:15)";
    return false;
  };
  if (b == std::string::npos || t.find(':', b + 1) != std::string::npos) return fail("not three fields");
  TraceSpec s;
  s.policy = trim(std::string_view(t).substr(0, a));
  if (!known_policy(s.policy)) return fail("unknown policy \"" + s.policy + "\"");
  std::uint64_t ep = 0;
  if (!parse_uint(std::string_view(t).substr(a + 1, b - a - 1), s.seed)) return fail("the seed is not a whole number");
  if (!parse_uint(std::string_view(t).substr(b + 1), ep) || ep == 0) {
    return fail("the episode is not a whole number from 1");
  }
  s.episode = static_cast<std::size_t>(ep - 1U);
  out = s;
  return true;
}

CLI::App* add_cli_options(CLI::App& sub, CliArgs& a) {
  ExperimentConfig& c = a.cfg;
  sub.add_option("--episodes", c.episodes, "Training episodes per seed and policy (default 100)");
  sub.add_option("--seeds", c.seeds, "Number of seeds (independent learners), default 30");
  sub.add_option("--first-seed", c.first_seed, "The first seed (default 1; seeds are consecutive)");
  sub.add_option("--world", c.worlds,
                 "Scenario file(s) the episodes' worlds vary from (default: sim/scenarios/default.yaml, "
                 "critical_door.yaml, local_minimum.yaml, person_crossing.yaml)")
      ->expected(1, -1);
  sub.add_option("--out", c.out_dir, "Output folder (default out/experiment)");
  sub.add_option("--shard", a.shard_text, "Run shard I of M (seeds split round-robin), e.g. 0/4");
  sub.add_option("--policies", a.policies_text,
                 "Comma-separated policies: q-learning,intuitive[,sarsa,double-q,ucb,rule-reactive] (default "
                 "q-learning,intuitive)");
  sub.add_option("--eval-episodes", c.eval_episodes,
                 "Greedy, frozen episodes per seed after training; the headline numbers use them (default 10; "
                 "0: the training episodes)");
  sub.add_option("--jobs", c.jobs, "Episodes run in parallel (one thread per seed and policy chain), default 1");
  sub.add_option("--max-episode-s", c.max_episode_s, "Simulated seconds an episode may last (default 150)");
  sub.add_option("--fig7-states", a.fig7_text,
                 "The two Fig 7 states, O,LM,CO,RE,HE/O,LM,CO,RE,HE (default 1,0,0,2,2/1,0,0,0,2)");
  sub.add_option("--trace", a.trace_texts,
                 "Also write the mission report (summary.json, trajectory.csv, decisions.csv, acl.log, "
                 "trajectory.png) of episode POLICY:SEED:EPISODE to OUT/trace/ (repeatable; EPISODE counts "
                 "from 1 as the progress lines do)")
      ->expected(1, -1);
  sub.add_option("--learner-set", c.learner_set,
                 "Change a learner default, KEY=VALUE (repeatable; e.g. spread_pessimism=2; docs/experiment.md "
                 "lists the keys). Recorded in results.json")
      ->expected(1, -1);
  sub.add_option("--warm-start", c.warm_start,
                 "Start every learner from the table saved in DIR/<policy> (e.g. by --save-tables) instead of "
                 "the prior");
  sub.add_option("--learner-reward", a.learner_reward_text,
                 "What the learners are given as reward: cost-to-go (default; every term but progress, the "
                 "unfinished route paid at the episode's end) or full (the reward itself). The measure is the "
                 "full reward either way");
  sub.add_option("--save-tables", c.save_tables,
                 "Save each learner's table after its training episodes to DIR/seed-<S>/<policy>");
  sub.add_flag("--no-plot", a.no_plot, "Do not render the PNGs");
  sub.add_flag("--quiet", c.quiet, "No progress on stderr");
  sub.add_flag("--require-pass", c.require_pass, "Exit 1 when a goal check fails");
  sub.add_option("--merge", a.merge_dirs, "Merge the shard files of these folders into --out (same as 'merge')")
      ->expected(1, -1);
  CLI::App* merge = sub.add_subcommand("merge", "Combine shard-I-of-M.json files into results.json and the plots");
  merge->add_option("dirs", a.merge_dirs, "Folders holding shard-*.json files")->required()->expected(1, -1);
  merge->add_option("--out", c.out_dir, "Output folder")->required();
  merge->add_flag("--no-plot", a.no_plot, "Do not render the PNGs");
  merge->add_flag("--require-pass", c.require_pass, "Exit 1 when a goal check fails");
  return merge;
}

std::optional<std::string> finish_cli(CliArgs& a) {
  ExperimentConfig& c = a.cfg;
  std::string err;
  if (!a.shard_text.empty() && !parse_shard(a.shard_text, c.shard, err)) return err;
  if (!a.policies_text.empty()) {
    c.policies.clear();
    std::size_t start = 0;
    for (std::size_t i = 0; i <= a.policies_text.size(); ++i) {
      if (i < a.policies_text.size() && a.policies_text[i] != ',') continue;
      const std::string name = trim(std::string_view(a.policies_text).substr(start, i - start));
      if (name.empty()) return "--policies " + a.policies_text + ": empty policy name";
      c.policies.push_back(name);
      start = i + 1;
    }
  }
  if (!a.fig7_text.empty() && !parse_fig7_states(a.fig7_text, c.fig7_states, err)) return err;
  if (!a.learner_reward_text.empty() &&
      !agents::learning::nav_learner_reward_from_name(a.learner_reward_text, c.learner_reward)) {
    return "--learner-reward " + a.learner_reward_text + ": expected full or cost-to-go";
  }
  c.traces.clear();
  for (const std::string& t : a.trace_texts) {
    TraceSpec ts;
    if (!parse_trace(t, ts, err)) return err;
    c.traces.push_back(ts);
  }
  c.plot = !a.no_plot;
  if (!a.merge_dirs.empty()) {
    a.merge = true;
    if (c.out_dir.empty()) return "merge: --out must not be empty";
    return std::nullopt;
  }
  return validate(c);
}

}  // namespace marca::experiment
