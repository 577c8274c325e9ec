// YAML configuration loader: strict (unknown keys are errors), every error with
// FILE:LINE:COL, numbers parsed by hand so "0x10" or "1e3" for an integer are
// refused instead of silently misread.
#include "marca/controller/config_file.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <sstream>

namespace marca::controller {

const char* mode_name(FirmwareMode m) noexcept {
  return m == FirmwareMode::kMarca ? "marca" : "joystick";
}

const char* learning_mode_name(LearningMode m) noexcept {
  switch (m) {
    case LearningMode::kRule:
      return "rule";
    case LearningMode::kFrozen:
      return "frozen";
    case LearningMode::kOnline:
      return "online";
  }
  return "?";
}

namespace {

using hal::Device;
using hal::canhal::DeviceLayout;
using hal::canhal::NodeLayout;

class Parser {
 public:
  explicit Parser(std::string_view source) : source_(source) {}

  bool fail(const YAML::Node& n, const std::string& what) {
    if (error_.empty()) {
      const YAML::Mark m = n.Mark();
      std::ostringstream os;
      os << source_;
      if (m.line >= 0) os << ':' << m.line + 1 << ':' << m.column + 1;
      os << ": " << what;
      error_ = os.str();
    }
    return false;
  }
  const std::string& error() const { return error_; }
  std::string where(const YAML::Node& n) const {
    const YAML::Mark m = n.Mark();
    std::ostringstream os;
    os << source_;
    if (m.line >= 0) os << ':' << m.line + 1 << ':' << m.column + 1;
    return os.str();
  }

  // A mapping whose keys are all in `known`.
  bool map(const YAML::Node& n, const std::string& where,
           std::initializer_list<const char*> known) {
    if (!n.IsMap()) return fail(n, where + ": expected a mapping of keys");
    for (const auto& kv : n) {
      const std::string k = kv.first.Scalar();
      bool ok = false;
      for (const char* c : known) ok = ok || k == c;
      if (!ok) {
        std::string list;
        for (const char* c : known) list += std::string(list.empty() ? "" : ", ") + c;
        return fail(kv.first, where + ": unknown key '" + k + "' (known: " + list + ")");
      }
    }
    return true;
  }

  bool scalar(const YAML::Node& n, const std::string& where, std::string& out) {
    if (!n.IsScalar()) return fail(n, where + ": expected a single value");
    out = n.Scalar();
    return true;
  }

  template <typename T>
  bool integer(const YAML::Node& parent, const char* key, const std::string& where, T& out,
               long long min, long long max) {
    const YAML::Node n = parent[key];
    if (!n) return true;
    std::string s;
    const std::string name = where + "." + key;
    if (!scalar(n, name, s)) return false;
    long long v = 0;
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc{} || p != s.data() + s.size()) {
      return fail(n, name + ": '" + s + "' is not an integer");
    }
    if (v < min || v > max) {
      return fail(
          n, name + ": " + s + " out of range " + std::to_string(min) + ".." + std::to_string(max));
    }
    out = static_cast<T>(v);
    return true;
  }

  bool real(const YAML::Node& parent, const char* key, const std::string& where, double& out,
            double min, double max) {
    const YAML::Node n = parent[key];
    if (!n) return true;
    std::string s;
    const std::string name = where + "." + key;
    if (!scalar(n, name, s)) return false;
    double v = 0.0;
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc{} || p != s.data() + s.size() || !std::isfinite(v)) {
      return fail(n, name + ": '" + s + "' is not a number");
    }
    if (v < min || v > max) {
      std::ostringstream os;
      os << name << ": " << s << " out of range " << min << ".." << max;
      return fail(n, os.str());
    }
    out = v;
    return true;
  }

  bool real_f(const YAML::Node& parent, const char* key, const std::string& where, float& out,
              double min, double max) {
    double v = static_cast<double>(out);
    if (!real(parent, key, where, v, min, max)) return false;
    out = static_cast<float>(v);
    return true;
  }

  bool boolean(const YAML::Node& parent, const char* key, const std::string& where, bool& out) {
    const YAML::Node n = parent[key];
    if (!n) return true;
    std::string s;
    const std::string name = where + "." + key;
    if (!scalar(n, name, s)) return false;
    if (s == "true" || s == "yes" || s == "on") {
      out = true;
    } else if (s == "false" || s == "no" || s == "off") {
      out = false;
    } else {
      return fail(n, name + ": '" + s + "' is not true/false");
    }
    return true;
  }

  bool text(const YAML::Node& parent, const char* key, const std::string& where, std::string& out) {
    const YAML::Node n = parent[key];
    if (!n) return true;
    return scalar(n, where + "." + key, out);
  }

 private:
  std::string source_;
  std::string error_;
};

constexpr const char* kNodeKeys[] = {"left_drive", "right_drive", "laser", "bms", "joystick"};

bool parse_node(Parser& p, const YAML::Node& n, const std::string& where, NodeLayout& node,
                bool* inverted) {
  if (inverted != nullptr) {
    if (!p.map(n, where,
               {"id", "name", "present", "boot_timeout_ms", "heartbeat_timeout_ms", "inverted"})) {
      return false;
    }
  } else if (!p.map(n, where,
                    {"id", "name", "present", "boot_timeout_ms", "heartbeat_timeout_ms"})) {
    return false;
  }
  std::string name;
  if (!p.integer(n, "id", where, node.id, 1, 127) || !p.text(n, "name", where, name) ||
      !p.boolean(n, "present", where, node.present) ||
      !p.integer(n, "boot_timeout_ms", where, node.boot_timeout_ms, 1, 60'000) ||
      !p.integer(n, "heartbeat_timeout_ms", where, node.heartbeat_timeout_ms, 1, 60'000)) {
    return false;
  }
  if (n["name"]) {
    if (name.empty()) return p.fail(n["name"], where + ".name: must not be empty");
    if (!node.set_name(name)) {
      return p.fail(n["name"], where + ".name: longer than " +
                                   std::to_string(hal::canhal::kNameCapacity - 1) + " characters");
    }
  }
  if (inverted != nullptr && !p.boolean(n, "inverted", where, *inverted)) return false;
  return true;
}

// mode, world, planner, learning, chair: what the MARCA agents need.
bool parse_marca(Parser& p, const YAML::Node& root, FirmwareConfig& cfg) {
  if (const YAML::Node m = root["mode"]) {
    std::string v;
    if (!p.scalar(m, "mode", v)) return false;
    if (v == "marca") {
      cfg.mode = FirmwareMode::kMarca;
    } else if (v == "joystick") {
      cfg.mode = FirmwareMode::kJoystick;
    } else {
      return p.fail(m, "mode: '" + v + "' (use marca or joystick)");
    }
    cfg.mode_set = true;
  }
  if (const YAML::Node w = root["world"]) {
    WorldConfig& wc = cfg.world;
    if (!p.map(w, "world", {"map", "places", "start", "resume_within_s", "max_cells"}) ||
        !p.integer(w, "max_cells", "world", wc.max_cells, 1024LL, 1LL << 28) ||
        !p.text(w, "map", "world", wc.map_path) || !p.text(w, "places", "world", wc.places_path) ||
        !p.integer(w, "resume_within_s", "world", wc.resume_within_s, 0, 86'400)) {
      return false;
    }
    if (const YAML::Node st = w["start"]) {
      wc.where = p.where(st);
      if (st.IsScalar()) {
        wc.start_place = st.Scalar();
        wc.start_is_pose = false;
        if (wc.start_place.empty())
          return p.fail(st, "world.start: empty (a place label, or [x, y, theta])");
      } else if (st.IsSequence() && st.size() == 3) {
        double v[3] = {0.0, 0.0, 0.0};
        for (std::size_t i = 0; i < 3; ++i) {
          std::string s;
          if (!p.scalar(st[i], "world.start", s)) return false;
          const auto [q, ec] = std::from_chars(s.data(), s.data() + s.size(), v[i]);
          if (ec != std::errc{} || q != s.data() + s.size() || !std::isfinite(v[i])) {
            return p.fail(st[i], "world.start: '" + s + "' is not a number");
          }
        }
        wc.start_is_pose = true;
        wc.start_place.clear();
        wc.start_x_m = v[0];
        wc.start_y_m = v[1];
        wc.start_theta_rad = v[2];
      } else {
        return p.fail(st, "world.start: expected a place label or [x_m, y_m, theta_rad]");
      }
    }
  }
  if (const YAML::Node n = root["planner"]) {
    PlannerThreadConfig& t = cfg.planner;
    if (!p.map(n, "planner", {"priority", "cpu", "period_ms", "cell_m"}) ||
        !p.real(n, "cell_m", "planner", t.cell_m, 0.0, 0.5) ||
        !p.integer(n, "priority", "planner", t.fifo_priority, 0, 98) ||
        !p.integer(n, "cpu", "planner", t.cpu, -1, 1023) ||
        !p.integer(n, "period_ms", "planner", t.period_ms, 1, 1000)) {
      return false;
    }
  }
  if (const YAML::Node n = root["learning"]) {
    LearningConfig& l = cfg.learning;
    std::string mode;
    if (!p.map(n, "learning", {"mode", "state_dir", "save_every_min"}) ||
        !p.text(n, "mode", "learning", mode) || !p.text(n, "state_dir", "learning", l.state_dir) ||
        !p.integer(n, "save_every_min", "learning", l.save_every_min, 1, 24 * 60)) {
      return false;
    }
    if (n["mode"]) {
      if (mode == "rule") {
        l.mode = LearningMode::kRule;
      } else if (mode == "frozen") {
        l.mode = LearningMode::kFrozen;
      } else if (mode == "online") {
        l.mode = LearningMode::kOnline;
      } else {
        return p.fail(n["mode"], "learning.mode: '" + mode + "' (use rule, frozen or online)");
      }
    }
    if (n["state_dir"] && l.state_dir.empty())
      return p.fail(n["state_dir"], "learning.state_dir: empty");
  }
  if (const YAML::Node n = root["chair"]) {
    ChairOutline& c = cfg.chair;
    if (!p.map(n, "chair", {"footprint_front_m", "footprint_rear_m", "width_m"}) ||
        !p.real(n, "footprint_front_m", "chair", c.front_m, 0.05, 2.0) ||
        !p.real(n, "footprint_rear_m", "chair", c.rear_m, 0.0, 2.0) ||
        !p.real(n, "width_m", "chair", c.width_m, 0.2, 2.0)) {
      return false;
    }
  }
  if (cfg.mode == FirmwareMode::kMarca &&
      (cfg.world.map_path.empty() || cfg.world.places_path.empty() ||
       (!cfg.world.start_is_pose && cfg.world.start_place.empty()))) {
    const YAML::Node at = root["world"] ? root["world"] : root["mode"];
    return p.fail(at,
                  "mode marca needs world.map, world.places and world.start (a place label or [x, "
                  "y, theta])");
  }
  return true;
}

bool parse_root(Parser& p, const YAML::Node& root, FirmwareConfig& cfg) {
  if (!root || root.IsNull()) return true;  // empty file: all defaults
  if (!p.map(root, "top level",
             {"mode", "world", "planner", "learning", "chair", "bus", "nodes", "drives", "laser",
              "bms", "joystick", "controller", "safety"})) {
    return false;
  }
  if (!parse_marca(p, root, cfg)) return false;
  DeviceLayout& l = cfg.layout;
  ControllerConfig& c = cfg.controller;

  if (const YAML::Node b = root["bus"]) {
    if (!p.map(b, "bus",
               {"controller_id", "sync_period_us", "heartbeat_period_ms", "rx_budget_frames",
                "configure_timeout_ms", "deactivate_timeout_ms", "poll_period_us",
                "bad_frame_limit"}) ||
        !p.integer(b, "controller_id", "bus", l.controller_id, 1, 127) ||
        !p.integer(b, "sync_period_us", "bus", l.sync_period_us, 0, 1'000'000) ||
        !p.integer(b, "heartbeat_period_ms", "bus", l.heartbeat_period_ms, 1, 10'000) ||
        !p.integer(b, "rx_budget_frames", "bus", l.rx_budget_frames, 1,
                   hal::canhal::kMaxRxBudget) ||
        !p.integer(b, "configure_timeout_ms", "bus", l.configure_timeout_ms, 1, 600'000) ||
        !p.integer(b, "deactivate_timeout_ms", "bus", l.deactivate_timeout_ms, 1, 60'000) ||
        !p.integer(b, "poll_period_us", "bus", l.poll_period_us, 1, 100'000) ||
        !p.integer(b, "bad_frame_limit", "bus", l.bad_frame_limit, 1, 255)) {
      return false;
    }
  }
  if (const YAML::Node n = root["nodes"]) {
    if (!p.map(n, "nodes", {"left_drive", "right_drive", "laser", "bms", "joystick"})) return false;
    for (std::size_t i = 0; i < hal::kDeviceCount; ++i) {
      const YAML::Node d = n[kNodeKeys[i]];
      if (!d) continue;
      bool* inv = i < hal::kWheelCount ? &l.drive_inverted[i] : nullptr;
      if (!parse_node(p, d, std::string("nodes.") + kNodeKeys[i], l.nodes[i], inv)) return false;
    }
  }
  if (const YAML::Node d = root["drives"]) {
    hal::canopen::DriveSettings& s = l.drive;
    std::string mode;
    if (!p.map(
            d, "drives",
            {"mode", "quick_stop_option", "producer_heartbeat_ms", "controller_timeout_ms",
             "velocity_units_per_rad_s", "position_units_per_rad", "max_velocity_rad_s",
             "plausible_velocity_rad_s", "step_timeout_ms", "tpdo_timeout_ms", "sdo_timeout_ms"}) ||
        !p.text(d, "mode", "drives", mode) ||
        !p.integer(d, "quick_stop_option", "drives", s.quick_stop_option, 0, 8) ||
        !p.integer(d, "producer_heartbeat_ms", "drives", s.producer_heartbeat_ms, 1, 10'000) ||
        !p.integer(d, "controller_timeout_ms", "drives", s.controller_timeout_ms, 1, 10'000) ||
        !p.real(d, "velocity_units_per_rad_s", "drives", s.scaling.velocity_units_per_rad_s, 1e-6,
                1e9) ||
        !p.real(d, "position_units_per_rad", "drives", s.scaling.position_units_per_rad, 1e-6,
                1e9) ||
        !p.real(d, "max_velocity_rad_s", "drives", s.max_velocity_rad_s, 0.01, 1000.0) ||
        !p.real(d, "plausible_velocity_rad_s", "drives", s.plausible_velocity_rad_s, 0.01,
                2000.0) ||
        !p.integer(d, "step_timeout_ms", "drives", s.step_timeout_ms, 1, 60'000) ||
        !p.integer(d, "tpdo_timeout_ms", "drives", s.tpdo_timeout_ms, 1, 60'000) ||
        !p.integer(d, "sdo_timeout_ms", "drives", s.sdo_timeout_ms, 1, 60'000)) {
      return false;
    }
    if (d["mode"]) {
      if (mode == "profile_velocity") {
        s.mode = 3;
      } else if (mode == "cyclic_sync_velocity") {
        s.mode = 9;
      } else {
        return p.fail(d["mode"],
                      "drives.mode: '" + mode + "' (use profile_velocity or cyclic_sync_velocity)");
      }
    }
  }
  if (const YAML::Node n = root["laser"]) {
    std::string profile;
    std::uint16_t beams = l.laser.beam_count;
    std::uint16_t rate = l.laser.rate_hz;
    if (!p.map(n, "laser", {"profile", "beams", "rate_hz", "timeout_ms"}) ||
        !p.text(n, "profile", "laser", profile) ||
        !p.integer(n, "beams", "laser", beams, 2,
                   static_cast<long long>(hal::LaserScan::kMaxBeams)) ||
        !p.integer(n, "rate_hz", "laser", rate, 1, 100) ||
        !p.integer(n, "timeout_ms", "laser", l.laser_timeout_ms, 1, 60'000)) {
      return false;
    }
    hal::devices::LaserProfile prof = l.laser.profile;
    if (n["profile"]) {
      if (profile == "fd") {
        prof = hal::devices::LaserProfile::kFd;
      } else if (profile == "classic") {
        prof = hal::devices::LaserProfile::kClassic;
      } else {
        return p.fail(n["profile"], "laser.profile: '" + profile + "' (use fd or classic)");
      }
      if (!n["beams"]) {
        beams = prof == hal::devices::LaserProfile::kFd ? 541 : 136;  // the profile's nominal scan
      }
    }
    l.laser = hal::devices::LaserConfig::with_beams(prof, beams, rate);
  }
  if (const YAML::Node n = root["bms"]) {
    if (!p.map(n, "bms", {"timeout_ms"}) ||
        !p.integer(n, "timeout_ms", "bms", l.bms_timeout_ms, 1, 60'000)) {
      return false;
    }
  }
  if (const YAML::Node n = root["joystick"]) {
    if (!p.map(n, "joystick", {"timeout_ms", "deadzone"}) ||
        !p.integer(n, "timeout_ms", "joystick", l.joystick_timeout_ms, 1, 60'000) ||
        !p.real(n, "deadzone", "joystick", c.limits.joystick_deadzone, 0.0, 0.49)) {
      return false;
    }
  }
  if (const YAML::Node n = root["controller"]) {
    DriveLimits& m = c.limits;
    if (!p.map(n, "controller",
               {"period_us", "wheel_radius_m", "track_m", "max_forward_mps", "max_reverse_mps",
                "max_yaw_rate_rad_s", "max_accel_mps2", "max_decel_mps2", "max_yaw_accel_rad_s2",
                "max_wheel_rad_s", "failed_tolerance_cycles", "budget_scale"}) ||
        !p.integer(n, "period_us", "controller", c.period_us, 100, 100'000) ||
        !p.real(n, "wheel_radius_m", "controller", c.geometry.wheel_radius_m, 0.02, 0.99) ||
        !p.real(n, "track_m", "controller", c.geometry.track_m, 0.11, 1.99) ||
        !p.real(n, "max_forward_mps", "controller", m.max_forward_mps, 0.01, 4.0) ||
        !p.real(n, "max_reverse_mps", "controller", m.max_reverse_mps, 0.01, 2.0) ||
        !p.real(n, "max_yaw_rate_rad_s", "controller", m.max_yaw_rate_rad_s, 0.01, 6.0) ||
        !p.real(n, "max_accel_mps2", "controller", m.max_accel_mps2, 0.01, 5.0) ||
        !p.real(n, "max_decel_mps2", "controller", m.max_decel_mps2, 0.01, 10.0) ||
        !p.real(n, "max_yaw_accel_rad_s2", "controller", m.max_yaw_accel_rad_s2, 0.01, 20.0) ||
        !p.real(n, "max_wheel_rad_s", "controller", m.max_wheel_rad_s, 0.01, 1000.0) ||
        !p.integer(n, "failed_tolerance_cycles", "controller", c.failed_tolerance_cycles, 1,
                   1000) ||
        !p.integer(n, "budget_scale", "controller", c.budget_scale, 1, 100)) {
      return false;
    }
  }
  if (const YAML::Node n = root["safety"]) {
    SafetyConfig& s = c.safety;
    if (!p.map(n, "safety",
               {"laser_stale_ms", "joystick_stale_ms", "bms_critical_mask", "require_laser",
                "require_joystick", "require_deadman"}) ||
        !p.integer(n, "laser_stale_ms", "safety", s.laser_stale_ms, 1, 60'000) ||
        !p.integer(n, "joystick_stale_ms", "safety", s.joystick_stale_ms, 1, 60'000) ||
        !p.integer(n, "bms_critical_mask", "safety", s.bms_critical_mask, 0, 63) ||
        !p.boolean(n, "require_laser", "safety", s.require_laser) ||
        !p.boolean(n, "require_joystick", "safety", s.require_joystick) ||
        !p.boolean(n, "require_deadman", "safety", s.require_deadman)) {
      return false;
    }
  }
  return true;
}

}  // namespace

std::string check_consistency(const FirmwareConfig& cfg) {
  if (const char* bad = cfg.controller.validate(); bad != nullptr)
    return std::string("controller: ") + bad;
  hal::canopen::Reason why;
  if (!cfg.layout.validate(why)) return std::string("bus layout: ") + why.c_str();
  if (cfg.controller.limits.max_wheel_rad_s > cfg.layout.drive.max_velocity_rad_s) {
    std::ostringstream os;
    os << "controller.max_wheel_rad_s " << cfg.controller.limits.max_wheel_rad_s
       << " exceeds drives.max_velocity_rad_s " << cfg.layout.drive.max_velocity_rad_s
       << ": the HAL would refuse full-speed commands";
    return os.str();
  }
  const std::int64_t sync = cfg.layout.sync_period_us;
  if (sync != 0 && sync < cfg.controller.period_us) {
    return "bus.sync_period_us " + std::to_string(sync) + " is shorter than controller.period_us " +
           std::to_string(cfg.controller.period_us) + ": SYNCs would be skipped";
  }
  return {};
}

bool parse_config(std::string_view text, std::string_view source, FirmwareConfig& out,
                  std::string& error) {
  Parser p(source);
  FirmwareConfig cfg = out;
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    std::ostringstream os;
    os << source << ':' << e.mark.line + 1 << ':' << e.mark.column + 1
       << ": YAML syntax: " << e.msg;
    error = os.str();
    return false;
  }
  bool ok = false;
  try {
    ok = parse_root(p, root, cfg);
  } catch (const YAML::Exception& e) {
    std::ostringstream os;
    os << source << ':' << e.mark.line + 1 << ':' << e.mark.column + 1 << ": " << e.msg;
    error = os.str();
    return false;
  }
  if (!ok) {
    error = p.error();
    return false;
  }
  if (std::string bad = check_consistency(cfg); !bad.empty()) {
    error = std::string(source) + ": " + bad;
    return false;
  }
  out = cfg;
  return true;
}

bool load_config_file(const std::string& path, FirmwareConfig& out, std::string& error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = path + ": cannot open the configuration file";
    return false;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  FirmwareConfig cfg = out;
  if (!parse_config(ss.str(), path, cfg, error)) return false;
  // Relative world files are relative to this file, wherever marca-fw runs.
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  for (std::string* f : {&cfg.world.map_path, &cfg.world.places_path}) {
    if (!f->empty() && std::filesystem::path(*f).is_relative())
      *f = (dir / *f).lexically_normal().string();
  }
  out = cfg;
  return true;
}

}  // namespace marca::controller
