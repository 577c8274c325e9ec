// The run's output files: trajectory.csv, acl.log, summary.json and the
// gnuplot rendering of trajectory.png. Deterministic formatting (fixed
// precision, C locale, no wall-clock values except summary.json wall_time_s).
#pragma once

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "marca/sim/map.hpp"
#include "marca/simrun/mission.hpp"

namespace marca::simrun {

inline constexpr const char* kTrajectoryHeader =
    "t_s,x_m,y_m,theta_rad,v_mps,w_rad_s,skill,min_range_m\n";

struct TrajectoryRow {
  double t_s{0.0};
  double x_m{0.0};
  double y_m{0.0};
  double theta_rad{0.0};
  double v_mps{0.0};
  double w_rad_s{0.0};
  std::string_view skill;
  double min_range_m{0.0};  // nearest laser return the controller saw (its last scan)
};

// One CSV line (with '\n'), fixed precision.
[[nodiscard]] std::string format_trajectory_row(const TrajectoryRow& r);
// The same into buf (no allocation); returns the characters written (at most size - 1).
std::size_t format_trajectory_row(const TrajectoryRow& r, char* buf, std::size_t size);

// One acl.log line: "<sim time s> <FIPA string form>\n".
// gnuplot: a string literal for `-e` variables, and one run of `script` with
// them (false and `error` with gnuplot's own words when it fails). Shared by
// the trajectory plot and the experiment's figures.
[[nodiscard]] std::string gp_string(const std::string& s);
[[nodiscard]] bool run_gnuplot(const std::string& script, const std::string& vars,
                               std::string& error);

[[nodiscard]] std::string format_acl_line(double t_s, std::string_view fipa);

// summary.json, keys in a fixed order (2-space indent).
[[nodiscard]] std::string format_summary_json(const MissionSummary& s);

// Renders trajectory.png: the map PGM as background and the path coloured by
// skill. False with `error` when gnuplot is missing or fails (not fatal).
[[nodiscard]] bool render_trajectory_png(const std::string& script, const sim::MapInfo& map,
                                         const sim::OccupancyGrid& grid, const std::string& csv,
                                         const std::vector<std::string>& skills,
                                         const std::string& title, const std::string& png,
                                         std::string& error);

}  // namespace marca::simrun
