// Scenario file loading and validation.
#include "marca/sim/scenario.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "marca/maps/yaml_util.hpp"

namespace marca::sim {

const char* to_string(FaultKind k) {
  switch (k) {
    case FaultKind::kDriveFault: return "drive_fault";
    case FaultKind::kDriveHeartbeatLost: return "drive_heartbeat_lost";
    case FaultKind::kLaserStale: return "laser_stale";
    case FaultKind::kLaserStuck: return "laser_stuck";
    case FaultKind::kLaserGarbage: return "laser_garbage";
    case FaultKind::kBmsCritical: return "bms_critical";
    case FaultKind::kBusOff: return "bus_off";
    case FaultKind::kFrameCorruption: return "frame_corruption";
    case FaultKind::kFrameDelay: return "frame_delay";
    case FaultKind::kControllerFreeze: return "controller_freeze";
  }
  return "?";
}

const char* to_string(CommandKind k) {
  switch (k) {
    case CommandKind::kGoTo: return "go_to";
    case CommandKind::kStop: return "stop";
    case CommandKind::kCancel: return "cancel";
  }
  return "?";
}

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t.!");
  return s.substr(b, e - b + 1);
}

constexpr FaultKind kAllFaults[] = {
    FaultKind::kDriveFault,   FaultKind::kDriveHeartbeatLost, FaultKind::kLaserStale,     FaultKind::kLaserStuck,
    FaultKind::kLaserGarbage, FaultKind::kBmsCritical,        FaultKind::kBusOff,         FaultKind::kFrameCorruption,
    FaultKind::kFrameDelay,   FaultKind::kControllerFreeze};

double time_field(const detail::YamlDoc& doc, const YAML::Node& item, const char* key, double duration_s) {
  const double t = doc.number(item, key);
  if (t < 0.0) doc.fail(item[key], std::string("'") + key + "' must be >= 0 seconds");
  if (t > duration_s) {
    doc.fail(item[key], std::string("'") + key + "' = " + std::to_string(t) + " s is after the end of the run ('duration_s' " +
                            std::to_string(duration_s) + ")");
  }
  return t;
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// Boxes thinner than this are no obstacle the laser or the contact solver
// would reliably meet (and no real cart or box).
constexpr double kMinObstacleSideM = 0.05;

StaticObstacle parse_obstacle(const detail::YamlDoc& doc, const YAML::Node& item,
                              double duration_s) {
  doc.only_keys(item, {"name", "box", "from_s", "until_s"}, "an obstacle");
  StaticObstacle o;
  o.name = doc.text(item, "name");
  o.line = doc.line_of(item);
  const YAML::Node box = doc.need(item, "box");
  std::array<double, 4> v{};
  bool numbers = box.IsSequence() && box.size() == 4;
  for (std::size_t i = 0; numbers && i < v.size(); ++i) numbers = detail::as_number(box[i], v[i]);
  if (!numbers)
    doc.fail(box, "'box' must be a sequence of 4 numbers [x0, y0, x1, y1] (map frame, metres)");
  if (!(v[2] > v[0])) {
    doc.fail(box, "'box' [x0, y0, x1, y1] needs x1 > x0 (got x0 = " + num(v[0]) +
                      ", x1 = " + num(v[2]) + ")");
  }
  if (!(v[3] > v[1])) {
    doc.fail(box, "'box' [x0, y0, x1, y1] needs y1 > y0 (got y0 = " + num(v[1]) +
                      ", y1 = " + num(v[3]) + ")");
  }
  if (v[2] - v[0] < kMinObstacleSideM || v[3] - v[1] < kMinObstacleSideM) {
    doc.fail(box, "'box' must be at least " + num(kMinObstacleSideM) + " m on each side (got " +
                      num(v[2] - v[0]) + " x " + num(v[3] - v[1]) + " m)");
  }
  o.min = {v[0], v[1]};
  o.max = {v[2], v[3]};
  if (item["from_s"].IsDefined()) o.from_s = time_field(doc, item, "from_s", duration_s);
  if (item["until_s"].IsDefined()) {
    o.until_s = time_field(doc, item, "until_s", duration_s);
    if (!(o.until_s > o.from_s)) {
      doc.fail(item["until_s"], "'until_s' (" + num(o.until_s) + " s) must be after 'from_s' (" +
                                    num(o.from_s) + " s)");
    }
  }
  return o;
}

// Whether the chair's footprint at `at` and the box overlap or touch
// (separating axes: the box's two and the chair's two).
bool footprint_meets_box(Pose2 at, const ChairFootprint& c, const StaticObstacle& o) {
  const double cs = std::cos(at.theta_rad);
  const double sn = std::sin(at.theta_rad);
  const double hw = 0.5 * c.width_m;
  const std::array<Point2, 4> chair{
      {{at.x_m + cs * c.front_m - sn * hw, at.y_m + sn * c.front_m + cs * hw},
       {at.x_m - cs * c.rear_m - sn * hw, at.y_m - sn * c.rear_m + cs * hw},
       {at.x_m - cs * c.rear_m + sn * hw, at.y_m - sn * c.rear_m - cs * hw},
       {at.x_m + cs * c.front_m + sn * hw, at.y_m + sn * c.front_m - cs * hw}}};
  const std::array<Point2, 4> box{{o.min, {o.max.x_m, o.min.y_m}, o.max, {o.min.x_m, o.max.y_m}}};
  // Separated along a map axis?
  double x0 = 1e18, x1 = -1e18, y0 = 1e18, y1 = -1e18;
  for (const Point2& p : chair) {
    x0 = std::min(x0, p.x_m);
    x1 = std::max(x1, p.x_m);
    y0 = std::min(y0, p.y_m);
    y1 = std::max(y1, p.y_m);
  }
  if (x1 < o.min.x_m || o.max.x_m < x0 || y1 < o.min.y_m || o.max.y_m < y0) return false;
  // Along the chair's axes (forward, left), from its origin?
  double f0 = 1e18, f1 = -1e18, l0 = 1e18, l1 = -1e18;
  for (const Point2& p : box) {
    const double dx = p.x_m - at.x_m;
    const double dy = p.y_m - at.y_m;
    const double f = cs * dx + sn * dy;
    const double l = -sn * dx + cs * dy;
    f0 = std::min(f0, f);
    f1 = std::max(f1, f);
    l0 = std::min(l0, l);
    l1 = std::max(l1, l);
  }
  return !(f1 < -c.rear_m || c.front_m < f0 || l1 < -hw || hw < l0);
}

}  // namespace

std::optional<LoadError> check_start_clear_of_obstacles(const Scenario& s,
                                                        const ChairFootprint& chair) {
  for (const StaticObstacle& o : s.obstacles) {
    if (footprint_meets_box(s.start, chair, o)) {
      return LoadError{s.file, o.line,
                       "obstacle '" + o.name + "' overlaps the chair's footprint at the start (" +
                           num(s.start.x_m) + ", " + num(s.start.y_m) + ", " +
                           num(s.start.theta_rad) + "): the chair would start inside it"};
    }
  }
  return std::nullopt;
}

bool parse_command_text(const std::string& text, CommandKind& kind, std::string& target) {
  const std::string t = trim(text);
  const std::string l = lower(t);
  if (l == "stop") {
    kind = CommandKind::kStop;
    target.clear();
    return true;
  }
  if (l == "cancel") {
    kind = CommandKind::kCancel;
    target.clear();
    return true;
  }
  if (l.rfind("go to ", 0) == 0 && t.size() > 6) {
    kind = CommandKind::kGoTo;
    target = trim(t.substr(6));
    return !target.empty();
  }
  return false;
}

Result<Scenario> load_scenario(const std::string& path) {
  const detail::YamlDoc doc(path);
  Scenario s;
  s.file = path;
  try {
    const YAML::Node root = doc.load();
    doc.only_keys(root,
                  {"name", "description", "map", "places", "start", "goal", "seed", "duration_s",
                   "battery_soc_pct", "occupant_fatigue", "commands", "people", "doors", "faults",
                   "obstacles"},
                  "the scenario file");
    s.name = doc.text(root, "name");
    s.description = doc.text_or(root, "description", "");
    s.map_path = detail::resolve_relative(path, doc.text(root, "map"));
    s.places_path = detail::resolve_relative(path, doc.text(root, "places"));
    const YAML::Node start = doc.need(root, "start");
    if (start.IsScalar()) {
      s.start_place = start.Scalar();
    } else {
      s.start = doc.pose(root, "start");
    }
    s.goal = doc.text_or(root, "goal", "");
    s.start_line = doc.line_of(start);
    s.goal_line = doc.line_of(root["goal"]);
    const double seed = doc.number_or(root, "seed", 1.0);
    if (seed < 0.0 || seed != static_cast<double>(static_cast<std::uint64_t>(seed)) || seed > 9.0e15) {
      doc.fail(root["seed"], "'seed' must be a non-negative integer");
    }
    s.seed = static_cast<std::uint64_t>(seed);
    s.duration_s = doc.number(root, "duration_s");
    if (!(s.duration_s > 0.0) || s.duration_s > 86400.0) doc.fail(root["duration_s"], "'duration_s' must be in (0, 86400]");
    s.battery_soc_pct = doc.number_or(root, "battery_soc_pct", 100.0);
    if (s.battery_soc_pct < 0.0 || s.battery_soc_pct > 100.0) {
      doc.fail(root["battery_soc_pct"], "'battery_soc_pct' must be in 0..100");
    }
    s.occupant_fatigue = doc.number_or(root, "occupant_fatigue", 0.0);
    if (!(s.occupant_fatigue >= 0.0 && s.occupant_fatigue <= 1.0)) {
      doc.fail(root["occupant_fatigue"], "'occupant_fatigue' must be in 0..1");
    }

    const YAML::Node commands = doc.sequence_or_empty(root, "commands");
    for (const auto& item : commands) {
      doc.need_map(commands, item, "a 'commands' entry");
      doc.only_keys(item, {"at_s", "say"}, "a command");
      UserCommand c;
      c.at_s = time_field(doc, item, "at_s", s.duration_s);
      c.text = doc.text(item, "say");
      c.line = doc.line_of(item);
      if (!parse_command_text(c.text, c.kind, c.target)) {
        doc.fail(item["say"], "'say' must be \"go to <place>\", \"stop\" or \"cancel\" (got \"" + c.text + "\")");
      }
      s.commands.push_back(std::move(c));
    }
    for (std::size_t i = 1; i < s.commands.size(); ++i) {
      if (s.commands[i].at_s < s.commands[i - 1].at_s) {
        doc.fail_line(s.commands[i].line, "commands must be in time order ('at_s' decreases)");
      }
    }

    const YAML::Node people = doc.sequence_or_empty(root, "people");
    for (const auto& item : people) {
      doc.need_map(people, item, "a 'people' entry");
      doc.only_keys(item, {"name", "start_s", "speed_mps", "radius_m", "loop", "yields", "path"}, "a person");
      PersonScript p;
      p.name = doc.text(item, "name");
      p.start_s = item["start_s"].IsDefined() ? time_field(doc, item, "start_s", s.duration_s) : 0.0;
      p.speed_mps = doc.number_or(item, "speed_mps", 1.0);
      if (!(p.speed_mps > 0.0) || p.speed_mps > 5.0) doc.fail(item["speed_mps"], "'speed_mps' must be in (0, 5]");
      p.radius_m = doc.number_or(item, "radius_m", 0.25);
      if (p.radius_m < 0.1 || p.radius_m > 1.0) doc.fail(item["radius_m"], "'radius_m' must be in 0.1..1.0");
      p.loop = doc.flag_or(item, "loop", false);
      p.yields = doc.flag_or(item, "yields", true);
      p.path = doc.points(item, "path", 1);
      p.line = doc.line_of(item);
      for (const auto& other : s.people) {
        if (other.name == p.name) doc.fail(item["name"], "duplicate person name '" + p.name + "'");
      }
      s.people.push_back(std::move(p));
    }

    const YAML::Node doors = doc.sequence_or_empty(root, "doors");
    for (const auto& item : doors) {
      doc.need_map(doors, item, "a 'doors' entry");
      doc.only_keys(item, {"at_s", "door", "state"}, "a door event");
      DoorEvent e;
      e.at_s = time_field(doc, item, "at_s", s.duration_s);
      e.door = doc.text(item, "door");
      const std::string st = doc.text(item, "state");
      if (st == "open") {
        e.state = DoorState::kOpen;
      } else if (st == "closed") {
        e.state = DoorState::kClosed;
      } else {
        doc.fail(item["state"], "'state' must be open or closed (got '" + st + "')");
      }
      e.line = doc.line_of(item);
      s.door_events.push_back(std::move(e));
    }

    const YAML::Node faults = doc.sequence_or_empty(root, "faults");
    for (const auto& item : faults) {
      doc.need_map(faults, item, "a 'faults' entry");
      doc.only_keys(item, {"at_s", "kind", "target", "duration_s", "emcy_code", "probability", "delay_ms", "soc_pct"},
                    "a fault");
      FaultInjection f;
      f.at_s = time_field(doc, item, "at_s", s.duration_s);
      f.line = doc.line_of(item);
      const std::string kind = doc.text(item, "kind");
      bool known = false;
      std::string names;
      for (const FaultKind k : kAllFaults) {
        names += std::string(names.empty() ? "" : ", ") + to_string(k);
        if (kind == to_string(k)) {
          f.kind = k;
          known = true;
        }
      }
      if (!known) doc.fail(item["kind"], "unknown fault kind '" + kind + "' (expected one of: " + names + ")");
      f.duration_s = doc.number_or(item, "duration_s", 0.0);
      if (f.duration_s < 0.0) doc.fail(item["duration_s"], "'duration_s' must be >= 0 (0 = until the end)");

      const bool drive = f.kind == FaultKind::kDriveFault || f.kind == FaultKind::kDriveHeartbeatLost;
      if (drive) {
        const std::string t = doc.text(item, "target");
        if (t == "left") {
          f.target = FaultTarget::kLeftDrive;
        } else if (t == "right") {
          f.target = FaultTarget::kRightDrive;
        } else if (t == "both") {
          f.target = FaultTarget::kBothDrives;
        } else {
          doc.fail(item["target"], "'target' of a drive fault must be left, right or both (got '" + t + "')");
        }
      } else if (item["target"].IsDefined()) {
        doc.fail(item["target"], std::string("'target' is only for drive faults, not ") + to_string(f.kind));
      } else if (f.kind == FaultKind::kLaserStale || f.kind == FaultKind::kLaserStuck ||
                 f.kind == FaultKind::kLaserGarbage) {
        f.target = FaultTarget::kLaser;
      } else if (f.kind == FaultKind::kBmsCritical) {
        f.target = FaultTarget::kBms;
      } else if (f.kind == FaultKind::kControllerFreeze) {
        f.target = FaultTarget::kController;
      } else {
        f.target = FaultTarget::kBus;
      }

      auto only_for = [&](const char* key, FaultKind k) {
        if (item[key].IsDefined() && f.kind != k) {
          doc.fail(item[key], std::string("'") + key + "' is only for " + to_string(k) + " faults");
        }
      };
      only_for("emcy_code", FaultKind::kDriveFault);
      only_for("probability", FaultKind::kFrameCorruption);
      only_for("delay_ms", FaultKind::kFrameDelay);
      only_for("soc_pct", FaultKind::kBmsCritical);
      if (f.kind == FaultKind::kDriveFault) {
        f.emcy_code = 0x5441;  // CiA 402 "drive: internal error" stand-in when none is given
        if (item["emcy_code"].IsDefined()) {
          const YAML::Node c = item["emcy_code"];
          const std::string txt = c.IsScalar() ? c.Scalar() : "";
          char* end = nullptr;
          const unsigned long v = std::strtoul(txt.c_str(), &end, 0);
          if (txt.empty() || end == nullptr || *end != '\0' || v == 0 || v > 0xffff) {
            doc.fail(c, "'emcy_code' must be a 16-bit error code, e.g. 0x2310");
          }
          f.emcy_code = static_cast<std::uint16_t>(v);
        }
      }
      if (f.kind == FaultKind::kFrameCorruption) {
        f.probability = doc.number(item, "probability");
        if (!(f.probability > 0.0) || f.probability > 1.0) doc.fail(item["probability"], "'probability' must be in (0, 1]");
      }
      if (f.kind == FaultKind::kFrameDelay) {
        f.delay_ms = doc.number(item, "delay_ms");
        if (!(f.delay_ms > 0.0) || f.delay_ms > 10000.0) doc.fail(item["delay_ms"], "'delay_ms' must be in (0, 10000]");
      }
      if (f.kind == FaultKind::kBmsCritical) {
        f.soc_pct = doc.number_or(item, "soc_pct", 3.0);
        if (f.soc_pct < 0.0 || f.soc_pct > 100.0) doc.fail(item["soc_pct"], "'soc_pct' must be in 0..100");
      }
      if (f.kind == FaultKind::kControllerFreeze && !(f.duration_s > 0.0)) {
        doc.fail(item, "a controller_freeze needs 'duration_s' > 0 (how long the loop stops)");
      }
      s.faults.push_back(f);
    }

    const YAML::Node obstacles = doc.sequence_or_empty(root, "obstacles");
    for (const auto& item : obstacles) {
      doc.need_map(obstacles, item, "an 'obstacles' entry");
      StaticObstacle o = parse_obstacle(doc, item, s.duration_s);
      for (const auto& other : s.obstacles) {
        if (other.name == o.name)
          doc.fail(item["name"], "duplicate obstacle name '" + o.name + "'");
      }
      s.obstacles.push_back(std::move(o));
    }
  } catch (const detail::FieldError& e) {
    return e.error;
  }
  // A start pose is known now (a start place once resolve_scenario found it).
  if (s.start_place.empty()) {
    if (auto e = check_start_clear_of_obstacles(s)) return *e;
  }
  return s;
}

std::optional<LoadError> resolve_scenario(Scenario& s, const Places& places) {
  if (!s.start_place.empty()) {
    const Place* p = places.find_place(s.start_place);
    if (p == nullptr) return LoadError{s.file, s.start_line, "'start' names unknown place '" + s.start_place + "'"};
    s.start = p->pose;
  }
  if (!s.goal.empty() && places.find_place(s.goal) == nullptr) {
    return LoadError{s.file, s.goal_line, "'goal' names unknown place '" + s.goal + "' (not in " + places.file + ")"};
  }
  for (const auto& c : s.commands) {
    if (c.kind == CommandKind::kGoTo && places.find_place(c.target) == nullptr) {
      return LoadError{s.file, c.line, "command \"" + c.text + "\": unknown place '" + c.target + "'"};
    }
  }
  for (const auto& e : s.door_events) {
    if (places.find_door(e.door) == nullptr) {
      return LoadError{s.file, e.line, "door event: unknown door '" + e.door + "'"};
    }
  }
  return check_start_clear_of_obstacles(s);
}

Result<ScenarioWorld> load_scenario_world(const std::string& scenario_path, const MapLoadOptions& options) {
  auto s = load_scenario(scenario_path);
  if (!s.ok()) return s.error();
  auto map = load_map(s->map_path, options);
  if (!map.ok()) return map.error();
  auto places = load_places(s->places_path);
  if (!places.ok()) return places.error();
  if (auto e = check_places_against_map(*places, map->grid)) return *e;
  if (auto e = resolve_scenario(*s, *places)) return *e;
  auto free_at = [&](Point2 p) {
    int ix = 0;
    int iy = 0;
    return map->grid.world_to_cell(p, ix, iy) && map->grid.cell(ix, iy) == CellClass::kFree;
  };
  if (!free_at({s->start.x_m, s->start.y_m})) {
    return LoadError{s->file, s->start_line, "'start' is not on a free cell of " + s->map_path};
  }
  for (const auto& p : s->people) {
    for (std::size_t i = 0; i < p.path.size(); ++i) {
      if (!free_at(p.path[i])) {
        return LoadError{s->file, p.line,
                         "person '" + p.name + "': path point " + std::to_string(i) + " is not on a free cell of the map"};
      }
    }
  }
  for (const auto& o : s->obstacles) {
    for (const Point2 corner :
         {o.min, Point2{o.max.x_m, o.min.y_m}, o.max, Point2{o.min.x_m, o.max.y_m}}) {
      int ix = 0;
      int iy = 0;
      if (!map->grid.world_to_cell(corner, ix, iy)) {
        return LoadError{s->file, o.line,
                         "obstacle '" + o.name + "': box corner (" + num(corner.x_m) + ", " +
                             num(corner.y_m) + ") is off the map " + s->map_path};
      }
    }
  }
  return ScenarioWorld{std::move(*s), std::move(*map), std::move(*places)};
}

}  // namespace marca::sim
