// marca: the host tool. Subcommands for bench testers and researchers: decode
// ACL streams, measure executive jitter, sniff the CAN bus, run the simulator.
#include <cstdio>

#include "marca/version.hpp"
#include "command.hpp"

namespace marca::cli {
void add_seqdiag_command(CLI::App& app, Context& ctx);  // cmd_seqdiag.cpp
}  // namespace marca::cli

#if defined(MARCA_HAVE_SIM)
namespace marca::cli {
void add_chair_command(CLI::App& app, Context& ctx);  // cmd_chair.cpp
}  // namespace marca::cli
#endif

#if defined(MARCA_HAVE_EXPERIMENT)
namespace marca::cli {
void add_experiment_command(CLI::App& app, Context& ctx);  // cmd_experiment.cpp
}  // namespace marca::cli
#endif

int main(int argc, char** argv) {
  CLI::App app{
      "marca: host tools for the MARCA robotic-wheelchair controller.\n"
      "Run 'marca SUBCOMMAND --help' for the options of each subcommand."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "marca " + std::string(marca::version::text()));

  marca::cli::Context ctx;
  marca::cli::add_demo_command(app, ctx);
  marca::cli::add_acl_command(app, ctx);
  marca::cli::add_rt_latency_command(app, ctx);
  marca::cli::add_sniff_command(app, ctx);
  marca::cli::add_bus_load_command(app, ctx);
  marca::cli::add_seqdiag_command(app, ctx);
#if defined(MARCA_HAVE_SIM)
  marca::cli::add_sim_command(app, ctx);
  marca::cli::add_chair_command(app, ctx);
#endif
#if defined(MARCA_HAVE_EXPERIMENT)
  marca::cli::add_experiment_command(app, ctx);
#endif

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return ctx.exit_code;
}
