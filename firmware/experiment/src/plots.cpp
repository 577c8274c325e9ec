// Plot data and gnuplot rendering of Figs 6 and 7 and the learning curves
// (experiment.hpp). The .dat files are written first and kept, so a figure
// can be redrawn or restyled without rerunning anything.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "marca/experiment/experiment.hpp"
#include "marca/simrun/outputs.hpp"

namespace marca::experiment {

using nlohmann::json;
namespace fs = std::filesystem;

using simrun::gp_string;
using simrun::run_gnuplot;

bool write_plots(const json& results, const std::string& out_dir, const std::string& toolchain_dir,
                 std::string& error) {
  const json& cfg = results["config"];
  const auto policies = cfg["policies"].get<std::vector<std::string>>();
  const std::size_t episodes = cfg["episodes"];
  const std::size_t per_run = episodes + cfg["eval_episodes"].get<std::size_t>();
  std::string learned;
  for (const std::string& p : policies) {
    if (p != "intuitive") {
      learned = p;
      break;
    }
  }
  const bool have_rule = results.contains("intuitive");
  // Learning curves: every policy, mean and 95% CI across seeds.
  {
    std::ofstream f(out_dir + "/curves.dat");
    f << "# episode";
    for (const std::string& p : policies) f << " " << p << "_mean " << p << "_ci95";
    f << "\n";
    for (std::size_t e = 0; e < per_run; ++e) {
      f << e + 1;
      for (const std::string& p : policies) {
        const json& pe = results[policy_key(p)]["per_episode"];
        f << " " << pe["mean"][e].get<double>() << " " << pe["ci95"][e].get<double>();
      }
      f << "\n";
    }
  }
  std::string names;
  for (const std::string& p : policies) names += (names.empty() ? "" : " ") + p;
  const std::string common = "eval_start=" + std::to_string(episodes) + ".5; episodes=" + std::to_string(per_run);
  if (!run_gnuplot(toolchain_dir + "/plot_experiment_curves.gp",
                   "dat=" + gp_string(out_dir + "/curves.dat") + "; png=" + gp_string(out_dir + "/learning_curves.png") +
                       "; names=" + gp_string(names) + "; " + common,
                   error)) {
    return false;
  }
  if (learned.empty() || !have_rule) return true;  // Figs 6 and 7 compare a learner with the rule

  // Fig 6: reward per episode, mean across seeds with a +-1 sd band.
  {
    const json& L = results[policy_key(learned)]["per_episode"];
    const json& I = results["intuitive"]["per_episode"];
    std::ofstream f(out_dir + "/fig6.dat");
    f << "# episode " << learned << "_mean " << learned << "_sd intuitive_mean intuitive_sd\n";
    for (std::size_t e = 0; e < per_run; ++e) {
      f << e + 1 << " " << L["mean"][e].get<double>() << " " << L["sd"][e].get<double>() << " "
        << I["mean"][e].get<double>() << " " << I["sd"][e].get<double>() << "\n";
    }
  }
  const json& c = results["comparison"]["ours"];
  char title[256];
  std::snprintf(title, sizeof title, "%s %.1f +- %.1f vs intuitive %.1f +- %.1f (%zu seeds)", learned.c_str(),
                c["learned_mean"].get<double>(), c["learned_sd"].get<double>(), c["intuitive_mean"].get<double>(),
                c["intuitive_sd"].get<double>(), cfg["seeds"].get<std::size_t>());
  if (!run_gnuplot(toolchain_dir + "/plot_experiment.gp",
                   "dat=" + gp_string(out_dir + "/fig6.dat") + "; png=" + gp_string(out_dir + "/fig6_reward.png") +
                       "; learned=" + gp_string(learned) + "; title_text=" + gp_string(title) + "; " + common,
                   error)) {
    return false;
  }

  // Fig 7: Q of the three actions of the two states, after every episode
  // (mean over seeds), and at every update for the lowest seed.
  const json& f7 = results[policy_key(learned)]["fig7"];
  {
    std::ofstream f(out_dir + "/fig7.dat");
    f << "# episode  state0: human deliberative reactive  state1: human deliberative reactive\n";
    for (std::size_t e = 0; e < per_run; ++e) {
      f << e + 1;
      for (std::size_t w = 0; w < 2; ++w) {
        for (std::size_t a = 0; a < 3; ++a) f << " " << f7["q_mean"][e][w][a].get<double>();
      }
      f << "\n";
    }
  }
  std::array<std::size_t, 2> samples{};
  {
    std::ofstream f(out_dir + "/fig7_steps.dat");
    f << "# lowest seed's Q samples: step episode human deliberative reactive; block 0 = state 0, block 1 = state 1\n";
    for (std::size_t w = 0; w < 2; ++w) {
      std::size_t& n = samples[w];
      for (const json& s : f7["q_steps"]) {
        if (s[2].get<std::size_t>() != w) continue;
        f << s[0].get<std::uint64_t>() << " " << s[1].get<std::uint64_t>() << " " << s[3].get<double>() << " "
          << s[4].get<double>() << " " << s[5].get<double>() << "\n";
        ++n;
      }
      if (n == 0) f << "0 0 NaN NaN NaN\n";  // keeps the block (gnuplot index) present
      f << "\n\n";
    }
  }
  const std::string s0 = f7["states"][0].get<std::string>() + " (best: " + f7["best_action"][0].get<std::string>() + ")";
  const std::string s1 = f7["states"][1].get<std::string>() + " (best: " + f7["best_action"][1].get<std::string>() + ")";
  const std::string vars = "dat=" + gp_string(out_dir + "/fig7.dat") + "; steps=" + gp_string(out_dir + "/fig7_steps.dat") +
                           "; png=" + gp_string(out_dir + "/fig7_qvalues.png") +
                           "; png_steps=" + gp_string(out_dir + "/fig7_qvalues_steps.png") + "; state0=" + gp_string(s0) +
                           "; state1=" + gp_string(s1) + "; learned=" + gp_string(learned) +
                           "; seed=" + std::to_string(f7.value("q_steps_seed", std::uint64_t{0})) +
                           "; n0=" + std::to_string(samples[0]) + "; n1=" + std::to_string(samples[1]) + "; " + common;
  return run_gnuplot(toolchain_dir + "/plot_experiment_fig7.gp", vars, error);
}

}  // namespace marca::experiment
