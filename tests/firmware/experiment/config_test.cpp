// The experiment's command line and configuration: every bad argument gets a
// message naming it; the shard split covers every seed exactly once.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "marca/agents/learning/nav.hpp"
#include "marca/experiment/config.hpp"
#include "marca/experiment/policy.hpp"

namespace marca::experiment {
namespace {

// Parses `argv` as `marca experiment ...` would; returns the error or "".
std::string parse(std::vector<std::string> argv, CliArgs& a) {
  CLI::App app;
  auto* sub = app.add_subcommand("experiment");
  (void)add_cli_options(*sub, a);
  argv.insert(argv.begin(), "experiment");
  std::vector<std::string> rev(argv.rbegin(), argv.rend());
  try {
    app.parse(rev);
  } catch (const CLI::ParseError& e) {
    return std::string("cli: ") + e.what();
  }
  if (auto e = finish_cli(a)) return *e;
  return "";
}

// A command line that must be refused, and a part of the message it must get.
struct BadArgs {
  std::vector<std::string> argv;
  const char* message;
};
void expect_refused(const std::vector<BadArgs>& cases) {
  for (const BadArgs& c : cases) {
    CliArgs a;
    const std::string e = parse(c.argv, a);
    EXPECT_NE(e.find(c.message), std::string::npos) << testing::PrintToString(c.argv) << " -> \"" << e << "\"";
  }
}

TEST(ExperimentArgs, DefaultsAreValid) {
  CliArgs a;
  EXPECT_EQ(parse({}, a), "");
  EXPECT_EQ(a.cfg.episodes, 100U);
  EXPECT_EQ(a.cfg.seeds, 30U);
  EXPECT_EQ(a.cfg.policies, (std::vector<std::string>{"q-learning", "intuitive"}));
  EXPECT_EQ(a.cfg.shard, (Shard{0, 1}));
  EXPECT_EQ(a.cfg.learner_reward, agents::learning::NavLearnerReward::kCostToGo);
  EXPECT_FALSE(a.merge);
  CliArgs full;
  ASSERT_EQ(parse({"--learner-reward", "full"}, full), "");
  EXPECT_EQ(full.cfg.learner_reward, agents::learning::NavLearnerReward::kFull);
}

TEST(ExperimentArgs, FullCommandLine) {
  CliArgs a;
  ASSERT_EQ(parse({"--episodes", "7", "--seeds", "5", "--shard", "1/3", "--policies", "q-learning, intuitive,sarsa",
                   "--eval-episodes", "2", "--jobs", "2", "--out", "/tmp/x", "--world", "a.yaml", "b.yaml",
                   "--fig7-states", "0,0,1,2,2/0,0,1,0,1", "--no-plot"},
                  a),
            "");
  EXPECT_EQ(a.cfg.episodes, 7U);
  EXPECT_EQ(a.cfg.shard, (Shard{1, 3}));
  EXPECT_EQ(a.cfg.policies, (std::vector<std::string>{"q-learning", "intuitive", "sarsa"}));
  EXPECT_EQ(a.cfg.worlds, (std::vector<std::string>{"a.yaml", "b.yaml"}));
  EXPECT_EQ(a.cfg.fig7_states[1], (NavState{0, 0, 1, 0, 1}));
  EXPECT_FALSE(a.cfg.plot);
}

TEST(ExperimentArgs, ShardErrorsSayWhatIsWrong) {
  struct Case {
    const char* text;
    const char* message;
  };
  for (const Case& c : {Case{"3/2", "--shard 3/2: index must be < count"},
                        Case{"2/2", "--shard 2/2: index must be < count"},
                        Case{"0/0", "--shard 0/0: count must be >= 1"},
                        Case{"1", "expected I/M"},
                        Case{"a/2", "non-negative integers"},
                        Case{"-1/2", "non-negative integers"},
                        Case{"1/2/3", "non-negative integers"}}) {
    CliArgs a;
    const std::string e = parse({"--shard", c.text}, a);
    EXPECT_NE(e.find(c.message), std::string::npos) << c.text << " -> " << e;
  }
}

TEST(ExperimentArgs, RangeAndNameErrors) {
  expect_refused({
      {{"--episodes", "0"}, "--episodes must be in 1..1000000"},
      {{"--seeds", "0"}, "--seeds must be in 1..100000"},
      {{"--jobs", "0"}, "--jobs must be in 1..256"},
      {{"--policies", "q-learning,magic"}, "unknown policy \"magic\""},
      {{"--policies", "q-learning,,intuitive"}, "empty policy name"},
      {{"--policies", "intuitive,intuitive"}, "\"intuitive\" is listed twice"},
      {{"--seeds", "2", "--shard", "0/3"}, "more shards than seeds"},
      {{"--max-episode-s", "1"}, "--max-episode-s must be in 5..3600"},
      {{"--fig7-states", "0,0,1,2,2"}, "expected two states"},
      {{"--fig7-states", "0,0,1,3,2/0,0,1,0,2"}, "factor RE must be 0..2"},
      {{"--fig7-states", "0,0,1,2/0,0,1,0,2"}, "expected five factors"},
      {{"--fig7-states", "0,0,1,2,2/0,0,1,2,2"}, "must differ"},
      {{"--episodes", "abc"}, "cli:"},
      {{"--episodes", "-3"}, "--episodes"},
      {{"--bogus"}, "cli:"},
      {{"--learner-set", "spread_pessimism"}, "--learner-set spread_pessimism: expected KEY=VALUE"},
      {{"--learner-set", "=2"}, "expected KEY=VALUE"},
      {{"--learner-set", "temperature=2"}, "unknown key \"temperature\""},
      {{"--learner-set", "gamma=1.5"}, "gamma must be in [0, 1]"},
      {{"--learner-set", "gamma=0.9x"}, "\"0.9x\" is not a number"},
      {{"--learner-set", "gamma=nan"}, "is not a number"},
      {{"--learner-set", "hold_max_rewards=2.5"}, "hold_max_rewards must be a whole number"},
      {{"--learner-set", "discount_per_decision=2"}, "discount_per_decision must be 0 or 1"},
      {{"--learner-reward", "per-metre"}, "--learner-reward per-metre: expected full or cost-to-go"},
  });
}

// --learner-set changes the learners' Navigational defaults, in order; the
// settings are kept in the configuration (results.json records them).
TEST(ExperimentArgs, LearnerSettingsChangeTheDefaultsInOrder) {
  CliArgs a;
  ASSERT_EQ(parse({"--learner-set", "spread_pessimism=2", "epsilon0=0.1", "--learner-set", "spread_pessimism=0.5",
                   "hold_max_rewards=40", "discount_per_decision=0"},
                  a),
            "");
  ASSERT_EQ(a.cfg.learner_set.size(), 5U);
  agents::learning::LearnerConfig lc;
  std::string err;
  ASSERT_TRUE(learner_config_with(a.cfg.learner_set, lc, err)) << err;
  const agents::learning::LearnerConfig d = agents::learning::nav_learner_config();
  EXPECT_DOUBLE_EQ(lc.spread_pessimism, 0.5);  // the last one wins
  EXPECT_DOUBLE_EQ(lc.epsilon0, 0.1);
  EXPECT_EQ(lc.hold_max_rewards, 40U);
  EXPECT_FALSE(lc.discount_per_decision);
  EXPECT_DOUBLE_EQ(lc.gamma, d.gamma);  // untouched keys keep the defaults
  EXPECT_DOUBLE_EQ(lc.spread_prior_sd, d.spread_prior_sd);
  // A refused setting leaves the config as it was.
  agents::learning::LearnerConfig before = lc;
  EXPECT_FALSE(apply_learner_setting(lc, "omega=0.2", err));
  EXPECT_DOUBLE_EQ(lc.omega, before.omega);
}

// --trace POLICY:SEED:EPISODE picks episodes whose mission report is written;
// EPISODE counts from 1 on the command line, from 0 inside.
TEST(ExperimentArgs, TraceNamesEpisodesAndRejectsWhatIsNotRun) {
  CliArgs a;
  ASSERT_EQ(parse({"--seeds", "5", "--first-seed", "3", "--episodes", "10", "--eval-episodes", "2", "--trace",
                   "q-learning:4:12", "intuitive:7:1"},
                  a),
            "");
  ASSERT_EQ(a.cfg.traces.size(), 2U);
  EXPECT_EQ(a.cfg.traces[0], (TraceSpec{"q-learning", 4, 11}));
  EXPECT_EQ(a.cfg.traces[1], (TraceSpec{"intuitive", 7, 0}));
  expect_refused({
      {{"--trace", "q-learning:1"}, "not three fields"},
      {{"--trace", "q-learning:1:2:3"}, "not three fields"},
      {{"--trace", "magic:1:2"}, "unknown policy \"magic\""},
      {{"--trace", "q-learning:x:2"}, "the seed is not a whole number"},
      {{"--trace", "q-learning:1:0"}, "the episode is not a whole number from 1"},
      {{"--trace", "q-learning:1:-2"}, "the episode is not a whole number from 1"},
      {{"--trace", "sarsa:1:2"}, "the policy is not in --policies"},
      {{"--seeds", "2", "--trace", "q-learning:3:2"}, "seed 3 is not run (seeds 1..2)"},
      {{"--episodes", "5", "--eval-episodes", "1", "--trace", "q-learning:1:7"}, "a run has 6 episodes"},
  });
}

TEST(ExperimentArgs, MergeSubcommandAndFlag) {
  {
    CliArgs a;
    ASSERT_EQ(parse({"merge", "d1", "d2", "--out", "o"}, a), "");
    EXPECT_TRUE(a.merge);
    EXPECT_EQ(a.merge_dirs, (std::vector<std::string>{"d1", "d2"}));
    EXPECT_EQ(a.cfg.out_dir, "o");
  }
  {
    CliArgs a;
    ASSERT_EQ(parse({"--merge", "d1", "--out", "o"}, a), "");
    EXPECT_TRUE(a.merge);
  }
  {
    CliArgs a;  // merge without --out
    EXPECT_NE(parse({"merge", "d1"}, a).find("cli:"), std::string::npos);
  }
}

TEST(ExperimentShards, EverySeedExactlyOnce) {
  for (std::size_t seeds : {1U, 2U, 7U, 30U, 31U}) {
    for (std::size_t m = 1; m <= std::min<std::size_t>(seeds, 8); ++m) {
      std::multiset<std::uint64_t> all;
      std::size_t smallest = seeds, largest = 0;
      for (std::size_t i = 0; i < m; ++i) {
        const auto s = shard_seeds(100, seeds, Shard{i, m});
        all.insert(s.begin(), s.end());
        smallest = std::min(smallest, s.size());
        largest = std::max(largest, s.size());
      }
      ASSERT_EQ(all.size(), seeds);
      for (std::uint64_t s = 100; s < 100 + seeds; ++s) EXPECT_EQ(all.count(s), 1U) << seeds << " " << m;
      EXPECT_LE(largest - smallest, 1U);  // round-robin keeps shards balanced
    }
  }
}

TEST(ExperimentStates, IndexAndText) {
  EXPECT_EQ(nav_state_index(NavState{0, 0, 0, 0, 0}), 0U);
  EXPECT_EQ(nav_state_index(NavState{1, 1, 1, 2, 2}), 71U);
  EXPECT_EQ(nav_state_index(NavState{0, 0, 1, 2, 2}), 9U + 8U);
  EXPECT_EQ(format_state(NavState{0, 0, 1, 0, 2}), "O=0 LM=0 CO=1 RE=low HE=high");
  EXPECT_EQ(policy_key("double-q"), "double_q");
}

}  // namespace
}  // namespace marca::experiment
