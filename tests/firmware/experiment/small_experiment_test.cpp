// The small experiment: real simulated missions (lockstep), a few seeds and
// episodes, Q-learning against the intuitive rule on the same variants.
// Label `experiment`; minutes, not seconds (docs/experiment.md has the time).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "marca/agents/cas/selector.hpp"
#include "marca/experiment/episode.hpp"

#include "marca/experiment/app.hpp"
#include "marca/experiment/experiment.hpp"

namespace marca::experiment {
namespace {

// The measured protocol in small (docs/experiment.md, "Status"): Q-learning
// from the shipped table, cost-to-go reward, 2 seeds x (12 + 4) episodes,
// beats the rule on the same variants. On this commit: 482.4 against 427.2
// (+12.9 %). It was disabled until a 30-seed run on a configuration fixed
// before it passed: seeds 11 to 40 gave +8.6 % (paired +36.0 +- 17.6 per
// episode, 24 of 30 seeds ahead). It fails when the table does not load
// (run_shard refuses a missing one) or when the learner stops using what the
// table learnt: REACTIVE on a clear way with a low or medium battery. A cold
// learner was -2.5 % to +1.4 % on seeds 1 to 10.
TEST(SmallExperiment, LearnedPolicyBeatsTheRule) {
  ExperimentConfig c;
  c.episodes = 12;
  c.eval_episodes = 4;
  c.seeds = 2;
  c.jobs = 2;
  c.max_episode_s = 90.0;
  c.policies = {"q-learning", "intuitive"};
  c.quiet = true;
  // The protocol of the measured run (docs/experiment.md, "Status"): the
  // learner starts from the table shipped in sim/tables/pretrained (400
  // episodes of seed 100, toolchain/experiment.sh --fresh makes it again)
  // and learns from the cost-to-go form of the reward.
  c.warm_start = std::string(MARCA_SOURCE_DIR) + "/sim/tables/pretrained";
  c.learner_reward = agents::learning::NavLearnerReward::kCostToGo;
  const std::string d = std::string(MARCA_SOURCE_DIR) + "/sim/scenarios/";
  c.worlds = {d + "default.yaml", d + "critical_door.yaml", d + "local_minimum.yaml", d + "person_crossing.yaml"};
  VariantGenerator gen;
  std::string err;
  ASSERT_TRUE(gen.load(c.worlds, err)) << err;
  SimEpisodeRunner runner(gen, c.max_episode_s);
  PolicyFactory factory;
  ASSERT_TRUE(policy_factory_for(c, factory, err)) << err;
  ShardFile shard;
  ASSERT_TRUE(run_shard(c, runner, factory, {}, shard, err)) << err;
  nlohmann::json r;
  ASSERT_TRUE(build_results({shard}, r, err)) << err;
  print_report(r, stdout);
  const double learned = r["q_learning"]["mean_reward"];
  const double rule = r["intuitive"]["mean_reward"];
  EXPECT_NE(rule, 0.0) << "total_reward is not filled (agents not wired into run_mission?)";
  EXPECT_GT(learned, rule);
  EXPECT_EQ(r["q_learning"]["collisions"], 0);
  EXPECT_GT(r["q_learning"]["mean_decisions"].get<double>(), 0.0);
}

// --trace: the named episode's mission report is written (and only its),
// and the outcome is the same as without the trace.
TEST(SmallExperiment, ATracedEpisodeWritesItsMissionReport) {
  const std::string d = std::string(MARCA_SOURCE_DIR) + "/sim/scenarios/";
  VariantGenerator gen;
  std::string err;
  ASSERT_TRUE(gen.load({d + "default.yaml", d + "local_minimum.yaml"}, err)) << err;
  const std::string dir = ::testing::TempDir() + "marca-trace-test";
  std::filesystem::remove_all(dir);
  SimEpisodeRunner plain(gen, 30.0);
  SimEpisodeRunner traced(gen, 30.0);
  traced.set_traces({TraceSpec{"intuitive", 3, 1}}, dir);
  agents::cas::RuleSelector rule{agents::cas::SelectorRule{&agents::cas::intuitive_navigation_rule}};
  const EpisodeSpec spec{"intuitive", 3, 1, false};
  const EpisodeOutcome a = plain.run(spec, rule);
  const EpisodeOutcome b = traced.run(spec, rule);
  ASSERT_TRUE(a.ok) << a.error;
  ASSERT_TRUE(b.ok) << b.error;
  EXPECT_EQ(b.trace_dir, dir + "/intuitive-seed3-ep2");
  for (const char* f : {"summary.json", "decisions.csv", "trajectory.csv", "acl.log"}) {
    EXPECT_TRUE(std::filesystem::exists(b.trace_dir + "/" + f)) << f;
  }
  EXPECT_DOUBLE_EQ(a.reward, b.reward);
  EXPECT_EQ(a.stop_reason, b.stop_reason);
  // Another episode of the traced runner writes nothing.
  const EpisodeOutcome c = traced.run(EpisodeSpec{"intuitive", 3, 0, false}, rule);
  ASSERT_TRUE(c.ok) << c.error;
  EXPECT_TRUE(c.trace_dir.empty());
  EXPECT_FALSE(std::filesystem::exists(dir + "/intuitive-seed3-ep1"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace marca::experiment
