// The harness on the fake episode runner: the merge of shards equals the
// unsharded run (in memory and as files), --jobs does not change results,
// results.json has its schema, merge refuses incomplete or mixed shards, and
// the goal checks read the numbers honestly.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "fake_runner.hpp"
#include "marca/agents/learning/nav.hpp"
#include "marca/agents/learning/nav_reward.hpp"
#include "marca/experiment/app.hpp"
#include "marca/experiment/experiment.hpp"

namespace marca::experiment {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

ExperimentConfig small_config() {
  ExperimentConfig c;
  c.episodes = 40;
  c.eval_episodes = 5;
  c.seeds = 7;
  c.first_seed = 11;
  c.policies = {"q-learning", "intuitive", "sarsa"};
  c.plot = false;
  c.quiet = true;
  return c;
}

ShardFile run_one(ExperimentConfig c) {
  testing::FakeRunner runner;
  ShardFile s;
  std::string err;
  EXPECT_TRUE(run_shard(c, runner, &make_policy, {}, s, err)) << err;
  return s;
}

ShardFile round_trip(const ShardFile& s) {
  const std::string text = shard_to_json(s).dump();
  ShardFile back;
  std::string err;
  EXPECT_TRUE(shard_from_json(json::parse(text), back, err)) << err;
  return back;
}

json results_of(const std::vector<ShardFile>& shards) {
  json r;
  std::string err;
  EXPECT_TRUE(build_results(shards, r, err)) << err;
  return r;
}

std::string tmp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("marca_experiment_test_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(ExperimentMerge, ShardsEqualTheUnshardedRun) {
  const json whole = results_of({round_trip(run_one(small_config()))});
  std::vector<ShardFile> parts;
  for (std::size_t i = 0; i < 3; ++i) {
    ExperimentConfig c = small_config();
    c.shard = Shard{i, 3};
    c.jobs = 2;
    parts.push_back(round_trip(run_one(c)));
  }
  // Shard order must not matter either.
  std::swap(parts[0], parts[2]);
  const json merged = results_of(parts);
  EXPECT_EQ(merged.dump(), whole.dump());
}

TEST(ExperimentMerge, JobsDoNotChangeResults) {
  ExperimentConfig c = small_config();
  const json one = results_of({run_one(c)});
  c.jobs = 4;
  EXPECT_EQ(results_of({run_one(c)}).dump(), one.dump());
}

TEST(ExperimentMerge, FilesOfShardsMergeToTheSameResultsJson) {
  const std::string whole = tmp_dir("whole");
  {
    ExperimentConfig c = small_config();
    c.out_dir = whole;
    testing::FakeRunner runner;
    ASSERT_EQ(run_experiment(c, runner, &make_policy), 0);
  }
  ASSERT_TRUE(fs::exists(whole + "/results.json"));
  ASSERT_TRUE(fs::exists(whole + "/shard-0-of-1.json"));
  std::vector<std::string> dirs;
  for (std::size_t i = 0; i < 2; ++i) {
    ExperimentConfig c = small_config();
    c.shard = Shard{i, 2};
    c.out_dir = tmp_dir("part" + std::to_string(i));
    testing::FakeRunner runner;
    ASSERT_EQ(run_experiment(c, runner, &make_policy), 0);
    EXPECT_TRUE(fs::exists(c.out_dir + "/shard-" + std::to_string(i) + "-of-2.json"));
    EXPECT_FALSE(fs::exists(c.out_dir + "/results.json"));  // a part is not the experiment
    dirs.push_back(c.out_dir);
  }
  ExperimentConfig out;
  out.out_dir = tmp_dir("merged");
  out.plot = false;
  ASSERT_EQ(run_merge(dirs, out), 0);
  EXPECT_EQ(slurp(out.out_dir + "/results.json"), slurp(whole + "/results.json"));
}

// --save-tables writes each learner's table after training; --warm-start
// starts every learner from such a table instead of the prior, so a learner
// that ran one episode from it still holds what the long run learnt in every
// state that episode did not visit. A missing table is an error naming it.
TEST(ExperimentWarmStart, LearnersResumeTheSavedTables) {
  const std::string dir = tmp_dir("warm");
  ExperimentConfig c = small_config();
  c.seeds = 1;
  c.policies = {"q-learning", "intuitive"};
  c.save_tables = dir;
  const ShardFile cold = run_one(c);
  EXPECT_TRUE(fs::exists(dir + "/seed-11/q-learning.a") || fs::exists(dir + "/seed-11/q-learning.b"));
  EXPECT_FALSE(fs::exists(dir + "/seed-11/intuitive.a"));  // the rule has no table
  ExperimentConfig one = small_config();
  one.seeds = 1;
  one.policies = {"q-learning"};
  one.episodes = 1;
  one.eval_episodes = 0;
  const ShardFile fresh = run_one(one);
  one.warm_start = dir + "/seed-11";
  const ShardFile warm = run_one(one);
  ASSERT_EQ(cold.runs[0].policy, "q-learning");
  const auto& q40 = cold.runs[0].final_q;
  const auto& q1 = fresh.runs[0].final_q;
  const auto& qw = warm.runs[0].final_q;
  ASSERT_EQ(q40.size(), kNavStates);
  ASSERT_EQ(qw.size(), kNavStates);
  std::size_t resumed = 0;
  for (std::size_t k = 0; k < kNavStates; ++k) {
    if (q40[k] != q1[k] && qw[k] == q40[k]) ++resumed;
  }
  EXPECT_GT(resumed, 5U);  // 0 when the table was not loaded (then qw == q1)
  // The warm start is part of the configuration: it never merges with a cold run.
  EXPECT_NE(shard_to_json(warm)["config"].dump(), shard_to_json(fresh)["config"].dump());
  one.warm_start = dir + "/seed-99";
  testing::FakeRunner runner;
  ShardFile s;
  std::string err;
  EXPECT_FALSE(run_shard(one, runner, &make_policy, {}, s, err));
  EXPECT_NE(err.find("--warm-start"), std::string::npos) << err;
  EXPECT_NE(err.find("seed-99/q-learning"), std::string::npos) << err;
}

TEST(ExperimentMerge, RefusesIncompleteDuplicateOrMixedShards) {
  std::vector<ShardFile> parts;
  for (std::size_t i = 0; i < 3; ++i) {
    ExperimentConfig c = small_config();
    c.shard = Shard{i, 3};
    parts.push_back(run_one(c));
  }
  json r;
  std::string err;
  EXPECT_FALSE(build_results({parts[0], parts[1]}, r, err));
  EXPECT_NE(err.find("runs missing"), std::string::npos) << err;
  err.clear();
  EXPECT_FALSE(build_results({parts[0], parts[1], parts[2], parts[1]}, r, err));
  EXPECT_NE(err.find("more than one shard"), std::string::npos) << err;
  ExperimentConfig other = small_config();
  other.episodes = 39;
  other.shard = Shard{2, 3};
  err.clear();
  EXPECT_FALSE(build_results({parts[0], parts[1], run_one(other)}, r, err));
  EXPECT_NE(err.find("another configuration"), std::string::npos) << err;
  // Learners with other settings are another experiment too.
  ExperimentConfig tuned = small_config();
  tuned.learner_set = {"spread_pessimism=2"};
  tuned.shard = Shard{2, 3};
  err.clear();
  EXPECT_FALSE(build_results({parts[0], parts[1], run_one(tuned)}, r, err));
  EXPECT_NE(err.find("another configuration"), std::string::npos) << err;
  // A policy that met another world than the others is a harness bug, not data.
  std::vector<ShardFile> bad = parts;
  bad[1].runs[1].episodes[3].variant = "something else";
  err.clear();
  EXPECT_FALSE(build_results(bad, r, err));
  EXPECT_NE(err.find("episode 3"), std::string::npos) << err;
}

// An episode that ends short of its goal: the fake runner's episode with
// the route it left.
class ShortRunner final : public EpisodeRunner {
 public:
  EpisodeOutcome run(const EpisodeSpec& spec, agents::cas::SmartSelector& sel) override {
    EpisodeOutcome o = inner_.run(spec, sel);
    o.arrived = false;
    o.remaining_route_m = 2.5;
    o.stop_reason = "duration";
    return o;
  }

 private:
  testing::FakeRunner inner_;
};

// Forwards to a real policy and keeps what each episode's end was worth.
class TerminalRecorder final : public Policy {
 public:
  TerminalRecorder(std::unique_ptr<Policy> inner, std::vector<double>& seen) : inner_(std::move(inner)), seen_(seen) {}
  agents::cas::SmartSelector& selector() noexcept override { return inner_->selector(); }
  bool learns() const noexcept override { return inner_->learns(); }
  double q(std::size_t s, std::size_t a) const noexcept override { return inner_->q(s, a); }
  void set_evaluation(bool on) noexcept override { inner_->set_evaluation(on); }
  void end_episode(double terminal_reward) noexcept override {
    seen_.push_back(terminal_reward);
    inner_->end_episode(terminal_reward);
  }

 private:
  std::unique_ptr<Policy> inner_;
  std::vector<double>& seen_;
};

TEST(ExperimentLearnerReward, TheCostToGoFormPaysTheUnfinishedRouteAtTheEpisodesEnd) {
  for (const auto form : {agents::learning::NavLearnerReward::kCostToGo, agents::learning::NavLearnerReward::kFull}) {
    ExperimentConfig c = small_config();
    c.seeds = 1;
    c.episodes = 3;
    c.eval_episodes = 1;
    c.policies = {"q-learning"};
    c.learner_reward = form;
    std::vector<double> seen;
    const PolicyFactory factory = [&seen](std::string_view name, std::uint64_t seed, std::string& error) {
      std::unique_ptr<Policy> p = make_policy(name, seed, error);
      return p ? std::make_unique<TerminalRecorder>(std::move(p), seen) : nullptr;
    };
    ShortRunner runner;
    ShardFile s;
    std::string err;
    ASSERT_TRUE(run_shard(c, runner, factory, {}, s, err)) << err;
    ASSERT_EQ(seen.size(), 4U);  // every episode, training and evaluation
    const double want = form == agents::learning::NavLearnerReward::kCostToGo
                            ? -agents::learning::kRewardPerProgressM * 2.5
                            : 0.0;  // the full reward paid the missing progress as it went
    for (double t : seen) EXPECT_DOUBLE_EQ(t, want);
    EXPECT_EQ(shard_to_json(s)["config"]["learner_reward"], std::string(agents::learning::to_string(form)));
  }
}

TEST(ExperimentLearnerReward, AnotherFormIsAnotherExperiment) {
  std::vector<ShardFile> parts;
  for (std::size_t i = 0; i < 2; ++i) {
    ExperimentConfig c = small_config();
    c.shard = Shard{i, 2};
    if (i == 1) c.learner_reward = agents::learning::NavLearnerReward::kFull;
    parts.push_back(run_one(c));
  }
  json r;
  std::string err;
  EXPECT_FALSE(build_results(parts, r, err));
  EXPECT_NE(err.find("another configuration"), std::string::npos) << err;
  // The form survives the shard file; a shard written before the option had
  // the full reward, and a name this build does not know is refused.
  EXPECT_EQ(round_trip(parts[1]).cfg.learner_reward, agents::learning::NavLearnerReward::kFull);
  EXPECT_EQ(round_trip(parts[0]).cfg.learner_reward, agents::learning::NavLearnerReward::kCostToGo);
  json j = shard_to_json(parts[0]);
  j["config"].erase("learner_reward");
  ShardFile old;
  ASSERT_TRUE(shard_from_json(j, old, err)) << err;
  EXPECT_EQ(old.cfg.learner_reward, agents::learning::NavLearnerReward::kFull);
  j["config"]["learner_reward"] = "per-metre";
  err.clear();
  EXPECT_FALSE(shard_from_json(j, old, err));
  EXPECT_NE(err.find("learner_reward \"per-metre\""), std::string::npos) << err;
}

TEST(ExperimentMerge, RejectsBrokenShardFiles) {
  ShardFile s;
  std::string err;
  EXPECT_FALSE(shard_from_json(json::parse(R"({"kind":"something"})"), s, err));
  EXPECT_NE(err.find("not a marca experiment shard"), std::string::npos) << err;
  json j = shard_to_json(run_one(small_config()));
  j["config"]["format_version"] = 99;
  err.clear();
  EXPECT_FALSE(shard_from_json(j, s, err));
  EXPECT_NE(err.find("format_version 99"), std::string::npos) << err;
  j = shard_to_json(run_one(small_config()));
  j["runs"][0]["episodes"][0].erase("reward");
  err.clear();
  EXPECT_FALSE(shard_from_json(j, s, err));
  EXPECT_NE(err.find("missing \"reward\""), std::string::npos) << err;
  j = shard_to_json(run_one(small_config()));
  j["shard"]["index"] = 5;
  err.clear();
  EXPECT_FALSE(shard_from_json(j, s, err));
  EXPECT_NE(err.find("index must be < count"), std::string::npos) << err;
  // Numbers that do not fit their field (fuzz_experiment_shard found a float
  // of 5.1e238 converted to an unsigned count: undefined behaviour).
  for (const char* bad : {"5.1e238", "-3", "2.5", "1e30"}) {
    j = shard_to_json(run_one(small_config()));
    j["runs"][0]["episodes"][0]["collisions"] = json::parse(bad);
    err.clear();
    EXPECT_FALSE(shard_from_json(j, s, err)) << bad;
    EXPECT_NE(err.find("\"collisions\" holds a number outside its field's type"), std::string::npos) << err;
  }
  j = shard_to_json(run_one(small_config()));
  j["runs"][0]["state_visits"][3] = -1;
  err.clear();
  EXPECT_FALSE(shard_from_json(j, s, err));
  EXPECT_NE(err.find("\"state_visits\" holds a number"), std::string::npos) << err;
  const std::string dir = tmp_dir("broken");
  std::ofstream(dir + "/shard-0-of-1.json") << "{ not json";
  std::vector<ShardFile> out;
  err.clear();
  EXPECT_FALSE(load_shards({dir}, out, err));
  EXPECT_NE(err.find("not valid JSON"), std::string::npos) << err;
  err.clear();
  EXPECT_FALSE(load_shards({tmp_dir("empty")}, out, err));
  EXPECT_NE(err.find("no shard-*.json"), std::string::npos) << err;
}

TEST(ExperimentResults, Schema) {
  const json r = results_of({run_one(small_config())});
  for (const char* p : {"q_learning", "intuitive", "sarsa"}) {
    ASSERT_TRUE(r.contains(p)) << p;
    const json& b = r[p];
    for (const char* k : {"mean_reward", "sd_reward", "ci95_reward", "collisions", "arrivals", "episodes",
                          "human_interventions", "mean_time_s", "seeds", "seed_list", "series", "per_episode",
                          "unit_share", "state_visits"}) {
      EXPECT_TRUE(b.contains(k)) << p << "." << k;
    }
    EXPECT_EQ(b["seeds"], 7);
    EXPECT_EQ(b["episodes"], 7 * 5);  // the evaluation episodes
    ASSERT_EQ(b["series"].size(), 7U);
    EXPECT_EQ(b["series"][0]["reward"].size(), 45U);
    EXPECT_EQ(b["per_episode"]["mean"].size(), 45U);
    EXPECT_EQ(b["arrivals"], 35);
  }
  EXPECT_TRUE(r["q_learning"].contains("fig7"));
  EXPECT_FALSE(r["intuitive"].contains("fig7"));
  EXPECT_EQ(r["q_learning"]["fig7"]["q_mean"].size(), 45U);
  const json& c = r["comparison"];
  EXPECT_EQ(c["learned"], "q-learning");
  for (const char* k : {"ratio", "diff_pct", "sd_ratio", "learned_mean", "intuitive_mean"}) {
    EXPECT_TRUE(c["ours"].contains(k)) << k;
    EXPECT_TRUE(c["paper"].contains(k)) << k;
  }
  EXPECT_DOUBLE_EQ(c["paper"]["learned_mean"].get<double>(), 3167.0);
  EXPECT_NEAR(c["paper"]["diff_pct"].get<double>(), 12.62, 0.01);
  EXPECT_TRUE(c["policies_vs_intuitive"].contains("sarsa"));
  EXPECT_EQ(r["variants"]["11"].size(), 45U);
  // The learnt policy: every state decided in, with the mean Q of the three
  // actions and the best; none for the rule.
  EXPECT_FALSE(r["intuitive"].contains("policy_table"));
  const json& pol = r["q_learning"]["policy_table"];
  ASSERT_FALSE(pol.empty());
  std::size_t visited = 0;
  for (std::uint64_t v : r["q_learning"]["state_visits"]) visited += v > 0 ? 1U : 0U;
  EXPECT_EQ(pol.size(), visited);
  for (const json& row : pol) {
    EXPECT_GT(row["visits"].get<std::uint64_t>(), 0U);
    ASSERT_EQ(row["q"].size(), 3U);
    const std::string best = row["best"];
    const std::size_t b = best == "human" ? 0 : best == "deliberative" ? 1 : 2;
    for (std::size_t a = 0; a < 3; ++a) EXPECT_LE(row["q"][a].get<double>(), row["q"][b].get<double>()) << row.dump();
  }
  // The shard keeps each run's whole table, and reads it back.
  const ShardFile shard = run_one(small_config());
  const ShardFile back = round_trip(shard);
  for (std::size_t i = 0; i < shard.runs.size(); ++i) {
    EXPECT_EQ(back.runs[i].final_q, shard.runs[i].final_q);
    EXPECT_EQ(shard.runs[i].final_q.size(), shard.runs[i].learns ? kNavStates : 0U);
  }
}

TEST(ExperimentResults, TrainingEpisodesWhenNoEvaluation) {
  ExperimentConfig c = small_config();
  c.eval_episodes = 0;
  const json r = results_of({run_one(c)});
  EXPECT_EQ(r["q_learning"]["episodes"], 7 * 40);
  EXPECT_EQ(r["q_learning"]["measured_on"], "training episodes");
}

TEST(ExperimentResults, ChecksReadTheNumbers) {
  ExperimentConfig c = small_config();
  c.seeds = 30;
  c.episodes = 120;
  c.policies = {"q-learning", "intuitive"};
  // The fake's energy-dependent states are the critical-obstacle pair.
  c.fig7_states = {NavState{0, 0, 1, 2, 2}, NavState{0, 0, 1, 0, 2}};
  // The spread prior is in the task's reward unit: the fake pays 0..9 a
  // decision, the simulator hundreds. With the simulator's 100 the learner
  // would never leave the rule here (the test checks the checks, not that).
  testing::FakeRunner runner;
  ShardFile shard;
  std::string err;
  const PolicyFactory factory = [](std::string_view name, std::uint64_t seed, std::string& e) {
    agents::learning::LearnerConfig lc = agents::learning::nav_learner_config();
    lc.spread_prior_sd = 3.0;
    return make_policy_with(name, seed, lc, e);
  };
  ASSERT_TRUE(run_shard(c, runner, factory, {}, shard, err)) << err;
  const json r = results_of({shard});
  std::map<std::string, bool> pass;
  for (const json& k : r["comparison"]["checks"]) pass[k["name"]] = k["pass"];
  EXPECT_TRUE(pass.at("at least 30 seeds"));
  EXPECT_TRUE(pass.at("zero collisions (q-learning)"));
  // In the fake's table the rule loses on critical obstacles with energy
  // and on plain obstacles: the learner must find that.
  EXPECT_TRUE(pass.at("mean reward beats the rule by >= the paper's margin"))
      << r["comparison"]["ours"].dump();
  EXPECT_TRUE(pass.at("Fig 7 states converge to different best actions"))
      << r["q_learning"]["fig7"]["best_action"].dump();
  EXPECT_EQ(r["q_learning"]["fig7"]["best_action"][0], "deliberative");
  EXPECT_EQ(r["q_learning"]["fig7"]["best_action"][1], "human");
  // 7 seeds is not the goal's 30.
  const json few = results_of({run_one(small_config())});
  for (const json& k : few["comparison"]["checks"]) {
    if (k["name"] == "at least 30 seeds") {
      EXPECT_FALSE(k["pass"].get<bool>());
    }
  }
  EXPECT_FALSE(goal_passed(few));
}

TEST(ExperimentResults, ZeroRewardIsAFailNotADivision) {
  std::vector<ShardFile> s{run_one(small_config())};
  for (RunRecord& run : s[0].runs) {
    for (EpisodeRecord& e : run.episodes) e.reward = 0.0;
  }
  const json r = results_of(s);
  EXPECT_TRUE(r["comparison"]["ours"]["diff_pct"].is_null());
  bool found = false;
  for (const json& k : r["comparison"]["checks"]) {
    if (k["name"] == "mean reward beats the rule by >= the paper's margin") {
      found = true;
      EXPECT_FALSE(k["pass"].get<bool>());
      EXPECT_NE(k["detail"].get<std::string>().find("nothing fills total_reward"), std::string::npos);
    }
  }
  EXPECT_TRUE(found);
}

TEST(ExperimentResults, CollisionsFailTheCheck) {
  std::vector<ShardFile> s{run_one(small_config())};
  s[0].runs[0].episodes[2].collisions = 1;  // q-learning, seed 11, a training episode
  const json r = results_of(s);
  EXPECT_EQ(r["q_learning"]["collisions"], 1);
  for (const json& k : r["comparison"]["checks"]) {
    if (k["name"] == "zero collisions (q-learning)") {
      EXPECT_FALSE(k["pass"].get<bool>());
    }
  }
}

TEST(ExperimentPlots, RendersThePngs) {
  if (std::system("gnuplot --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "no gnuplot";
  const json r = results_of({run_one(small_config())});
  const std::string dir = tmp_dir("plots");
  std::string err;
  ASSERT_TRUE(write_plots(r, dir, std::string(MARCA_SOURCE_DIR) + "/toolchain", err)) << err;
  for (const char* f : {"fig6_reward.png", "fig7_qvalues.png", "fig7_qvalues_steps.png", "learning_curves.png"}) {
    EXPECT_GT(fs::file_size(dir + "/" + f), 1000U) << f;
  }
}

}  // namespace
}  // namespace marca::experiment
