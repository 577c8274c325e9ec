// The virtual chair on a real CAN interface (`marca chair`, SITL): the
// simulator side of `marca sim` (SimSide: the ODE world, the laser, the five
// device emulators, the simulated person) stepped 1 ms at a time in real time
// on CLOCK_MONOTONIC, its VirtualBus joined to a SocketCAN interface by a
// CanGateway. The controller is another process on that interface (marca-fw,
// unchanged), as in PX4/ArduPilot SITL. The run is judged from the world and
// the person only: the controller's agents are out of sight.
//
// Times in the outputs count from the chair's start (its first step). The
// mission starts when both drives first reach Operation enabled (the
// controller brought the chair up); the scenario's faults and the person's
// spoken commands count from then, as they count from the controller's start
// in `marca sim`. docs/sim-runner.md, "marca chair".
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>

#include "marca/hal/can_port.hpp"
#include "marca/sim/geometry.hpp"
#include "marca/simrun/mission.hpp"

namespace marca::simrun {

struct ChairOptions {
  std::string iface;  // the SocketCAN interface (vcan0, can0)
  // The inputs, as for `marca sim` (load_inputs): a scenario, or a map +
  // places + start; neither = sim/scenarios/default.yaml.
  std::string scenario_path;
  std::string map_path;
  std::string places_path;
  std::optional<sim::Pose2> start;
  std::string goal;  // replaces the scenario's commands with one "go to <goal>"
  std::optional<std::uint64_t> seed;
  std::optional<double> duration_s;  // from the mission start; default the scenario's
  std::string out_dir;               // empty = out/chair-<scenario name>
  std::string pcap_path;
  std::string candump_path;
  bool quiet{false};
  bool progress{true};
  bool plot{true};
  // After arrival (or the person's stop/cancel), the world runs on this long.
  double linger_s{0.0};
  double settle_s{0.5};      // standing this long at the goal = arrived
  double halted_end_s{2.0};  // standing this long after the person's stop/cancel ends the run
  double trajectory_period_s{0.1};
  double wheels_period_s{0.01};     // wheels.csv: 100 Hz
  std::uint8_t controller_id{127};  // its heartbeat is 0x700 + id
  double heartbeat_timeout_s{0.3};  // no controller heartbeat this long = lost (the drives' limit)
  // Set (by a SIGINT/SIGTERM handler) to end the run at the next step.
  const std::atomic<bool>* stop{nullptr};
  // Tests: the port to use instead of opening `iface` (no interface check;
  // FD when port->fd_enabled()). Not owned.
  hal::CanPort* port{nullptr};
};

struct ChairResult {
  int exit_code{0};  // 0 ran (see summary.arrived), 1 the interface or the job failed, 2 bad input
  std::string error;
  std::string out_dir;
  MissionSummary summary;
  std::string bus_text;  // the printed bus summary
};

// The interface exists, is up, and its MTU (>= 72: CAN FD). ok false with
// the reason ("no such interface ...", "the interface is down ...").
struct InterfaceCheck {
  bool ok{false};
  int mtu{0};
  bool fd{false};
  std::string reason;
};
[[nodiscard]] InterfaceCheck check_can_interface(const std::string& name);

// Checks the interface, loads the inputs, runs until an end condition, writes
// the outputs. Never throws for bad input.
[[nodiscard]] ChairResult run_chair(const ChairOptions& options);

// "X,Y,THETA" (metres, metres, radians); false with why.
[[nodiscard]] bool parse_pose(const std::string& text, sim::Pose2& out, std::string& why);

}  // namespace marca::simrun
