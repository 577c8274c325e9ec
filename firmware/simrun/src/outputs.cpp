// Output formatting and the gnuplot call.
#include "marca/version.hpp"
#include "marca/simrun/outputs.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

namespace marca::simrun {

namespace {

// -0.0000 and 0.0000 print differently; a value that rounds to zero is 0.
double clean(double v, double quantum) {
  return std::fabs(v) < quantum / 2.0 ? 0.0 : v;
}

// JSON numbers at a fixed precision (so the file does not depend on the last
// bits of a double's shortest representation across compilers).
double round_to(double v, double digits) {
  if (!std::isfinite(v)) return 0.0;
  const double k = std::pow(10.0, digits);
  return clean(std::round(v * k) / k, 1.0 / k);
}

}  // namespace

std::size_t format_trajectory_row(const TrajectoryRow& r, char* buf, std::size_t size) {
  if (size == 0) return 0;
  const int n = std::snprintf(
      buf, size, "%.3f,%.4f,%.4f,%.4f,%.4f,%.4f,%.*s,%.3f\n", r.t_s, clean(r.x_m, 1e-4),
      clean(r.y_m, 1e-4), clean(r.theta_rad, 1e-4), clean(r.v_mps, 1e-4), clean(r.w_rad_s, 1e-4),
      static_cast<int>(r.skill.size()), r.skill.data(), clean(r.min_range_m, 1e-3));
  if (n <= 0) return 0;
  return std::min(static_cast<std::size_t>(n), size - 1);
}

std::string format_trajectory_row(const TrajectoryRow& r) {
  char buf[256];
  return std::string(buf, format_trajectory_row(r, buf, sizeof buf));
}

std::string format_acl_line(double t_s, std::string_view fipa) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f ", t_s);
  std::string line = buf;
  line.append(fipa);
  line += '\n';
  return line;
}

std::string format_summary_json(const MissionSummary& s) {
  nlohmann::ordered_json j;
  j["version"] = std::string(marca::version::text());
  j["scenario"] = s.scenario;
  j["mode"] = s.mode;
  j["seed"] = s.seed;
  j["goal"] = s.goal;
  j["arrived"] = s.arrived;
  j["stop_reason"] = s.stop_reason;
  j["collisions"] = s.collisions;
  auto events = nlohmann::ordered_json::array();
  for (const CollisionRecord& c : s.collision_events) {
    events.push_back({{"t_s", round_to(c.t_s, 3)},
                      {"x_m", round_to(c.x_m, 3)},
                      {"y_m", round_to(c.y_m, 3)},
                      {"kind", c.kind},
                      {"what", c.what}});
  }
  j["collision_events"] = events;
  j["sim_time_s"] = round_to(s.sim_time_s, 3);
  j["wall_time_s"] = round_to(s.wall_time_s, 3);
  j["real_time_factor"] = s.wall_time_s > 0.0 ? round_to(s.sim_time_s / s.wall_time_s, 1) : 0.0;
  j["distance_m"] = round_to(s.distance_m, 3);
  j["path_length_m"] = round_to(s.path_length_m, 3);
  j["min_clearance_m"] = round_to(s.min_clearance_m, 3);
  j["navigation"] = {{"local_paths", s.navigation.local_paths},
                     {"excuses", s.navigation.excuses},
                     {"excuses_heard", s.navigation.excuses_heard},
                     {"ways_cleared", s.navigation.ways_cleared},
                     {"human_offers", s.navigation.human_offers},
                     {"plans", s.navigation.plans},
                     {"blocked_marks", s.navigation.blocked_marks},
                     {"planner_max_ms", round_to(s.navigation.planner_max_ms, 3)},
                     {"planner_total_ms", round_to(s.navigation.planner_total_ms, 3)}};
  j["localisation"] = {{"max_error_m", round_to(s.localisation.max_error_m, 4)},
                       {"rms_error_m", round_to(s.localisation.rms_error_m, 4)},
                       {"max_heading_error_rad", round_to(s.localisation.max_heading_error_rad, 4)},
                       {"samples", s.localisation.samples}};
  j["human_interventions"] = s.human_interventions;
  auto skills = nlohmann::ordered_json::object();
  for (const auto& [name, t] : s.skill_time_s) skills[name] = round_to(t, 3);
  j["skill_time_s"] = skills;
  j["total_reward"] = s.total_reward;
  j["learner_reward"] = s.learner_reward;
  j["remaining_route_m"] = round_to(s.remaining_route_m, 3);
  j["decisions"] = s.decisions;
  {
    nlohmann::ordered_json u = nlohmann::ordered_json::object();
    for (const auto& [name, n] : s.unit_choices) u[name] = n;
    j["unit_choices"] = u;
  }
  j["agents"] = {{"healthy", s.agents_healthy},
                 {"task_facts_left", s.task_facts_left},
                 {"active_units_left", s.active_units_left},
                 {"open_conversations_left", s.open_conversations_left}};
  auto faults = nlohmann::ordered_json::array();
  for (const FaultRecord& f : s.faults) {
    faults.push_back({{"at_s", round_to(f.at_s, 3)},
                      {"duration_s", round_to(f.duration_s, 3)},
                      {"kind", f.kind},
                      {"target", f.target},
                      {"stopped", f.stopped},
                      {"reaction_s", round_to(f.reaction_s, 3)},
                      {"standstill_s", round_to(f.standstill_s, 3)},
                      {"reaction", f.reaction},
                      {"drive_states", f.drive_states}});
  }
  j["faults"] = faults;
  j["cycles"] = s.cycles;
  j["safety_stops"] = s.safety_stops;
  j["final_safety_reason"] = s.final_safety_reason;
  j["final_hal_reason"] = s.final_hal_reason;
  j["final_pose"] = {{"x_m", round_to(s.final_x_m, 3)},
                     {"y_m", round_to(s.final_y_m, 3)},
                     {"theta_rad", round_to(s.final_theta_rad, 3)}};
  j["final_speed_mps"] = round_to(s.final_speed_mps, 3);
  j["battery_soc_pct"] = round_to(s.battery_soc_pct, 3);
  if (!s.timing_json.empty()) {
    j["timing"] = nlohmann::ordered_json::parse(s.timing_json, nullptr, false);
  }
  if (!s.chair_json.empty()) {
    j["chair"] = nlohmann::ordered_json::parse(s.chair_json, nullptr, false);
  }
  return j.dump(2) + "\n";
}

bool render_trajectory_png(const std::string& script, const sim::MapInfo& map,
                           const sim::OccupancyGrid& grid, const std::string& csv,
                           const std::vector<std::string>& skills, const std::string& title,
                           const std::string& png, std::string& error) {
  // The PGM's raster is the last width*height bytes (P5, 8 bit); gnuplot reads
  // it as a raw array after the header.
  std::error_code ec;
  const auto size = std::filesystem::file_size(map.image_path, ec);
  const auto raster =
      static_cast<std::uintmax_t>(grid.width()) * static_cast<std::uintmax_t>(grid.height());
  if (ec || size < raster) {
    error = "cannot read the map image " + map.image_path + " as 8-bit PGM";
    return false;
  }
  std::string modes;
  for (const std::string& s : skills) modes += (modes.empty() ? "" : " ") + s;
  const std::string vars =
      "pgm=" + gp_string(map.image_path) + "; csv=" + gp_string(csv) + "; png=" + gp_string(png) +
      "; title_text=" + gp_string(title) + "; skills=" + gp_string(modes) +
      "; res=" + std::to_string(map.resolution_m) + "; ox=" + std::to_string(map.origin.x_m) +
      "; oy=" + std::to_string(map.origin.y_m) + "; wpx=" + std::to_string(grid.width()) +
      "; hpx=" + std::to_string(grid.height()) + "; skip=" + std::to_string(size - raster);
  return run_gnuplot(script, vars, error);
}

std::string gp_string(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

namespace {
std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'')
      q += "'\\''";
    else
      q += c;
  }
  return q + "'";
}
}  // namespace

bool run_gnuplot(const std::string& script, const std::string& vars, std::string& error) {
  if (!std::filesystem::exists(script)) {
    error = "plot script not found: " + script;
    return false;
  }
  const std::string cmd = "gnuplot -e " + shell_quote(vars) + " " + shell_quote(script) + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) {
    error = "cannot run gnuplot";
    return false;
  }
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  const int st = pclose(p);
  if (st != 0) {
    error = "gnuplot failed (" + std::to_string(WIFEXITED(st) ? WEXITSTATUS(st) : -1) + ") on " +
            script + (out.empty() ? std::string(" (is gnuplot installed?)") : ": " + out);
    return false;
  }
  return true;
}

}  // namespace marca::simrun
