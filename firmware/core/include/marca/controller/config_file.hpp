// The firmware configuration file (YAML): the bus layout (hal::canhal::DeviceLayout)
// and the controller settings (ControllerConfig). docs/deploy.md documents every
// key; firmware/config/default.yaml is the default with all of them.
// Off the real-time path: parsing allocates. Errors read "FILE:LINE:COL: what".
#pragma once

#include <string>
#include <string_view>

#include "marca/controller/controller.hpp"
#include "marca/hal/canhal/device_layout.hpp"

namespace marca::controller {

// What marca-fw runs: the MARCA agents (the product), or the controller core
// alone with the joystick and the safety monitor (chosen on purpose, announced
// at start and in the timing report; never a fallback).
enum class FirmwareMode : std::uint8_t { kJoystick, kMarca };
[[nodiscard]] const char* mode_name(FirmwareMode m) noexcept;

// Where the chair is and what it knows of the building (mode marca). Paths
// are resolved against the configuration file's folder by load_config_file.
struct WorldConfig {
  std::string map_path;     // ROS map_server YAML
  std::string places_path;  // places.yaml (docs/world-format.md)
  std::string start_place;  // a place label (e.g. the charging dock), or empty with start_pose
  bool start_is_pose{false};
  double start_x_m{0.0};
  double start_y_m{0.0};
  double start_theta_rad{0.0};
  std::string where;  // "FILE:LINE:COL" of world.start, for errors found later
  // A restart within this many seconds of the last saved pose (state_dir/last-pose,
  // written every second while localised) starts there instead of at `start`
  // (a watchdog restart mid-corridor); 0 = always `start`.
  std::uint32_t resume_within_s{300};
  // The largest map the team takes (allocated for the map given, once, at start):
  // 2^22 cells = 102 m x 102 m at 5 cm. docs/planner.md lists the memory per size.
  std::uint64_t max_cells{std::uint64_t{1} << 22};
};

// The Planner Agent's thread (mode marca): off the loop, fed over the lanes.
struct PlannerThreadConfig {
  int fifo_priority{0};  // 0 = normal scheduling; 1..98 SCHED_FIFO (keep it below the loop's)
  int cpu{-1};           // -1 = not pinned
  std::uint32_t period_ms{10};
  double cell_m{0.10};  // the planning grid's cell (a multiple of the map's; 0 = the map's)
};

// The Navigational Agent's Smart Selector on the chair.
enum class LearningMode : std::uint8_t { kRule, kFrozen, kOnline };
[[nodiscard]] const char* learning_mode_name(LearningMode m) noexcept;
struct LearningConfig {
  LearningMode mode{LearningMode::kRule};   // rule: the paper's intuitive rule, no table
  std::string state_dir{"/var/lib/marca"};  // holds nav-q-learning.a / .b (crash-safe pair)
  std::uint32_t save_every_min{10};         // online: also saved at the end of each mission
};

// The chair's outline about the axle (the Sentry's footprint, the planner's).
struct ChairOutline {
  double front_m{0.60};
  double rear_m{0.50};
  double width_m{0.70};
};

struct FirmwareConfig {
  hal::canhal::DeviceLayout layout{hal::canhal::DeviceLayout::wheelchair()};
  ControllerConfig controller{};
  FirmwareMode mode{FirmwareMode::kJoystick};
  bool mode_set{false};  // the file said which mode (else the built-in default)
  WorldConfig world{};
  PlannerThreadConfig planner{};
  LearningConfig learning{};
  ChairOutline chair{};
};

// Every key is optional (missing keys keep the defaults; mode marca needs the
// world section); unknown keys, wrong
// types and out-of-range values are errors. The result is validated as a whole
// (layout and controller) before true is returned; out is untouched on error.
[[nodiscard]] bool parse_config(std::string_view text, std::string_view source, FirmwareConfig& out,
                                std::string& error);
// Also resolves world.map and world.places against the file's folder.
[[nodiscard]] bool load_config_file(const std::string& path, FirmwareConfig& out,
                                    std::string& error);

// Cross-checks that need both halves (the controller's wheel limit within the
// drives' limit, the period against the SYNC period). Empty when consistent.
[[nodiscard]] std::string check_consistency(const FirmwareConfig& cfg);

}  // namespace marca::controller
