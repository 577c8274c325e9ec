// marca experiment: the Figs 6 and 7 harness (marca::experiment): learners
// against the paper's intuitive rule over simulated missions in varied worlds,
// sharded over seeds, with `merge` to combine the shards. docs/experiment.md.
#include <cstdio>
#include <memory>

#include "command.hpp"
#include "marca/experiment/app.hpp"
#include "marca/experiment/config.hpp"

namespace marca::cli {

void add_experiment_command(CLI::App& app, Context& ctx) {
  auto args = std::make_shared<experiment::CliArgs>();
  auto* sub = app.add_subcommand(
      "experiment",
      "Learned Smart Selector vs the intuitive rule over simulated missions (Figs 6 and 7 of the MARCA paper)");
  CLI::App* merge = experiment::add_cli_options(*sub, *args);
  sub->footer(
      "Examples:\n"
      "  marca experiment --episodes 100 --seeds 30 --jobs 2 --out out/experiment\n"
      "  marca experiment --episodes 100 --seeds 30 --shard 0/4 --out out/exp-0   (one of 4 shards)\n"
      "  marca experiment merge out/exp-0 out/exp-1 out/exp-2 out/exp-3 --out out/experiment\n"
      "Outputs: results.json, shard-I-of-M.json, fig6_reward.png, fig7_qvalues.png, learning_curves.png.");
  // The merge subcommand's callback would run before the parent's; one
  // callback on the parent does both jobs.
  sub->callback([args, merge, &ctx] {
    if (merge->parsed()) args->merge = true;
    if (auto e = experiment::finish_cli(*args)) {
      std::fprintf(stderr, "marca experiment: %s\n", e->c_str());
      ctx.exit_code = 2;
      return;
    }
    ctx.exit_code = args->merge ? experiment::run_merge(args->merge_dirs, args->cfg)
                                : experiment::run_experiment(args->cfg);
  });
}

}  // namespace marca::cli
