// The local planner: window, scan, goal on the route, search.
#include "marca/agents/navigational/local_planner.hpp"

#include <algorithm>
#include <cmath>

namespace marca::agents::navigational {
namespace {
// The route point `ahead_m` beyond the chair's projection onto it, kept
// inside `half_m` of the chair (the window), and its index after.
Point2 route_point_ahead(const Point2* r, std::size_t n, const Pose2& pose, double ahead_m,
                         double half_m) noexcept {
  // Projection: the nearest point of any segment.
  std::size_t seg = 0;
  double t_best = 0.0;
  double d_best = 1e18;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double dx = r[k + 1].x_m - r[k].x_m;
    const double dy = r[k + 1].y_m - r[k].y_m;
    const double l2 = dx * dx + dy * dy;
    double t = l2 > 0.0 ? ((pose.x_m - r[k].x_m) * dx + (pose.y_m - r[k].y_m) * dy) / l2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    const double px = r[k].x_m + t * dx - pose.x_m;
    const double py = r[k].y_m + t * dy - pose.y_m;
    if (px * px + py * py < d_best) {
      d_best = px * px + py * py;
      seg = k;
      t_best = t;
    }
  }
  Point2 p{r[seg].x_m + t_best * (r[seg + 1].x_m - r[seg].x_m),
           r[seg].y_m + t_best * (r[seg + 1].y_m - r[seg].y_m)};
  double left = ahead_m;
  Point2 last_inside = p;
  for (std::size_t k = seg; k + 1 < n && left > 0.0; ++k) {
    const Point2 b = r[k + 1];
    const double l = std::hypot(b.x_m - p.x_m, b.y_m - p.y_m);
    const auto steps = static_cast<int>(std::ceil(std::min(l, left) / 0.05));
    for (int s = 1; s <= steps; ++s) {
      const double u = std::min(1.0, 0.05 * s / std::max(l, 1e-9));
      const Point2 q{p.x_m + u * (b.x_m - p.x_m), p.y_m + u * (b.y_m - p.y_m)};
      if (std::fabs(q.x_m - pose.x_m) > half_m || std::fabs(q.y_m - pose.y_m) > half_m)
        return last_inside;
      last_inside = q;
    }
    left -= l;
    p = b;
  }
  return last_inside;
}
}  // namespace

planner::GridStatus LocalPlanner::plan(const world::GridView* map, const hal::LaserScan& scan,
                                       const Pose2& pose, const Point2* route,
                                       std::size_t route_count, LocalPath& out,
                                       bool* replanned) noexcept {
  const LocalPath previous = out;
  out = LocalPath{};
  if (replanned != nullptr) *replanned = true;
  ++plans_;
  if (route == nullptr || route_count < 2) {
    ++failures_;
    return planner::GridStatus::kGoalOutside;
  }
  const double side_m = cfg_.cell_m * kLocalSide;
  const double half = side_m / 2.0;
  world::GridView g{};
  g.width = kLocalSide;
  g.height = kLocalSide;
  g.resolution_m = cfg_.cell_m;
  g.origin_x_m = pose.x_m - half;
  g.origin_y_m = pose.y_m - half;
  g.origin_yaw_rad = 0.0;
  g.cells = cells_.data();
  // The static map under the window (outside it: unknown). Without a map,
  // what the laser cannot see (behind the chair) is unknown too: no way out
  // is planned through space nobody has looked at.
  const bool have_map = map != nullptr && map->valid();
  const double fov_lo = static_cast<double>(scan.angle_min_rad);
  const double fov_hi =
      fov_lo + static_cast<double>(scan.angle_increment_rad) *
                   static_cast<double>(scan.beam_count > 0 ? scan.beam_count - 1 : 0);
  const double hc = std::cos(pose.theta_rad);
  const double hs = std::sin(pose.theta_rad);
  for (std::uint32_t row = 0; row < kLocalSide; ++row) {
    for (std::uint32_t col = 0; col < kLocalSide; ++col) {
      const double x = g.origin_x_m + (col + 0.5) * cfg_.cell_m;
      const double y = g.origin_y_m + (row + 0.5) * cfg_.cell_m;
      std::int8_t v = world::GridView::kUnknown;
      std::uint32_t mc = 0;
      std::uint32_t mr = 0;
      if (have_map) {
        if (map->to_cell(x, y, mc, mr)) v = map->at(mc, mr);
      } else {
        const double dx = x - pose.x_m;
        const double dy = y - pose.y_m;
        const double lx = hc * dx + hs * dy - cfg_.laser_x_m;  // in the laser's frame
        const double ly = -hs * dx + hc * dy;
        const double bearing = std::atan2(ly, lx);
        const bool own = std::hypot(dx, dy) < 0.5;  // the chair's own cells
        if (own || (bearing >= fov_lo && bearing <= fov_hi)) v = 0;
      }
      cells_[static_cast<std::size_t>(row) * kLocalSide + col] = v;
    }
  }
  // What the laser sees now.
  const double c = std::cos(pose.theta_rad);
  const double s = std::sin(pose.theta_rad);
  for (std::size_t i = 0; i < scan.beam_count && i < scan.ranges_m.size(); ++i) {
    const double r = static_cast<double>(scan.ranges_m[i]);
    if (!std::isfinite(r) || r < 0.03 || r >= static_cast<double>(scan.range_max_m)) continue;
    const double a = static_cast<double>(scan.angle_min_rad) +
                     static_cast<double>(i) * static_cast<double>(scan.angle_increment_rad);
    const double lx = cfg_.laser_x_m + r * std::cos(a);
    const double ly = r * std::sin(a);
    std::uint32_t col = 0;
    std::uint32_t row = 0;
    if (g.to_cell(pose.x_m + c * lx - s * ly, pose.y_m + s * lx + c * ly, col, row)) {
      cells_[static_cast<std::size_t>(row) * kLocalSide + col] = 100;
    }
  }
  planner::CostmapConfig cc = cfg_.costmap;
  cc.cell_m = 0.0;  // the window's own cell
  // No on-the-spot turn checks here: round an obstacle the chair swerves a
  // few tens of degrees while it drives, slowly, and the Sentry judges every
  // command against the footprint and the rear swing. The lethal band keeps
  // the half width clear along the whole path.
  cc.check_turns = false;
  if (planner_.configure(g, cc) != planner::GridStatus::kOk) {
    ++failures_;
    return planner::GridStatus::kNoGrid;
  }
  // The path being followed, if still clear: from the chair to its next
  // point ahead and on along it (the lethal band of this scan and the map).
  if (previous.count >= 2) {
    std::size_t next = 1;
    double best = 1e18;
    for (std::size_t k = 1; k < previous.count; ++k) {
      const double d =
          std::hypot(previous.points[k].x_m - pose.x_m, previous.points[k].y_m - pose.y_m);
      if (d < best) {
        best = d;
        next = k;
      }
    }
    bool clear = planner_.line_of_sight(pose.x_m, pose.y_m, previous.points[next].x_m,
                                        previous.points[next].y_m);
    for (std::size_t k = next; clear && k + 1 < previous.count; ++k) {
      clear = planner_.line_of_sight(previous.points[k].x_m, previous.points[k].y_m,
                                     previous.points[k + 1].x_m, previous.points[k + 1].y_m);
    }
    if (clear) {
      out = previous;
      if (replanned != nullptr) *replanned = false;
      return planner::GridStatus::kOk;
    }
  }
  // The goal: on the route ahead, moved on along it while it is lethal (the
  // obstacle may stand on it), within the window.
  const double margin = 0.3;
  planner::GridStatus st = planner::GridStatus::kGoalBlocked;
  for (double ahead = cfg_.rejoin_ahead_m;
       ahead <= half * 2.0 && st == planner::GridStatus::kGoalBlocked; ahead += 0.3) {
    Point2 goal = route_point_ahead(route, route_count, pose, ahead, half - margin);
    // The route's point may lie on what blocks it (at the window's edge the
    // point stops moving on): the nearest free spot round it, 1 m at most.
    for (int ring = 1; ring <= 10 && planner_.blocked_at(goal.x_m, goal.y_m); ++ring) {
      bool found = false;
      for (int dy = -ring; dy <= ring && !found; ++dy) {
        for (int dx = -ring; dx <= ring && !found; ++dx) {
          if (std::abs(dx) != ring && std::abs(dy) != ring) continue;
          const Point2 q{goal.x_m + 0.1 * dx, goal.y_m + 0.1 * dy};
          if (std::fabs(q.x_m - pose.x_m) > half - margin ||
              std::fabs(q.y_m - pose.y_m) > half - margin)
            continue;
          if (!planner_.blocked_at(q.x_m, q.y_m)) {
            goal = q;
            found = true;
          }
        }
      }
    }
    st = planner_.plan(pose.x_m, pose.y_m, goal.x_m, goal.y_m, path_);
    if (st == planner::GridStatus::kGoalBlocked && ahead > cfg_.rejoin_ahead_m + 2.0) break;
  }
  if (st != planner::GridStatus::kOk) {
    ++failures_;
    return st;
  }
  for (std::size_t k = 0; k < path_.count && k < out.points.size(); ++k) {
    out.points[k] = Point2{path_.points[k].x_m, path_.points[k].y_m};
  }
  out.count = std::min<std::size_t>(path_.count, out.points.size());
  out.length_m = path_.length_m;
  out.min_clearance_m = path_.min_clearance_m;
  return st;
}

}  // namespace marca::agents::navigational
