// Scenario files: one reproducible run of the simulator. World (map, places),
// start, goal, seed, the human's commands, people, door events and the
// faults to inject, all with times. Loaded into typed structs; the effects are
// applied by the simulator and the device emulators.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "marca/sim/geometry.hpp"
#include "marca/sim/map.hpp"
#include "marca/sim/places.hpp"
#include "marca/sim/result.hpp"

namespace marca::sim {

enum class CommandKind : std::uint8_t { kGoTo, kStop, kCancel };

struct UserCommand {
  double at_s{0.0};
  std::string text;    // what the person said, verbatim ("go to Ana's office")
  CommandKind kind{CommandKind::kStop};
  std::string target;  // kGoTo: the place label
  int line{0};
};

struct PersonScript {
  std::string name;
  double start_s{0.0};    // stands at path[0] until then
  double speed_mps{1.0};
  double radius_m{0.25};
  bool loop{false};       // back to path[0] after the end (else stays at the end)
  // Waits while its next step would bring it within 0.3 m of the chair's
  // footprint, as people do for a wheelchair (scenario files: default true;
  // false walks through whatever is there, for collision tests).
  bool yields{false};
  std::vector<Point2> path;
  int line{0};
};

// A static object the map does not know (a cart left in a doorway, a box in a
// corridor): an axis-aligned box in the map frame, 1 m tall, there from
// from_s until until_s (the world's clock, like door events and people). The
// laser sees it and the chair collides with it; the map (so the planner, the
// localiser's likelihood field and the people's idea of the walls) does not
// have it.
struct StaticObstacle {
  std::string name;
  Point2 min{};  // [x0, y0]
  Point2 max{};  // [x1, y1]: x1 > x0, y1 > y0
  double from_s{0.0};
  double until_s{std::numeric_limits<double>::infinity()};  // default: never goes
  int line{0};
  // Within [from_s, until_s), to the world's step tolerance.
  [[nodiscard]] bool present_at(double t_s) const {
    return t_s + 1e-9 >= from_s && t_s + 1e-9 < until_s;
  }
};

// The simulated chair's outline in its own frame (origin at the midpoint of
// the drive axle, x forward): ChairParams' defaults (world.hpp), and the
// footprint check_start_clear_of_obstacles() keeps free at the start.
struct ChairFootprint {
  double front_m{0.60};
  double rear_m{0.50};
  double width_m{0.70};
};

struct DoorEvent {
  double at_s{0.0};
  std::string door;
  DoorState state{DoorState::kOpen};  // e.g. a person opens the critical door
  int line{0};
};

enum class FaultKind : std::uint8_t {
  kDriveFault,           // the drive goes to Fault with an EMCY
  kDriveHeartbeatLost,   // the drive stops sending heartbeats (and PDOs)
  kLaserStale,           // no more scans
  kLaserStuck,           // the same scan repeated
  kLaserGarbage,         // scans with random ranges / bad frames
  kBmsCritical,          // state of charge forced to a critical level
  kBusOff,               // the CAN controller goes bus-off
  kFrameCorruption,      // a fraction of frames corrupted
  kFrameDelay,           // frames delayed
  kControllerFreeze,     // the controller's loop does not run for a while
};

enum class FaultTarget : std::uint8_t { kNone, kLeftDrive, kRightDrive, kBothDrives, kLaser, kBms, kBus, kController };

struct FaultInjection {
  double at_s{0.0};
  double duration_s{0.0};  // 0 = until the end of the run
  FaultKind kind{FaultKind::kDriveFault};
  FaultTarget target{FaultTarget::kNone};
  std::uint16_t emcy_code{0};  // kDriveFault: the EMCY error code (CiA 402, e.g. 0x2310 overcurrent)
  double probability{0.0};     // kFrameCorruption: fraction of frames, 0..1
  double delay_ms{0.0};        // kFrameDelay
  double soc_pct{0.0};         // kBmsCritical: the state of charge it drops to
  int line{0};
};

struct Scenario {
  std::string file;
  std::string name;
  std::string description;
  std::string map_path;     // resolved against the scenario file's folder
  std::string places_path;  // resolved likewise
  Pose2 start{};
  std::string start_place;  // set when 'start' named a place
  std::string goal;         // place label; empty = none
  int start_line{0};
  int goal_line{0};
  std::uint64_t seed{1};
  double duration_s{60.0};
  double battery_soc_pct{100.0};
  // The occupant's fatigue when the run starts, 0 (rested) .. 1 (exhausted):
  // sim::human::FatigueConfig::initial. A tired person alerts at a larger
  // distance and is slower (docs/world-format.md).
  double occupant_fatigue{0.0};
  std::vector<UserCommand> commands;
  std::vector<PersonScript> people;
  std::vector<DoorEvent> door_events;
  std::vector<FaultInjection> faults;
  std::vector<StaticObstacle> obstacles;
};

[[nodiscard]] const char* to_string(FaultKind k);
[[nodiscard]] const char* to_string(CommandKind k);

// Parses the scenario file alone (syntax, types, ranges, times within the duration).
Result<Scenario> load_scenario(const std::string& path);

// Checks the cross-references against the scenario's places (goal, go-to
// targets, start place, door events name doors). Fills `start` from the
// start place when one was named, then checks the obstacles against it
// (check_start_clear_of_obstacles).
std::optional<LoadError> resolve_scenario(Scenario& scenario, const Places& places);

// An error at the obstacle's line when one overlaps the chair's footprint at
// `scenario.start` (whenever it is there: the chair may still stand at the
// start when it comes). load_scenario checks a start pose, resolve_scenario
// a start place; hosts that move the start (marca sim's --start, the
// experiment's variants) call it again.
std::optional<LoadError> check_start_clear_of_obstacles(const Scenario& scenario,
                                                        const ChairFootprint& chair = {});

// Parses "go to <place>", "stop", "cancel" (case-insensitive keywords, the
// place name kept verbatim). False when the text is none of these.
bool parse_command_text(const std::string& text, CommandKind& kind, std::string& target);

// Everything a run needs, loaded and cross-checked.
struct ScenarioWorld {
  Scenario scenario;
  Map map;
  Places places;
};

// Loads the scenario, its map and places, and checks them together: places
// against the map, names (resolve_scenario), the start pose and every
// person's path on free cells of the map, every obstacle inside the map.
Result<ScenarioWorld> load_scenario_world(const std::string& scenario_path, const MapLoadOptions& options = {});

}  // namespace marca::sim
