// VFH+ on synthetic scans, and driving around a box; pure pursuit on a
// straight line and through a turn.
#include <gtest/gtest.h>

#include <numbers>

#include "marca/agents/navigational/vfh.hpp"
#include "world.hpp"

namespace marca::agents::navigational {
namespace {

using testing::add_rect;
using testing::cast;
using testing::Wall;

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(Vfh, CorridorGoesStraight) {
  std::vector<Wall> w{{{-1, 1.0}, {12, 1.0}}, {{-1, -1.0}, {12, -1.0}}};
  VfhPlus vfh;
  const VfhResult r = vfh.step(cast(Pose2{}, w), 0.0, 0.3);
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.direction_rad, 0.0, 3 * kDeg);
  EXPECT_GT(r.v_mps, 0.0);
}

TEST(Vfh, WallAheadTurnsAway) {
  std::vector<Wall> w{{{1.5, -4}, {1.5, 4}}};
  VfhPlus vfh;
  const VfhResult r = vfh.step(cast(Pose2{}, w), 0.0, 0.0);
  // Straight ahead is blocked: either a sideways valley or none at all.
  if (r.ok) {
    EXPECT_GT(std::fabs(r.direction_rad), 45 * kDeg);
    EXPECT_LT(r.v_mps, 0.2);
  }
  EXPECT_TRUE(vfh.masked()[VfhPlus::sector_of(0.0)]);
}

TEST(Vfh, GapInAWallIsTheValley) {
  // Wall 1.2 m ahead with a 1.6 m gap centred on the heading; goal 30 deg left.
  std::vector<Wall> w{{{1.2, -4}, {1.2, -0.8}}, {{1.2, 0.8}, {1.2, 4}}};
  VfhPlus vfh;
  const VfhResult r = vfh.step(cast(Pose2{}, w), 30 * kDeg, 0.2);
  ASSERT_TRUE(r.ok);
  EXPECT_LT(std::fabs(r.direction_rad), 15 * kDeg);
  EXPECT_TRUE(vfh.masked()[VfhPlus::sector_of(30 * kDeg)]);
  EXPECT_FALSE(vfh.masked()[VfhPlus::sector_of(0.0)]);
}

TEST(Vfh, HysteresisKeepsAMiddleSectorAsItWas) {
  VfhConfig c;
  VfhPlus vfh(c);
  // A post whose magnitude is between the thresholds: free when first seen ...
  std::vector<Wall> mid{{{2.1, -0.05}, {2.1, 0.05}}};  // centre distance ~1.85 m: m ~1.15
  (void)vfh.step(cast(Pose2{}, mid), 0.0, 0.0);
  EXPECT_FALSE(vfh.binary()[VfhPlus::sector_of(0.0)]);
  // ... blocked once it came close ...
  std::vector<Wall> close{{{1.2, -0.05}, {1.2, 0.05}}};
  (void)vfh.step(cast(Pose2{}, close), 0.0, 0.0);
  EXPECT_TRUE(vfh.binary()[VfhPlus::sector_of(0.0)]);
  // ... and still blocked at the middle distance again.
  (void)vfh.step(cast(Pose2{}, mid), 0.0, 0.0);
  EXPECT_TRUE(vfh.binary()[VfhPlus::sector_of(0.0)]);
}

TEST(Vfh, TurningCircleMasksTheSideObstacleAtSpeed) {
  // A post ahead-left: at speed the chair cannot turn left past it (the
  // directions beyond it are masked although the histogram is free there).
  std::vector<Wall> w;
  add_rect(w, 0.85, 0.65, 0.95, 0.75);
  VfhPlus slow;
  VfhPlus fast;
  (void)slow.step(cast(Pose2{}, w), 80 * kDeg, 0.0);
  (void)fast.step(cast(Pose2{}, w), 80 * kDeg, 0.6);
  std::size_t masked_slow = 0;
  std::size_t masked_fast = 0;
  for (std::size_t k = 0; k < kVfhSectors; ++k) {
    masked_slow += slow.masked()[k] ? 1u : 0u;
    masked_fast += fast.masked()[k] ? 1u : 0u;
  }
  EXPECT_GT(masked_fast, masked_slow);
  EXPECT_FALSE(fast.binary()[VfhPlus::sector_of(100 * kDeg)]);
  EXPECT_TRUE(fast.masked()[VfhPlus::sector_of(100 * kDeg)]);
  EXPECT_FALSE(slow.masked()[VfhPlus::sector_of(100 * kDeg)]);
}

TEST(Vfh, DrivesAroundABox) {
  std::vector<Wall> w;
  add_rect(w, 2.5, -0.4, 3.0, 0.4);
  const Point2 goal{6.0, 0.0};
  Pose2 p{};
  VfhPlus vfh;
  double speed = 0.0;
  double min_clear = 1e9;
  bool arrived = false;
  for (int k = 0; k < 1500 && !arrived; ++k) {
    const Point2 g = to_chair(p, goal);
    const VfhResult r = vfh.step(cast(p, w, static_cast<std::uint32_t>(k)), std::atan2(g.y_m, g.x_m), speed);
    speed = r.v_mps;
    testing::integrate(p, r.v_mps, r.omega_rad_s, 0.05);
    const double cx = p.x_m + 0.25 * std::cos(p.theta_rad);
    const double cy = p.y_m + 0.25 * std::sin(p.theta_rad);
    for (const Wall& e : w) min_clear = std::min(min_clear, testing::distance(e, cx, cy));
    arrived = std::hypot(goal.x_m - p.x_m, goal.y_m - p.y_m) < 0.3;
  }
  EXPECT_TRUE(arrived) << p.x_m << " " << p.y_m;
  EXPECT_GT(min_clear, 0.35);  // the chair's half width: no contact
}

// A 1.0 m door in a 0.2 m wall 2 m ahead of the start: the full enlargement (0.55 m)
// closes it, the narrow-passage fallback (0.40 m) finds it and drives it slowly.
std::vector<Wall> door_wall() {
  std::vector<Wall> w;
  add_rect(w, 2.0, -30.0, 2.2, -0.5);  // long: no way around
  add_rect(w, 2.0, 0.5, 2.2, 30.0);
  return w;
}

TEST(Vfh, NarrowFallbackOpensAOneMetreDoor) {
  const std::vector<Wall> w = door_wall();
  VfhPlus vfh;
  const VfhResult r = vfh.step(cast(Pose2{0.5, 0.0, 0.0}, w), 0.0, 0.2);
  EXPECT_TRUE(vfh.masked()[VfhPlus::sector_of(0.0)]);  // closed to the full enlargement
  ASSERT_TRUE(r.ok);
  EXPECT_TRUE(r.narrow);
  EXPECT_LT(std::fabs(r.direction_rad), 5 * kDeg);
  EXPECT_LE(r.v_mps, vfh.config().narrow_v_max_mps);
  // The fallback off: no way through.
  VfhConfig off;
  off.narrow_radius_m = 0.0;
  VfhPlus wide(off);
  const VfhResult rw = wide.step(cast(Pose2{0.5, 0.0, 0.0}, w), 0.0, 0.2);
  EXPECT_FALSE(rw.narrow);
  if (rw.ok) {
    EXPECT_GT(std::fabs(rw.direction_rad), 30 * kDeg);
  }
}

// The fallback passes narrow places on the way; it does not sidestep into
// them. In a 1.8 m corridor blocked 1.0 m ahead (a person), with a 1.0 m
// office door on the left beside the chair, the narrow histogram sees the
// door (about 90 deg off the goal) but the fallback does not take it.
TEST(Vfh, NarrowFallbackDoesNotSidestepIntoASideDoor) {
  std::vector<Wall> w;
  w.push_back({{-5.0, -0.9}, {20.0, -0.9}});  // right wall
  w.push_back({{-5.0, 0.9}, {-0.3, 0.9}});    // left wall, a door from x -0.3 to 0.7
  w.push_back({{0.7, 0.9}, {20.0, 0.9}});
  w.push_back({{-0.3, 0.9}, {-0.3, 3.0}});    // the office behind the door
  w.push_back({{0.7, 0.9}, {0.7, 3.0}});
  add_rect(w, 1.25, -0.9, 1.55, 0.9);        // the blocker ahead, wall to wall
  VfhPlus vfh;
  VfhResult r{};
  for (std::uint32_t k = 1; k <= 3; ++k) r = vfh.step(cast(Pose2{0.0, 0.0, 0.0}, w, k), 0.0, 0.0);
  EXPECT_FALSE(r.narrow);
  bool side_open = false;
  for (std::size_t k = 0; k < kVfhSectors; ++k) {
    const double a = VfhPlus::sector_angle(k);
    if (a > 1.2 && a < 2.1 && !vfh.narrow_masked()[k]) side_open = true;
  }
  EXPECT_TRUE(side_open);  // the door is there for the narrow histogram
  VfhConfig any = VfhConfig{};
  any.narrow_max_goal_gap_rad = 3.2;  // without the gate it would take it
  VfhPlus loose(any);
  for (std::uint32_t k = 1; k <= 3; ++k) r = loose.step(cast(Pose2{0.0, 0.0, 0.0}, w, k), 0.0, 0.0);
  EXPECT_TRUE(r.narrow);
  EXPECT_GT(r.direction_rad, 1.2);
}

struct DoorRun {
  bool arrived{false};
  bool contact{false};
  bool narrow_used{false};
  double min_clearance_m{1e9};
  double max_v_in_door_mps{0.0};
};

DoorRun drive_through_door(const VfhConfig& cfg) {
  const std::vector<Wall> w = door_wall();
  const Point2 goal{4.5, 0.0};
  Pose2 p{0.0, 0.15, 0.1};  // a little off the door's axis and turned
  VfhPlus vfh(cfg);
  DoorRun out;
  double speed = 0.0;
  for (int k = 0; k < 1500 && !out.arrived; ++k) {
    const Point2 g = to_chair(p, goal);
    const VfhResult r = vfh.step(cast(p, w, static_cast<std::uint32_t>(k)), std::atan2(g.y_m, g.x_m), speed);
    out.narrow_used = out.narrow_used || r.narrow;
    speed = r.v_mps;
    testing::integrate(p, r.v_mps, r.omega_rad_s, 0.05);
    out.min_clearance_m = std::min(out.min_clearance_m, testing::footprint_clearance(p, w, out.contact));
    if (p.x_m > 1.0 && p.x_m < 1.9) out.max_v_in_door_mps = std::max(out.max_v_in_door_mps, r.v_mps);
    out.arrived = std::hypot(goal.x_m - p.x_m, goal.y_m - p.y_m) < 0.3;
  }
  return out;
}

TEST(Vfh, DrivesThroughAOneMetreDoorOnlyWithTheNarrowFallback) {
  const DoorRun r = drive_through_door(VfhConfig{});
  EXPECT_TRUE(r.arrived);
  EXPECT_TRUE(r.narrow_used);
  EXPECT_FALSE(r.contact);
  EXPECT_GT(r.min_clearance_m, 0.05);
  EXPECT_LE(r.max_v_in_door_mps, VfhConfig{}.narrow_v_max_mps + 1e-9);
  VfhConfig off;
  off.narrow_radius_m = 0.0;
  const DoorRun w = drive_through_door(off);
  EXPECT_FALSE(w.arrived);
  EXPECT_FALSE(w.narrow_used);
}

TEST(PurePursuit, ConvergesOnAStraightLine) {
  PurePursuit pp;
  const std::array<Point2, 2> line{Point2{0, 0}, Point2{10, 0}};
  ASSERT_TRUE(pp.set_path(line));
  Pose2 p{0.0, 0.6, 0.0};
  double v = 0.0;
  bool done = false;
  double late_err = 0.0;
  for (int k = 0; k < 2000 && !done; ++k) {
    const PursuitOutput o = pp.step(p, v);
    done = o.done;
    v = o.v_mps;
    testing::integrate(p, o.v_mps, o.omega_rad_s, 0.05);
    if (p.x_m > 5.0) late_err = std::max(late_err, std::fabs(p.y_m));
  }
  EXPECT_TRUE(done);
  EXPECT_LT(late_err, 0.05);
  EXPECT_NEAR(p.x_m, 10.0, 0.2);
}

TEST(PurePursuit, FollowsATurnAndSlowsInIt) {
  PurePursuit pp;
  const std::array<Point2, 3> path{Point2{0, 0}, Point2{5, 0}, Point2{5, 5}};
  ASSERT_TRUE(pp.set_path(path));
  Pose2 p{};
  double v = 0.0;
  bool done = false;
  double max_dev = 0.0;
  double v_straight = 0.0;
  double v_corner = 1e9;
  for (int k = 0; k < 4000 && !done; ++k) {
    const PursuitOutput o = pp.step(p, v);
    done = o.done;
    v = o.v_mps;
    if (p.x_m > 1.5 && p.x_m < 3.0 && p.y_m < 0.1) v_straight = std::max(v_straight, o.v_mps);
    if (std::fabs(o.curvature) > 0.5) v_corner = std::min(v_corner, o.v_mps);
    testing::integrate(p, o.v_mps, o.omega_rad_s, 0.05);
    const double dev = std::min(testing::distance({{0, 0}, {5, 0}}, p.x_m, p.y_m),
                                testing::distance({{5, 0}, {5, 5}}, p.x_m, p.y_m));
    max_dev = std::max(max_dev, dev);
  }
  EXPECT_TRUE(done);
  EXPECT_LT(max_dev, 0.5);
  EXPECT_LT(v_corner, v_straight);
  EXPECT_NEAR(p.y_m, 5.0, 0.2);
}

TEST(PurePursuit, RejectsEmptyAndOversizedPaths) {
  PurePursuit pp;
  EXPECT_FALSE(pp.set_path({}));
  std::vector<Point2> big(kMaxWaypoints + 1);
  EXPECT_FALSE(pp.set_path(big));
  std::vector<Point2> full(kMaxWaypoints);
  for (std::size_t i = 0; i < full.size(); ++i) full[i] = Point2{0.1 * static_cast<double>(i), 0.0};
  EXPECT_TRUE(pp.set_path(full));
  EXPECT_EQ(pp.size(), kMaxWaypoints);
}

}  // namespace
}  // namespace marca::agents::navigational
