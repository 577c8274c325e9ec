// The simulator side of a run, shared by `marca sim` (mission.cpp: the
// controller in the same process) and `marca chair` (chair.cpp: the controller
// is another process on a SocketCAN interface): the scenario's inputs, the
// ODE world, the laser, the five device emulators on a VirtualBus and the
// simulated person, stepped 1 ms at a time (SimSide::step_ms); the capture
// files; and the bookkeeping that only needs the world: fault reactions as the
// drives show them, the goal check, the world's figures in the summary, the
// skill time, progress on stderr and trajectory.png.
//
// Setup allocates; step_ms() and the per-step bookkeeping do not (once the
// first step has sized the fault watch).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "marca/hal/can/capture.hpp"
#include "marca/hal/can/virtual_bus.hpp"
#include "marca/hal/sensor_snapshot.hpp"
#include "marca/sim/devices/device_set.hpp"
#include "marca/sim/human/person.hpp"
#include "marca/sim/laser.hpp"
#include "marca/sim/scenario.hpp"
#include "marca/sim/world.hpp"
#include "marca/simrun/bridge_port.hpp"
#include "marca/simrun/mission.hpp"
#include "marca/simrun/outputs.hpp"

namespace marca::simrun {

inline constexpr std::int64_t kMsNs = 1'000'000;
inline constexpr double kStandstillMps = 0.02;  // below this the chair stands

[[nodiscard]] inline std::int64_t to_ns(double s) {
  return static_cast<std::int64_t>(std::llround(s * 1e9));
}
[[nodiscard]] inline double to_s(std::int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}

// ---------------------------------------------------------------------------
// Inputs: the scenario (or map + places + start), checked.

struct Inputs {
  sim::Scenario scenario;
  sim::Map map;
  sim::Places places;
};

// Loads and cross-checks what `o` names (scenario_path or map_path/places_path,
// start, goal, seed, duration_s, tweak); false with the reason (file:line
// where the loaders give it). Neither a scenario nor a map: the default world.
[[nodiscard]] bool load_inputs(const MissionOptions& o, Inputs& in, std::string& error);

// ---------------------------------------------------------------------------
// The pieces of the simulator side.

// The chair's ODE wheel as the drive emulator's plant. Power stage off holds
// the wheel at zero (a power chair's electromagnetic parking brake engages
// when the drive is disabled) rather than letting it coast.
class OdeWheel final : public sim::devices::WheelPlant {
 public:
  OdeWheel(sim::World& w, std::size_t i) : world_(w), i_(i) {}
  void set_velocity_rad_s(double rad_s) override { world_.set_wheel_velocity(i_, rad_s); }
  void set_power_stage(bool on) override {
    if (!on) world_.set_wheel_velocity(i_, 0.0);
  }
  [[nodiscard]] double wheel_angle_rad() const override {
    return world_.wheel_state(i_).position_rad;
  }
  [[nodiscard]] double wheel_velocity_rad_s() const override {
    return world_.wheel_state(i_).velocity_rad_s;
  }

 private:
  sim::World& world_;
  std::size_t i_;
};

// Writes every recorded frame to the capture files (--pcap, --candump),
// stamped with the time the recorder is given.
class CaptureSink final : public FrameRecorder {
 public:
  // `iface` names the interface in the candump lines.
  bool open(const std::string& pcap, const std::string& candump, std::string& error,
            const std::string& iface = "vcan0");
  [[nodiscard]] bool active() const { return pcap_ || candump_; }
  void record(const hal::CanFrame& f, std::int64_t now_ns) override;

 private:
  std::unique_ptr<std::ofstream> pcap_file_;
  std::unique_ptr<std::ofstream> candump_file_;
  std::unique_ptr<hal::can::PcapWriter> pcap_;
  std::unique_ptr<hal::can::CandumpWriter> candump_;
};

struct SimSideOptions {
  // The laser's classic-CAN profile (136 beams, 8-byte frames) instead of the
  // default CAN FD one (541 beams): for a classic bus. The ray caster casts
  // the same beams.
  bool classic_laser{false};
};

// Everything but the controller, stepped 1 ms at a time. The controller's
// side of the bus is `controller_node` (the first node attached): the
// controller's own port in lockstep, a BridgePort's pump in real time, the
// SocketCAN gateway in `marca chair`.
struct SimSide {
  SimSide(const Inputs& in, std::uint64_t seed, const SimSideOptions& opt = {});

  // One millisecond: devices read what the bus delivered and answer, the
  // person acts, the laser casts when due, the BMS integrates, physics steps.
  void step_ms();

  // The scenario's faults into the device set's schedule. Their times count
  // from the mission start t0_ns (bus time); the DeviceSet counts bus time
  // from power-on. kControllerFreeze is the host's (left out here).
  void schedule_faults(const std::vector<sim::FaultInjection>& faults, std::int64_t t0_ns);

  // The person's clock: from now on Person::step sees bus time less `epoch_ns`
  // (the scripted commands' times count from it). Until this is called in a
  // host that sets person_active = false, the person does nothing.
  void start_person(std::int64_t epoch_ns) noexcept {
    person_epoch_ns = epoch_ns;
    person_active = true;
  }

  // The nearest return of the last scan the laser cast (0 before the first).
  [[nodiscard]] double last_scan_min_range_m() const noexcept;
  // The chair's true pose and twist as a trajectory.csv row.
  [[nodiscard]] TrajectoryRow row(double t_s, std::string_view skill, double min_range_m) const;

  static sim::LaserParams laser_params(std::uint64_t seed, const SimSideOptions& opt);
  static sim::devices::DeviceSetConfig device_config(const sim::Scenario& sc, std::uint64_t seed,
                                                     const SimSideOptions& opt);
  static sim::human::PersonConfig person_config(const Inputs& in, std::uint64_t seed);

  sim::World world;
  sim::Laser laser;
  hal::can::VirtualBus bus;
  hal::can::VirtualBus::Node* controller_node;
  OdeWheel left;
  OdeWheel right;
  sim::devices::DeviceSet devices;
  sim::human::Person person;
  hal::LaserScan scan{};
  std::int64_t now_ns{0};
  bool hold_deadman{true};
  bool person_active{true};
  std::int64_t person_epoch_ns{0};
  double distance_m{0.0};
};

// "left <state>, right <state>": the drives' CiA 402 states as the emulators see them.
[[nodiscard]] std::string drive_states(sim::devices::DeviceSet& d);
// True when a drive is not in Operation enabled (stopped by itself or by the controller).
[[nodiscard]] bool drive_stopped_itself(sim::devices::DeviceSet& d);
[[nodiscard]] const char* target_name(sim::FaultTarget t);

// ---------------------------------------------------------------------------
// Bookkeeping from the world.

// What the host knows of the controller for the fault records (nothing in
// real time and in `marca chair`: the records then show the drives' own reaction).
struct CtlView {
  bool stopped{false};
  std::string_view reason;
  std::uint64_t stops{0};  // latches so far
};

// Per fault: whether and when the chair stopped, and its standstill.
class FaultBook {
 public:
  // The scenario's faults as records (appended to `records`: the summary's list).
  static void add_records(const std::vector<sim::FaultInjection>& faults,
                          std::vector<FaultRecord>& records);
  // Called every step (or cycle) with the mission time: the controller's
  // latched stop, or (freeze, heartbeat loss) the drives' own quick stop; then
  // standstill.
  void observe(double t_s, const CtlView& ctl, SimSide& sim, std::vector<FaultRecord>& records);
  // Only notes the state of the faults due by t_s that are not yet watched:
  // called before the step that applies them (a drive fault takes the drive
  // out of Operation enabled within that very step).
  void arm(double t_s, const CtlView& ctl, SimSide& sim, const std::vector<FaultRecord>& records);
  // At the end: the reason of the faults nothing reacted to.
  void finish(std::vector<FaultRecord>& records) const;

 private:
  // The state when a fault began, so a reaction is a new stop, not one still
  // held from an earlier fault.
  struct Watch {
    bool armed{false};
    std::uint64_t stops_at_begin{0};
    bool drives_enabled_at_begin{false};
    bool stopped_at_begin{false};
  };
  std::vector<Watch> watch_;
};

// The distance from `p` to the scenario's goal place and the arrival
// tolerance (the place's radius, at least 0.3 m); both 0 without a goal.
void goal_distance(const Inputs& in, sim::Pose2 p, double& distance_m, double& tolerance_m);

// The way from `from` to the mission's goal that the run left undriven: the
// shortest grid path on the map (doors are open on the map; a chair inside
// a wall's inflation still finds one with the small radius), else the
// straight line. 0 without a goal.
[[nodiscard]] double route_left(const Inputs& in, const sim::DistanceField& field,
                                sim::Point2 from);

// The world's figures at the end of a run into `s`: sim_time_s (from t0_ns to
// end_ns), collisions (times from t0_ns), distance, clearance, the person's
// interventions, the final pose and speed, the battery.
void fill_world_summary(SimSide& sim, std::int64_t t0_ns, std::int64_t end_ns, MissionSummary& s);

// Adds dt to the skill's time (a new entry the first time a skill is seen).
void add_skill_time(MissionSummary& s, std::string_view skill, double dt);

// Progress on stderr: a single updating line on a TTY (every 0.5 s), else a
// line every 10 s; nothing when disabled.
class Progress {
 public:
  Progress(bool enabled, const char* tag) : enabled_(enabled), tag_(tag) {}
  // True when update() at t_s would print (the caller builds `extra` only then).
  [[nodiscard]] bool due(double t_s) const noexcept { return enabled_ && t_s >= next_s_; }
  void update(double t_s, double duration_s, SimSide& sim, const char* extra = "");
  // Ends the updating line (a TTY) so that another message can follow.
  void break_line();
  void end();

 private:
  bool enabled_;
  const char* tag_;
  int tty_{-1};
  bool open_{false};  // a TTY line without its newline
  double next_s_{0.0};
};

// trajectory.png from <out_dir>/trajectory.csv (skills in first-seen order
// of s.skill_time_s); prints why there is none unless quiet.
void render_trajectory(const Inputs& in, const MissionSummary& s, const std::string& out_dir,
                       bool quiet, const char* tool);

}  // namespace marca::simrun
