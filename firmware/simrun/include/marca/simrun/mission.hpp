// The mission runner behind `marca sim`: the unchanged controller
// (controller::Controller on hal::canhal::CanHal) against the emulated devices
// (sim::devices::DeviceSet) on a VirtualBus, the ODE chair and the laser, the
// simulated person, the scenario's faults, and the outputs (trajectory.csv,
// acl.log, summary.json, trajectory.png, optional pcap/candump).
//
// Two modes (docs/sim-runner.md):
//   lockstep (default)  one thread; the simulator owns the clock (rt::SimClock):
//                       each controller cycle sleeps on the SimClock, whose hook
//                       steps the simulator 1 ms at a time up to the next cycle.
//                       Same seed -> byte-identical outputs.
//   real time           the controller on rt::MonotonicClock in its own thread
//                       with the RT setup, the simulator in another stepping in
//                       real time; they meet in a BridgePort (two SPSC rings).
//
// Off the real-time path except where the controller runs: setup allocates.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "marca/agents/learning/nav.hpp"
#include "marca/sim/geometry.hpp"
#include "marca/sim/scenario.hpp"

namespace marca::agents::cas {
class SmartSelector;
}  // namespace marca::agents::cas

namespace marca::simrun {

struct MissionOptions {
  // Either a scenario file, or a map + places (+ start, goal); neither = the
  // default world's mission (sim/scenarios/default.yaml).
  std::string scenario_path;
  std::string map_path;
  std::string places_path;
  std::optional<sim::Pose2> start;
  std::string goal;
  std::optional<std::uint64_t> seed;
  std::optional<double> duration_s;
  bool realtime{false};
  std::string out_dir;  // empty = out/sim-<scenario name>
  std::string pcap_path;
  std::string candump_path;
  bool quiet{false};
  bool plot{true};                  // render trajectory.png with gnuplot when it is there
  double trajectory_period_s{0.1};  // one trajectory.csv row per this much simulated time
  // After a latched stop, the simulated person presses "confirm" (a reset
  // request) once the chair has stood still this long; 0 = never.
  double auto_reset_after_s{2.0};
  // A latched stop the resets do not clear for this long ends the run.
  double stopped_end_s{5.0};
  // After arrival, run on this long (the chair settles) before ending.
  double settle_s{0.5};
  // Progress on stderr: a single updating line on a TTY, else a line every 10 s.
  bool progress{true};
  // The Navigational Agent's Smart Selector; null = the paper's intuitive rule.
  // The caller owns it and may keep it across runs (learning over episodes).
  agents::cas::SmartSelector* nav_selector{nullptr};
  // What the Navigational Agent gives its selector as reward (NavConfig::
  // learner_reward): the full reward, or its cost-to-go form, whose
  // unfinished route the caller pays at the run's end from
  // MissionSummary::remaining_route_m (the experiment does).
  agents::learning::NavLearnerReward nav_learner_reward{agents::learning::NavLearnerReward::kFull};
  // Called once on the loaded, cross-checked scenario before the run (the
  // experiment varies start, goal, people and battery this way). It must keep
  // names valid; the runner re-checks the start pose and the goal.
  std::function<void(sim::ScenarioWorld&)> tweak;
  // Write trajectory.csv / acl.log / summary.json / route.csv (off: only the
  // returned summary, for the experiment's many episodes).
  bool write_files{true};
};

// What the controller did about one injected fault.
struct FaultRecord {
  double at_s{0.0};
  double duration_s{0.0};
  std::string kind;
  std::string target;
  bool stopped{false};        // the controller latched a stop (or the drives stopped on their own)
  double reaction_s{-1.0};    // from the fault to the stop; -1 = none
  double standstill_s{-1.0};  // from the fault to |v| < 0.02 m/s; -1 = never
  std::string reaction;       // the controller's stop reason, or the drives' own reaction
  std::string drive_states;  // the drives' CiA 402 states at standstill (as the emulators see them)
};

struct CollisionRecord {
  double t_s{0.0};
  double x_m{0.0};
  double y_m{0.0};
  std::string kind;
  std::string what;
};

// How well the World Modeller's particle filter tracked the chair: its pose
// estimate against the simulator's true pose, every controller cycle in
// which the estimate was localised (quality not kNotLocalised). `marca chair`
// has no team in its process: samples 0.
struct LocalisationError {
  double max_error_m{0.0};  // position
  double rms_error_m{0.0};
  double max_heading_error_rad{0.0};  // |heading difference|, wrapped to [0, pi]
  std::uint64_t samples{0};
};

// Passing what the map does not have, and the planner's share of the run.
struct NavigationSummary {
  std::uint32_t local_paths{0};   // local planner detours followed
  std::uint32_t excuses{0};       // "excuse me" said
  std::uint32_t excuses_heard{0}; // people who heard it and stepped aside
  std::uint32_t ways_cleared{0};  // the way cleared after an excuse
  std::uint32_t human_offers{0};  // the wheel offered to the occupant when blocked
  std::uint32_t plans{0};         // plans the Planner made
  std::uint32_t blocked_marks{0}; // spots marked for a replan
  double planner_max_ms{0.0};     // the longest planner step (wall clock, lockstep only)
  double planner_total_ms{0.0};
};

struct MissionSummary {
  std::string scenario;
  std::string goal;
  std::string mode;  // "lockstep" | "realtime" | "chair"
  std::uint64_t seed{0};
  bool arrived{false};
  std::string
      stop_reason;  // "arrived" | "duration" | "safety stop: ..." | "controller start failed: ..."
  std::uint64_t collisions{0};
  std::vector<CollisionRecord> collision_events;
  double sim_time_s{0.0};
  double wall_time_s{0.0};
  double distance_m{0.0};
  double min_clearance_m{0.0};
  LocalisationError localisation{};
  NavigationSummary navigation{};
  double path_length_m{0.0};  // the runner's grid path
  std::uint64_t human_interventions{0};
  std::vector<std::pair<std::string, double>> skill_time_s;
  double total_reward{0.0};  // sum of the Navigational reward over the decision steps
  double learner_reward{
      0.0};  // sum of what its selector was given (MissionOptions::nav_learner_reward)
  // The way to the goal left at the end (0 when arrived): the shortest path
  // on the map's grid from the final pose, else the straight line.
  double remaining_route_m{0.0};
  std::uint64_t decisions{0};  // Smart Selector decisions (decision steps)
  std::vector<std::pair<std::string, std::uint64_t>>
      unit_choices;  // per skill unit: decisions that picked it
  std::vector<FaultRecord> faults;
  bool agents_healthy{true};  // no agent overflowed a bounded table (CasAgent::healthy)
  // At the end of the run, over every agent: SKB facts about a task's actions
  // (plan, execute-plan, go-to, open-door, confirm-route, follow-path, stop),
  // running skill units and open conversations. 0 = nothing of the task remains.
  std::uint64_t task_facts_left{0};
  std::uint64_t active_units_left{0};
  std::uint64_t open_conversations_left{0};
  std::uint64_t skb_notes_lost{0};  // SKB journal entries overwritten before acl.log read them
  std::uint64_t cycles{0};
  std::uint64_t safety_stops{0};
  std::string final_safety_reason;
  std::string final_hal_reason;
  double final_x_m{0.0};
  double final_y_m{0.0};
  double final_theta_rad{0.0};
  double final_speed_mps{0.0};
  double battery_soc_pct{0.0};
  std::string timing_text;  // the executive's timing report (real-time mode)
  std::string timing_json;
  std::string chair_json;  // `marca chair`: its interface, mission start, controller heartbeat (a
                           // JSON object)
};

struct MissionResult {
  int exit_code{0};  // 0 ran (see summary.arrived), 1 the job failed, 2 bad input
  std::string error;
  std::string out_dir;
  MissionSummary summary;
};

// Loads, runs, writes the outputs. Never throws for bad input.
[[nodiscard]] MissionResult run_mission(const MissionOptions& options);

// The repository's sim/ folder: next to the executable's build tree
// (<repo>/build/<preset>/bin/marca), else the source dir compiled in.
[[nodiscard]] std::string find_sim_dir();
[[nodiscard]] std::string find_toolchain_dir();

}  // namespace marca::simrun
