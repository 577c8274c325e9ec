// marca sim: runs a mission in the simulator (marca::sim_runner): the
// controller unchanged against emulated CAN devices, lockstep by default or in
// real time, and writes trajectory.csv, acl.log, summary.json, trajectory.png.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>

#include "command.hpp"
#include "marca/simrun/chair.hpp"
#include "marca/simrun/mission.hpp"

namespace marca::cli {

namespace {

struct SimArgs {
  std::string scenario;
  std::string map;
  std::string places;
  std::string start;
  std::string goal;
  std::optional<std::uint64_t> seed;
  std::optional<double> duration_s;
  bool realtime{false};
  std::string out;
  std::string pcap;
  std::string candump;
  bool quiet{false};
  bool no_plot{false};
};

}  // namespace

void add_sim_command(CLI::App& app, Context& ctx) {
  auto args = std::make_shared<SimArgs>();
  auto* sub = app.add_subcommand("sim",
                                 "Run a mission in the simulator (controller unchanged, devices "
                                 "emulated on a virtual CAN bus)");
  sub->add_option("--scenario", args->scenario,
                  "Scenario file (default: sim/scenarios/default.yaml)");
  sub->add_option("--map", args->map, "Map YAML (ROS map_server) instead of a scenario");
  sub->add_option("--places", args->places,
                  "Places YAML for --map (default: places.yaml next to the map)");
  sub->add_option("--start", args->start, "Start pose X,Y,THETA (m, m, rad)");
  sub->add_option("--goal", args->goal, "Goal place label, e.g. \"Ana's office\"");
  sub->add_option("--seed", args->seed, "Seed (default: the scenario's)");
  sub->add_option("--duration", args->duration_s,
                  "Simulated seconds at most (default: the scenario's)");
  sub->add_flag("--realtime", args->realtime,
                "Firmware on the real clock with RT setup; simulator in its own thread");
  sub->add_option("--out", args->out, "Output folder (default: out/sim-<scenario>)");
  sub->add_option("--pcap", args->pcap, "Record the virtual bus to a pcap file");
  sub->add_option("--candump", args->candump, "Record the virtual bus to a candump log");
  sub->add_flag("--quiet", args->quiet, "No progress, no report line");
  sub->add_flag("--no-plot", args->no_plot, "Do not render trajectory.png");
  sub->callback([args, &ctx] {
    simrun::MissionOptions o;
    o.scenario_path = args->scenario;
    o.map_path = args->map;
    o.places_path = args->places;
    if (!args->start.empty()) {
      sim::Pose2 p{};
      std::string why;
      if (!simrun::parse_pose(args->start, p, why)) {
        std::fprintf(stderr, "marca sim: %s\n", why.c_str());
        ctx.exit_code = 2;
        return;
      }
      o.start = p;
    }
    o.goal = args->goal;
    o.seed = args->seed;
    o.duration_s = args->duration_s;
    o.realtime = args->realtime;
    o.out_dir = args->out;
    o.pcap_path = args->pcap;
    o.candump_path = args->candump;
    o.quiet = args->quiet;
    o.plot = !args->no_plot;
    const simrun::MissionResult r = simrun::run_mission(o);
    if (r.exit_code != 0) {
      std::fprintf(stderr, "marca sim: %s\n", r.error.c_str());
      ctx.exit_code = r.exit_code;
      return;
    }
    const simrun::MissionSummary& s = r.summary;
    if (o.realtime && !o.quiet) std::printf("%s\n", s.timing_text.c_str());
    if (!o.quiet) {
      const simrun::LocalisationError& loc = s.localisation;
      char located[128] = "never localised";
      if (loc.samples > 0) {
        std::snprintf(located, sizeof located,
                      "localisation error %.3f m rms, %.3f m / %.3f rad max", loc.rms_error_m,
                      loc.max_error_m, loc.max_heading_error_rad);
      }
      std::printf(
          "%s: %s after %.1f s simulated (%.2f s wall, %.0fx real time), %.1f m, %llu collisions, "
          "min clearance %.2f m, %s\n",
          s.scenario.c_str(), s.stop_reason.c_str(), s.sim_time_s, s.wall_time_s,
          s.wall_time_s > 0.0 ? s.sim_time_s / s.wall_time_s : 0.0, s.distance_m,
          static_cast<unsigned long long>(s.collisions), s.min_clearance_m, located);
      for (const auto& f : s.faults) {
        std::printf("  fault %s at %.1f s: %s\n", f.kind.c_str(), f.at_s,
                    f.stopped ? f.reaction.c_str() : "no stop");
      }
      std::printf(
          "report: %s/summary.json (trajectory.csv, acl.log, trajectory.png, sequence.svg)\n",
          r.out_dir.c_str());
    }
    ctx.exit_code = 0;
  });
}

}  // namespace marca::cli
