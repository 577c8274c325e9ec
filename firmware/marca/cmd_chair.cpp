// marca chair: the virtual chair on a SocketCAN interface (SITL). The
// simulator side of `marca sim` (ODE world, laser, the emulated drives, laser,
// BMS and user-input module, the simulated person) runs in real time and a
// gateway joins its virtual bus to --iface, so that marca-fw, unchanged and in
// another process, drives it (marca::sim_runner, chair.hpp).
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "command.hpp"
#include "marca/simrun/chair.hpp"

namespace marca::cli {

void add_chair_command(CLI::App& app, Context& ctx);  // registered in main.cpp

namespace {

std::atomic<bool> g_chair_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");
extern "C" void on_chair_signal(int) {
  g_chair_stop.store(true, std::memory_order_relaxed);
}

struct ChairArgs {
  std::string iface;
  std::string scenario;
  std::string map;
  std::string places;
  std::string start;
  std::string goal;
  std::string seed;
  std::string duration;
  std::string linger;
  std::string out;
  std::string pcap;
  std::string candump;
  bool quiet{false};
  bool no_plot{false};
};

constexpr const char* kFooter =
    "\n"
    "The chair side of `marca sim` alone on a real CAN interface, as PX4/ArduPilot SITL: the\n"
    "ODE world, the laser, the emulated devices (two CiA 402 drives, laser, BMS, user-input\n"
    "module with the human channel) and the simulated person run in real time (1 ms steps on\n"
    "CLOCK_MONOTONIC); a gateway moves frames between their virtual bus and --iface every step.\n"
    "The controller is another process on the same interface: marca-fw --iface IF (--classic on\n"
    "a classic bus), unchanged.\n"
    "\n"
    "  sudo ip link add dev vcan0 type vcan && sudo ip link set vcan0 mtu 72 up\n"
    "  marca chair --iface vcan0 --linger 5 &    then    marca-fw --iface vcan0\n"
    "\n"
    "CAN FD when the interface's MTU is 72; on a classic interface (MTU 16) the laser uses its\n"
    "classic profile and any CAN FD frame is dropped (counted, warned once). The mission starts\n"
    "when both drives first reach Operation enabled: the scenario's faults and the person's\n"
    "spoken commands count from then (a controller_freeze fault is refused: stop marca-fw with\n"
    "kill -STOP instead). Times in the outputs count from the chair's start.\n"
    "\n"
    "The run ends when the chair stands within the goal's radius (at least 0.3 m) for 0.5 s\n"
    "(arrived), when the person's stop or cancel left it standing 2 s, after --duration from\n"
    "the mission start (or from the chair's start if the drives are never enabled), or on\n"
    "SIGINT/SIGTERM. --linger keeps the world running after arrival or the person's halt.\n"
    "\n"
    "Outputs in --out (default out/chair-<scenario>): trajectory.csv (skill: stopped, joystick,\n"
    "driving, idle), wheels.csv (100 Hz: t_s, mono_s (CLOCK_MONOTONIC), left_rad_s,\n"
    "right_rad_s, left_state, right_state, controller_heartbeat_lost), summary.json (mode\n"
    "\"chair\"), bus.json (frames by CANopen service and COB-ID, frames/s, error frames, dropped,\n"
    "the controller's heartbeat 0x77F), trajectory.png.\n"
    "\n"
    "Exit codes: 0 the chair ran (read arrived in summary.json); 1 the interface is missing,\n"
    "down or not CAN, or the job failed; 2 bad arguments or input files (file:line). See\n"
    "docs/sim-runner.md.";

bool parse_number(const std::string& text, const char* name, double lo, double hi, double& out,
                  std::string& why) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end == text.c_str() || *end != '\0' || !(v >= lo) || !(v <= hi)) {
    char b[96];
    std::snprintf(b, sizeof b, "\": expected a number of seconds in [%g, %g]", lo, hi);
    why = std::string(name) + " \"" + text + b;
    return false;
  }
  out = v;
  return true;
}

// Checks the arguments alone (no files, no interface); false with why.
bool to_options(const ChairArgs& a, CLI::App& sub, simrun::ChairOptions& o, std::string& why) {
  if (!sub.remaining().empty()) {
    why = "unexpected argument \"" + sub.remaining().front() + "\" (see marca chair --help)";
    return false;
  }
  const std::pair<const char*, const std::string*> values[] = {
      {"--scenario", &a.scenario}, {"--map", &a.map},        {"--places", &a.places},
      {"--start", &a.start},       {"--goal", &a.goal},      {"--seed", &a.seed},
      {"--duration", &a.duration}, {"--linger", &a.linger},  {"--out", &a.out},
      {"--pcap", &a.pcap},         {"--candump", &a.candump}};
  for (const auto& [name, value] : values) {
    if (sub.count(name) > 0 && value->empty()) {
      why = std::string(name) + " needs a value (see marca chair --help)";
      return false;
    }
  }
  if (a.iface.empty()) {
    why = "--iface IF is required (the SocketCAN interface, e.g. vcan0)";
    return false;
  }
  if (!a.scenario.empty() && (!a.map.empty() || !a.places.empty())) {
    why = "--scenario and --map/--places are exclusive (the scenario names its map)";
    return false;
  }
  o.iface = a.iface;
  o.scenario_path = a.scenario;
  o.map_path = a.map;
  o.places_path = a.places;
  o.goal = a.goal;
  if (!a.start.empty()) {
    sim::Pose2 p{};
    if (!simrun::parse_pose(a.start, p, why)) return false;
    o.start = p;
  }
  if (!a.seed.empty()) {
    char* end = nullptr;
    const unsigned long long v = std::strtoull(a.seed.c_str(), &end, 10);
    if (end == a.seed.c_str() || *end != '\0' || a.seed[0] == '-') {
      why = "--seed \"" + a.seed + "\": expected a non-negative integer";
      return false;
    }
    o.seed = v;
  }
  if (!a.duration.empty()) {
    double d = 0.0;
    if (!parse_number(a.duration, "--duration", 0.001, 86400.0, d, why)) return false;
    o.duration_s = d;
  }
  if (!a.linger.empty() && !parse_number(a.linger, "--linger", 0.0, 86400.0, o.linger_s, why))
    return false;
  o.out_dir = a.out;
  o.pcap_path = a.pcap;
  o.candump_path = a.candump;
  o.quiet = a.quiet;
  o.plot = !a.no_plot;
  return true;
}

}  // namespace

void add_chair_command(CLI::App& app, Context& ctx) {
  auto args = std::make_shared<ChairArgs>();
  auto* sub = app.add_subcommand("chair",
                                 "Run the virtual chair (emulated devices, ODE world, person) on a "
                                 "SocketCAN interface for marca-fw (SITL)");
  // Every value is checked in the callback (exit 2 with the reason), a
  // missing one too: CLI11's own parse errors have exit codes of their own.
  auto opt = [&](const char* name, std::string& into, const char* type, const char* help) {
    sub->add_option(name, into, help)->type_name(type)->expected(0, 1);
  };
  opt("--iface", args->iface, "IF", "SocketCAN interface of the bus (required), e.g. vcan0");
  opt("--scenario", args->scenario, "FILE", "Scenario file (default: sim/scenarios/default.yaml)");
  opt("--map", args->map, "FILE", "Map YAML (ROS map_server) instead of a scenario");
  opt("--places", args->places, "FILE",
      "Places YAML for --map (default: places.yaml next to the map)");
  opt("--start", args->start, "X,Y,THETA", "Start pose (m, m, rad); needed with --map");
  opt("--goal", args->goal, "LABEL",
      "Goal place: the person says \"go to <goal>\" 0.5 s into the mission");
  opt("--seed", args->seed, "N", "Seed (default: the scenario's)");
  opt("--duration", args->duration, "S",
      "Seconds from the mission start at most (default: the scenario's)");
  opt("--linger", args->linger, "S",
      "Seconds the world runs on after arrival or the person's halt (default 0)");
  opt("--out", args->out, "DIR", "Output folder (default: out/chair-<scenario>)");
  opt("--pcap", args->pcap, "FILE", "Record every frame through the gateway to a pcap file");
  opt("--candump", args->candump, "FILE",
      "Record every frame through the gateway to a candump log");
  sub->add_flag("--quiet", args->quiet, "No progress, no report");
  sub->add_flag("--no-plot", args->no_plot, "Do not render trajectory.png");
  sub->allow_extras();  // unexpected arguments are exit 2 with a reason, below
  sub->footer(kFooter);
  sub->callback([args, sub, &ctx] {
    simrun::ChairOptions o;
    std::string why;
    if (!to_options(*args, *sub, o, why)) {
      std::fprintf(stderr, "marca chair: %s\n", why.c_str());
      ctx.exit_code = 2;
      return;
    }
    struct sigaction sa {};
    sa.sa_handler = on_chair_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGTERM, &sa, nullptr);
    sigaction(SIGINT, &sa, nullptr);
    o.stop = &g_chair_stop;
    const simrun::ChairResult r = simrun::run_chair(o);
    if (r.exit_code != 0) {
      std::fprintf(stderr, "marca chair: %s\n", r.error.c_str());
      ctx.exit_code = r.exit_code;
      return;
    }
    const simrun::MissionSummary& s = r.summary;
    if (!o.quiet) {
      std::printf("%s: %s after %.1f s on %s, %.1f m, %llu collisions, min clearance %.2f m\n",
                  s.scenario.c_str(), s.stop_reason.c_str(), s.sim_time_s, o.iface.c_str(),
                  s.distance_m, static_cast<unsigned long long>(s.collisions), s.min_clearance_m);
      for (const auto& f : s.faults) {
        std::printf("  fault %s at %.1f s: %s\n", f.kind.c_str(), f.at_s,
                    f.stopped ? f.reaction.c_str() : "no stop");
      }
      std::printf("%s", r.bus_text.c_str());
      std::printf(
          "report: %s/summary.json (trajectory.csv, wheels.csv, bus.json, trajectory.png)\n",
          r.out_dir.c_str());
    }
    ctx.exit_code = 0;
  });
}

}  // namespace marca::cli
