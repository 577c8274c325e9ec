// Person: the simulated person in the chair, on the far side of the human
// channel. Answers the controller's prompts through the user-input module
// after a reaction delay, drives the joystick toward the goal when asked to
// guide, opens doors and calls elevators through callbacks the simulator wires
// to its world, confirms or picks routes with a simple preference, tires with
// effort and recovers at rest, and says the scenario's scripted commands at
// their times. Deterministic given the seed. Simulator-side code: it may
// allocate (std::function, std::vector) but only at setup.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "marca/hal/hmi/hmi.hpp"
#include "marca/sim/devices/user_input.hpp"
#include "marca/sim/geometry.hpp"
#include "marca/sim/places.hpp"
#include "marca/sim/scenario.hpp"

namespace marca::sim::human {

// Fatigue F in [0, 1] (docs/sim-devices.md "The person"):
//   dF/dt = effort_rate * e * (1 - F) - (1 - e) * F / recovery_tau_s
// with e in [0, 1] the joystick deflection; each answered prompt adds
// prompt_cost * (1 - F), each door opened or elevator called door_cost * (1 - F).
struct FatigueConfig {
  double initial{0.0};
  double effort_rate_per_s{1.0 / 120.0};  // full deflection: F ~ 0.63 after two minutes
  double recovery_tau_s{300.0};            // at rest F falls to 37 % in five minutes
  double prompt_cost{0.02};
  double door_cost{0.05};
  double unable_above{0.9};   // too tired: guide / door prompts answered "unable"
  double slowdown{1.0};       // reaction delay x (1 + slowdown * F)
  double noise_gain{2.0};     // joystick noise x (1 + noise_gain * F)
};

struct ScriptedCommand {
  double at_s{0.0};
  hal::hmi::UserCommandKind kind{hal::hmi::UserCommandKind::kStop};
  std::uint16_t place{hal::hmi::kNoPlace};  // kGoTo: index into the places file
  std::string text;                          // what the person said (logs)
};

struct PersonConfig {
  std::uint64_t seed{1};
  double reaction_min_s{0.3};
  double reaction_max_s{0.6};
  double door_min_s{2.0};        // from "ack" to the door open
  double door_max_s{4.0};
  double elevator_s{3.0};
  double control_period_s{0.1};  // how often the person corrects the joystick
  double joystick_noise{0.05};   // std dev added to each axis, per correction
  double max_forward{0.8};       // joystick y while driving straight
  double turn_gain{1.5};         // joystick x per radian of heading error
  double slow_radius_m{1.0};     // y scales down within this distance of the goal
  double turn_on_spot_rad{0.5};  // heading error above which the person turns without driving on
  double waypoint_radius_m{0.3};
  double goal_tolerance_m{0.4};
  double confirm_probability{1.0};       // confirm-route answered ack (else refused)
  double prefer_first_route_probability{0.8};  // pick route 0 (the planner's best) ...
  // Alerts: when the chair comes closer than alert_distance_m to an obstacle
  // (set_clearance_m) while moving, the person presses the joystick's stop
  // button for alert_press_s after a reaction delay; re-armed beyond
  // alert_distance_m + alert_rearm_m. Tired people alert more: the distance
  // grows by (1 + F). alert_distance_m = 0 turns alerts off.
  double alert_distance_m{0.5};
  double alert_rearm_m{0.3};
  double alert_press_s{0.5};
  // The button an alert presses: the stop button (the person wants the chair
  // to stop: the controller ends the mission), or the horn (a warning the
  // Sentry counts as an alert, the chair goes on).
  std::uint16_t alert_button{hal::kButtonStop};
  FatigueConfig fatigue{};
  std::vector<ScriptedCommand> commands;  // sorted by at_s (the constructor sorts)
};

// Place/door indices as both sides of the channel number them.
[[nodiscard]] std::optional<std::uint16_t> place_index(const Places& places, const std::string& name);
[[nodiscard]] std::optional<std::uint16_t> door_index(const Places& places, const std::string& name);
// The scenario's commands as the person says them; unknown places are an
// error naming the scenario line.
struct CommandsResult {
  std::vector<ScriptedCommand> commands;
  std::string error;  // empty = ok
};
[[nodiscard]] CommandsResult commands_from_scenario(const Scenario& scenario, const Places& places);

struct PersonCounters {
  std::uint32_t prompts_seen{0};
  std::uint32_t replies_sent{0};
  std::uint32_t replies_refused_by_module{0};  // outbox full: retried
  std::uint32_t commands_sent{0};
  std::uint32_t doors_opened{0};
  std::uint32_t doors_failed{0};
  std::uint32_t guides_done{0};
  std::uint32_t guides_unable{0};
  std::uint32_t alerts{0};               // stop-button presses on a close obstacle
  std::uint32_t joystick_actuations{0};  // neutral -> deflected transitions
  double joystick_time_s{0.0};           // time spent with the stick deflected
};

class Person {
 public:
  using DoorOpener = std::function<bool(std::uint16_t door_index)>;
  using ElevatorCaller = std::function<bool(std::uint16_t place_index)>;

  Person(const PersonConfig& cfg, devices::UserInputEmulator& module);

  // The places file (for guide goals by index); optional when set_guide_path is used.
  void set_places(const Places* places) noexcept { places_ = places; }
  void set_door_opener(DoorOpener f) { door_opener_ = std::move(f); }
  // What the chair's speaker says (info prompts), heard by whoever is near at
  // once: the simulator lets people in the way step aside on "excuse me".
  using Announcer = std::function<void(std::uint16_t message)>;
  void set_announcer(Announcer f) { announcer_ = std::move(f); }
  void set_elevator_caller(ElevatorCaller f) { elevator_caller_ = std::move(f); }
  // The chair's pose in the map frame, as the person sees it (each step).
  void set_pose(const Pose2& p) noexcept { pose_ = p; }
  // The chair's clearance to the nearest obstacle and its speed (for alerts);
  // without calls the person never alerts.
  void set_clearance_m(double clearance_m, double speed_mps) noexcept {
    clearance_m_ = clearance_m;
    speed_mps_ = speed_mps;
  }
  // Waypoints for the current guide prompt (the simulator's path to the
  // goal); without them the person heads straight for the place's pose.
  void set_guide_path(std::vector<Point2> waypoints);

  // Reads prompts from the module, runs the person, writes the joystick and
  // the replies/commands into the module. Call before the module's step().
  void step(std::int64_t now_ns);

  [[nodiscard]] double fatigue() const noexcept { return fatigue_; }
  [[nodiscard]] bool guiding() const noexcept { return task_.active && task_.prompt.kind == hal::hmi::PromptKind::kGuide; }
  [[nodiscard]] bool busy() const noexcept { return task_.active; }
  // The prompt being worked on: its kind and parameter (a place or door index).
  [[nodiscard]] std::uint16_t task_param() const noexcept { return task_.prompt.param; }
  // Guiding suspended by the person's own "stop" until "resume".
  [[nodiscard]] bool paused() const noexcept { return paused_; }
  [[nodiscard]] const hal::JoystickState& joystick() const noexcept { return stick_; }
  [[nodiscard]] const PersonCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const PersonConfig& config() const noexcept { return cfg_; }
  // The last reply handed to the module (tests, logs).
  [[nodiscard]] const std::optional<hal::hmi::Reply>& last_reply() const noexcept { return last_reply_; }
  [[nodiscard]] std::int64_t last_reply_ns() const noexcept { return last_reply_ns_; }

 private:
  struct Noticed {
    hal::hmi::Prompt prompt{};
    std::int64_t at_ns{0};  // when the person reacts to it
  };
  struct Task {
    bool active{false};
    hal::hmi::Prompt prompt{};
    std::int64_t started_ns{0};
    std::int64_t action_due_ns{0};  // door/elevator: when the action completes
    std::size_t waypoint{0};
  };
  static constexpr std::size_t kMaxNoticed = 8;
  static constexpr std::size_t kMaxOutbox = 8;

  double uniform() noexcept;  // [0, 1)
  double gaussian() noexcept;
  double reaction_s() noexcept;
  void react(const hal::hmi::Prompt& p, std::int64_t now_ns);
  void send_reply(std::uint16_t seq, hal::hmi::ReplyKind kind, std::uint8_t choice, std::int64_t now_ns);
  void finish_task(hal::hmi::ReplyKind kind, std::int64_t now_ns);
  void drive(std::int64_t now_ns);
  void update_fatigue(double dt_s) noexcept;
  void update_alert(std::int64_t now_ns);
  void add_effort(double cost) noexcept { fatigue_ += cost * (1.0 - fatigue_); }
  [[nodiscard]] std::optional<Point2> guide_target();

  PersonConfig cfg_;
  devices::UserInputEmulator& module_;
  const Places* places_{nullptr};
  DoorOpener door_opener_;
  Announcer announcer_;
  ElevatorCaller elevator_caller_;
  Pose2 pose_{};
  std::vector<Point2> path_;
  std::uint64_t rng_;
  double fatigue_;
  std::array<Noticed, kMaxNoticed> noticed_{};
  std::size_t noticed_count_{0};
  std::array<hal::hmi::Reply, kMaxOutbox> outbox_{};
  std::size_t outbox_count_{0};
  Task task_{};
  std::size_t next_command_{0};
  hal::JoystickState stick_{};
  double noise_x_{0.0};
  double noise_y_{0.0};
  bool deflected_{false};
  bool paused_{false};
  double clearance_m_{1e9};
  double speed_mps_{0.0};
  bool alert_armed_{true};
  std::int64_t alert_press_ns_{0};    // when the press starts (after the reaction)
  std::int64_t alert_release_ns_{0};  // 0 = no press pending
  bool alert_counted_{false};
  bool alert_pressing_{false};
  bool stepped_{false};
  std::int64_t last_ns_{0};
  std::int64_t next_control_ns_{0};
  std::optional<hal::hmi::Reply> last_reply_;
  std::int64_t last_reply_ns_{0};
  PersonCounters counters_{};
};

}  // namespace marca::sim::human
