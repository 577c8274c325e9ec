// The simulator side shared by `marca sim` and `marca chair` (sim_side.hpp):
// the inputs, the 1 ms step, the capture files and the world's bookkeeping.
#include "marca/simrun/sim_side.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "marca/hal/canopen/protocol.hpp"
#include "marca/hal/devices/laser.hpp"
#include "marca/simrun/grid_path.hpp"

namespace marca::simrun {

namespace fs = std::filesystem;
using sim::FaultKind;
using sim::FaultTarget;
using PowerState = hal::canopen::cia402::PowerState;

namespace {

constexpr std::int64_t kPersonWatchNs = 10 * kMsNs;  // how often the occupant looks at the walkers

bool point_free(const sim::OccupancyGrid& g, sim::Point2 p) {
  int ix = 0, iy = 0;
  return g.world_to_cell(p, ix, iy) && !g.blocking(ix, iy);
}

std::string fmt_pose(sim::Pose2 p) {
  char b[96];
  std::snprintf(b, sizeof b, "(%.2f, %.2f, %.2f)", p.x_m, p.y_m, p.theta_rad);
  return b;
}

}  // namespace

// ---------------------------------------------------------------------------
// Inputs

bool load_inputs(const MissionOptions& o, Inputs& in, std::string& error) {
  std::string scenario_path = o.scenario_path;
  if (scenario_path.empty() && o.map_path.empty()) {
    const std::string dir = find_sim_dir();
    if (dir.empty()) {
      error =
          "cannot find the repository's sim/ folder (for sim/scenarios/default.yaml); pass "
          "--scenario";
      return false;
    }
    scenario_path = dir + "/scenarios/default.yaml";
  }
  if (!scenario_path.empty()) {
    if (!o.map_path.empty() || !o.places_path.empty()) {
      error = "--scenario and --map/--places are exclusive (the scenario names its map)";
      return false;
    }
    auto r = sim::load_scenario_world(scenario_path);
    if (!r) {
      error = r.error().message();
      return false;
    }
    in.scenario = std::move(r->scenario);
    in.map = std::move(r->map);
    in.places = std::move(r->places);
  } else {
    auto m = sim::load_map(o.map_path);
    if (!m) {
      error = m.error().message();
      return false;
    }
    in.map = std::move(*m);
    std::string places = o.places_path;
    if (places.empty()) {
      places = (fs::path(o.map_path).parent_path() / "places.yaml").string();
      if (!fs::exists(places)) {
        error = "--places is needed (no places.yaml next to " + o.map_path + ")";
        return false;
      }
    }
    auto p = sim::load_places(places);
    if (!p) {
      error = p.error().message();
      return false;
    }
    in.places = std::move(*p);
    if (auto e = sim::check_places_against_map(in.places, in.map.grid)) {
      error = e->message();
      return false;
    }
    in.scenario.file = o.map_path;
    in.scenario.name = fs::path(o.map_path).stem().string();
    in.scenario.map_path = o.map_path;
    in.scenario.places_path = places;
    if (!o.start) {
      error = "--start X,Y,THETA is needed with --map";
      return false;
    }
    in.scenario.duration_s = 240.0;
  }
  sim::Scenario& sc = in.scenario;
  if (o.start) sc.start = *o.start;
  if (!o.goal.empty()) {
    sc.goal = o.goal;
    sc.commands.clear();
  }
  if (o.seed) sc.seed = *o.seed;
  if (o.duration_s) {
    if (!(*o.duration_s > 0.0) || *o.duration_s > 86400.0) {
      error = "--duration must be in (0, 86400] s";
      return false;
    }
    sc.duration_s = *o.duration_s;
  }
  if (o.tweak) {
    // The caller's variant of the world (the experiment's start, goal, people,
    // battery); everything below checks it again.
    sim::ScenarioWorld w{std::move(in.scenario), std::move(in.map), std::move(in.places)};
    o.tweak(w);
    in.scenario = std::move(w.scenario);
    in.map = std::move(w.map);
    in.places = std::move(w.places);
  }
  if (!sc.goal.empty() && in.places.find_place(sc.goal) == nullptr) {
    error = "unknown place label \"" + sc.goal + "\" (not in " + in.places.file + ")";
    return false;
  }
  for (const sim::UserCommand& c : sc.commands) {
    if (c.kind == sim::CommandKind::kGoTo && in.places.find_place(c.target) == nullptr) {
      error = sc.file + ":" + std::to_string(c.line) + ": unknown place label \"" + c.target + "\"";
      return false;
    }
  }
  if (!point_free(in.map.grid, {sc.start.x_m, sc.start.y_m})) {
    error = "start pose " + fmt_pose(sc.start) + " is inside a wall or off the map " +
            in.map.info.image_path;
    return false;
  }
  // Without a spoken command the mission starts at once toward the goal.
  const bool has_goto =
      std::any_of(sc.commands.begin(), sc.commands.end(),
                  [](const sim::UserCommand& c) { return c.kind == sim::CommandKind::kGoTo; });
  if (!has_goto && !sc.goal.empty()) {
    sim::UserCommand c;
    c.at_s = 0.5;
    c.text = "go to " + sc.goal;
    c.kind = sim::CommandKind::kGoTo;
    c.target = sc.goal;
    sc.commands.push_back(c);
  }
  if (sc.goal.empty()) {
    for (const sim::UserCommand& c : sc.commands) {
      if (c.kind == sim::CommandKind::kGoTo) sc.goal = c.target;
    }
  }
  return true;
}

// ---------------------------------------------------------------------------
// Capture files

bool CaptureSink::open(const std::string& pcap, const std::string& candump, std::string& error,
                       const std::string& iface) {
  if (!pcap.empty()) {
    pcap_file_ = std::make_unique<std::ofstream>(pcap, std::ios::binary);
    if (!*pcap_file_) {
      error = "cannot write " + pcap;
      return false;
    }
    pcap_ = std::make_unique<hal::can::PcapWriter>(*pcap_file_);
  }
  if (!candump.empty()) {
    candump_file_ = std::make_unique<std::ofstream>(candump);
    if (!*candump_file_) {
      error = "cannot write " + candump;
      return false;
    }
    candump_ = std::make_unique<hal::can::CandumpWriter>(*candump_file_, iface);
  }
  return true;
}

void CaptureSink::record(const hal::CanFrame& f, std::int64_t now_ns) {
  hal::CanFrame g = f;
  g.timestamp_ns = now_ns;
  if (pcap_) (void)pcap_->write(g);
  if (candump_) (void)candump_->write(g);
}

// ---------------------------------------------------------------------------
// The simulator side

SimSide::SimSide(const Inputs& in, std::uint64_t seed, const SimSideOptions& opt)
    : world(in.map, &in.places),
      laser(laser_params(seed, opt)),
      bus(seed * 2654435761u + 1u),
      controller_node(bus.attach()),
      left(world, 0),
      right(world, 1),
      devices(bus, left, right, device_config(in.scenario, seed, opt)),
      person(person_config(in, seed), devices.user_input()) {
  world.apply_scenario(in.scenario);
  devices.set_controller_node(controller_node);
  person.set_places(&in.places);
  person.set_door_opener([this, &in](std::uint16_t door) {
    return door < in.places.doors.size() && world.open_door(in.places.doors[door].name);
  });
  // The chair's speaker is heard by people nearby, not only by the occupant.
  person.set_announcer([this](std::uint16_t message) {
    if (message == hal::hmi::kInfoExcuseMe) (void)world.excuse_me();
  });
}

sim::LaserParams SimSide::laser_params(std::uint64_t seed, const SimSideOptions& opt) {
  sim::LaserParams p;
  p.seed = seed;
  if (opt.classic_laser) p.beam_count = hal::devices::LaserConfig::nominal_classic().beam_count;
  return p;
}

sim::devices::DeviceSetConfig SimSide::device_config(const sim::Scenario& sc, std::uint64_t seed,
                                                     const SimSideOptions& opt) {
  sim::devices::DeviceSetConfig c = sim::devices::DeviceSetConfig::wheelchair();
  c.bms.battery.initial_soc_pct = sc.battery_soc_pct;
  c.laser.seed = seed ^ 0x9E3779B97F4A7C15ull;
  if (opt.classic_laser) {
    const std::uint8_t node = c.laser.laser.node;
    c.laser.laser = hal::devices::LaserConfig::nominal_classic();
    c.laser.laser.node = node;
  }
  return c;
}

sim::human::PersonConfig SimSide::person_config(const Inputs& in, std::uint64_t seed) {
  sim::human::PersonConfig c;
  c.seed = seed;
  c.fatigue.initial = in.scenario.occupant_fatigue;
  c.alert_button = hal::kButtonHorn;  // a warning to a walker, not the mission's end
  auto cmds = sim::human::commands_from_scenario(in.scenario, in.places);
  if (cmds.error.empty()) c.commands = std::move(cmds.commands);
  return c;
}

void SimSide::step_ms() {
  now_ns += kMsNs;
  bus.step(now_ns);  // the controller's frames of the last cycle reach the devices
  person.set_pose(world.pose());
  // The occupant watches the walkers (not the walls they know): a walker
  // the chair closes in on makes them sound the horn (an alert the Sentry
  // counts), the sooner the more tired they are (docs/sim-devices.md, "Alerts").
  if (now_ns % kPersonWatchNs == 0)
    person.set_clearance_m(world.people_clearance_m(), world.twist().vx_mps);
  if (person_active) person.step(now_ns - person_epoch_ns);
  if (hold_deadman) {
    // The occupant keeps the enable switch pressed during an autonomous
    // mission (the controller holds the chair when it is released).
    hal::JoystickState js = devices.user_input().joystick();
    js.deadman = true;
    devices.user_input().set_joystick(js);
  }
  devices.bms().set_motor_power_w(world.motor_power_w());
  if (devices.laser().scan_due(now_ns)) {
    laser.scan(world, now_ns, scan);
    (void)devices.laser().publish(scan, now_ns);
  }
  devices.step(now_ns);
  bus.step(now_ns);  // the devices' answers reach the controller's node
  world.step(0.001);
  // Integrated speed, not summed pose deltas: the contact solver's
  // sub-millimetre jitter would add up to metres over a mission.
  distance_m += std::fabs(world.twist().vx_mps) * 0.001;
}

void SimSide::schedule_faults(const std::vector<sim::FaultInjection>& faults, std::int64_t t0_ns) {
  std::vector<sim::FaultInjection> shifted = faults;
  for (sim::FaultInjection& f : shifted) f.at_s += to_s(t0_ns);
  (void)devices.schedule(shifted);
}

double SimSide::last_scan_min_range_m() const noexcept {
  double m = static_cast<double>(scan.range_max_m);
  for (std::size_t i = 0; i < scan.beam_count && i < scan.ranges_m.size(); ++i) {
    m = std::min(m, static_cast<double>(scan.ranges_m[i]));
  }
  return m;
}

TrajectoryRow SimSide::row(double t_s, std::string_view skill, double min_range_m) const {
  const sim::Pose2 p = world.pose();
  const sim::Twist tw = world.twist();
  return TrajectoryRow{t_s, p.x_m, p.y_m, p.theta_rad, tw.vx_mps, tw.wz_rad_s, skill, min_range_m};
}

std::string drive_states(sim::devices::DeviceSet& d) {
  return std::string("left ") + hal::canopen::cia402::power_state_name(d.left().power_state()) +
         ", right " + hal::canopen::cia402::power_state_name(d.right().power_state());
}

bool drive_stopped_itself(sim::devices::DeviceSet& d) {
  for (std::size_t i = 0; i < 2; ++i) {
    const PowerState s = d.drive(i).power_state();
    if (s != PowerState::kOperationEnabled) return true;
  }
  return false;
}

const char* target_name(FaultTarget t) {
  switch (t) {
    case FaultTarget::kNone:
      return "";
    case FaultTarget::kLeftDrive:
      return "left";
    case FaultTarget::kRightDrive:
      return "right";
    case FaultTarget::kBothDrives:
      return "both";
    case FaultTarget::kLaser:
      return "laser";
    case FaultTarget::kBms:
      return "bms";
    case FaultTarget::kBus:
      return "bus";
    case FaultTarget::kController:
      return "controller";
  }
  return "?";
}

// ---------------------------------------------------------------------------
// Fault reactions

void FaultBook::add_records(const std::vector<sim::FaultInjection>& faults,
                            std::vector<FaultRecord>& records) {
  for (const sim::FaultInjection& f : faults) {
    FaultRecord r;
    r.at_s = f.at_s;
    r.duration_s = f.duration_s;
    r.kind = sim::to_string(f.kind);
    r.target = target_name(f.target);
    records.push_back(r);
  }
}

void FaultBook::observe(double t, const CtlView& ctl, SimSide& sim,
                        std::vector<FaultRecord>& records) {
  const double v = std::fabs(sim.world.twist().vx_mps);
  watch_.resize(records.size());
  for (std::size_t i = 0; i < records.size(); ++i) {
    FaultRecord& f = records[i];
    Watch& w = watch_[i];
    if (t < f.at_s) continue;
    // A reaction counts while the fault is active and 2 s after it ended.
    const bool watching = f.duration_s <= 0.0 || t <= f.at_s + f.duration_s + 2.0;
    if (!w.armed) {
      w.armed = true;
      w.stops_at_begin = ctl.stops;
      w.stopped_at_begin = ctl.stopped;
      w.drives_enabled_at_begin = !drive_stopped_itself(sim.devices);
    }
    if (!f.stopped && watching) {
      if (ctl.stopped && ctl.stops > w.stops_at_begin) {
        f.stopped = true;
        f.reaction_s = t - f.at_s;
        f.reaction = std::string(ctl.reason);
      } else if (w.drives_enabled_at_begin && drive_stopped_itself(sim.devices)) {
        f.stopped = true;
        f.reaction_s = t - f.at_s;
        f.reaction = std::string("drives stopped on their own (") +
                     (sim.devices.left().controller_heartbeat_lost() ||
                              sim.devices.right().controller_heartbeat_lost()
                          ? "controller heartbeat lost"
                          : "drive state change") +
                     "): " + drive_states(sim.devices);
      }
    }
    // The drives reacted first (their own fault reaction): add the
    // controller's latch when it follows.
    if (f.stopped && ctl.stopped && f.reaction.rfind("drives stopped", 0) == 0 &&
        f.reaction.find("; controller: ") == std::string::npos) {
      char b[48];
      std::snprintf(b, sizeof b, " (+%.3f s)", t - f.at_s);
      f.reaction += "; controller: " + std::string(ctl.reason) + b;
    }
    if (f.stopped && f.standstill_s < 0.0 && v < kStandstillMps) {
      f.standstill_s = t - f.at_s;
      f.drive_states = drive_states(sim.devices);
    }
  }
}

void FaultBook::arm(double t, const CtlView& ctl, SimSide& sim,
                    const std::vector<FaultRecord>& records) {
  watch_.resize(records.size());
  for (std::size_t i = 0; i < records.size(); ++i) {
    Watch& w = watch_[i];
    if (t < records[i].at_s || w.armed) continue;
    w.armed = true;
    w.stops_at_begin = ctl.stops;
    w.stopped_at_begin = ctl.stopped;
    w.drives_enabled_at_begin = !drive_stopped_itself(sim.devices);
  }
}

void FaultBook::finish(std::vector<FaultRecord>& records) const {
  for (std::size_t i = 0; i < records.size() && i < watch_.size(); ++i) {
    FaultRecord& f = records[i];
    if (!f.stopped && watch_[i].armed) {
      f.reaction = watch_[i].stopped_at_begin || !watch_[i].drives_enabled_at_begin
                       ? "none: the chair was already stopped when the fault began"
                       : "none: the controller did not stop";
    }
  }
}

// ---------------------------------------------------------------------------
// Goal, summary, progress, plot

void goal_distance(const Inputs& in, sim::Pose2 p, double& distance_m, double& tolerance_m) {
  const sim::Place* g = in.places.find_place(in.scenario.goal);
  distance_m = g == nullptr ? 0.0 : std::hypot(g->pose.x_m - p.x_m, g->pose.y_m - p.y_m);
  tolerance_m = g == nullptr ? 0.0 : std::max(g->radius_m, 0.3);
}

double route_left(const Inputs& in, const sim::DistanceField& field, sim::Point2 from) {
  const sim::Place* g = in.places.find_place(in.scenario.goal);
  if (g == nullptr) return 0.0;
  const sim::Point2 to{g->pose.x_m, g->pose.y_m};
  GridPathConfig cfg;
  cfg.robot_radius_m = 0.15;
  cfg.clearance_weight = 0.0;
  GridPath path;
  std::string why;
  if (plan_grid_path(in.map.grid, field, from, to, cfg, path, why)) return path.length_m;
  return std::hypot(to.x_m - from.x_m, to.y_m - from.y_m);
}

void fill_world_summary(SimSide& sim, std::int64_t t0_ns, std::int64_t end_ns, MissionSummary& s) {
  sim::World& w = sim.world;
  s.sim_time_s = to_s(end_ns - t0_ns);
  s.collisions = w.collision_count();
  for (const sim::Collision& c : w.collisions()) {
    s.collision_events.push_back(
        {c.time_s - to_s(t0_ns), c.contact.x_m, c.contact.y_m, sim::to_string(c.kind), c.what});
  }
  s.distance_m = sim.distance_m;
  s.min_clearance_m = w.min_clearance_m();
  // What the person did for the mission: doors opened (or tried), guidance
  // given (or declined), stop presses on a close obstacle.
  const sim::human::PersonCounters& pc = sim.person.counters();
  s.human_interventions =
      pc.doors_opened + pc.doors_failed + pc.guides_done + pc.guides_unable + pc.alerts;
  const sim::Pose2 p = w.pose();
  s.final_x_m = p.x_m;
  s.final_y_m = p.y_m;
  s.final_theta_rad = p.theta_rad;
  s.final_speed_mps = w.twist().vx_mps;
  s.battery_soc_pct = sim.devices.bms().battery().soc_pct();
}

void add_skill_time(MissionSummary& s, std::string_view skill, double dt) {
  for (auto& [name, t] : s.skill_time_s) {
    if (name == skill) {
      t += dt;
      return;
    }
  }
  s.skill_time_s.emplace_back(std::string(skill), dt);
}

void Progress::update(double t, double duration_s, SimSide& sim, const char* extra) {
  if (!enabled_) return;
  if (tty_ < 0) tty_ = isatty(STDERR_FILENO) ? 1 : 0;
  const double every = tty_ == 1 ? 0.5 : 10.0;
  if (t < next_s_) return;
  next_s_ = t + every;
  const sim::Pose2 p = sim.world.pose();
  const auto collisions = static_cast<unsigned long long>(sim.world.collision_count());
  if (tty_ == 1) {
    std::fprintf(stderr,
                 "\r[%s] t=%6.1f/%.0f s  x=%6.2f y=%6.2f  distance=%6.1f m  collisions=%llu%s   ",
                 tag_, t, duration_s, p.x_m, p.y_m, sim.distance_m, collisions, extra);
    open_ = true;
  } else {
    std::fprintf(stderr, "[%s] t=%.1f/%.0f s x=%.2f y=%.2f distance=%.1f m collisions=%llu%s\n",
                 tag_, t, duration_s, p.x_m, p.y_m, sim.distance_m, collisions, extra);
  }
}

void Progress::break_line() {
  if (open_) std::fprintf(stderr, "\n");
  open_ = false;
}

void Progress::end() {
  if (enabled_ && tty_ == 1) std::fprintf(stderr, "\n");
}

void render_trajectory(const Inputs& in, const MissionSummary& s, const std::string& out_dir,
                       bool quiet, const char* tool) {
  std::vector<std::string> skills;
  for (const auto& [name, t] : s.skill_time_s) skills.push_back(name);
  const std::string script = find_toolchain_dir() + "/plot_trajectory.gp";
  std::string err;
  if (!fs::exists(script)) {
    err = "plot script not found (" + script + ")";
  } else if (render_trajectory_png(script, in.map.info, in.map.grid, out_dir + "/trajectory.csv",
                                   skills, in.scenario.name + ": " + s.stop_reason,
                                   out_dir + "/trajectory.png", err)) {
    err.clear();
  }
  if (!err.empty() && !quiet)
    std::fprintf(stderr, "%s: no trajectory.png: %s\n", tool, err.c_str());
}

}  // namespace marca::simrun
