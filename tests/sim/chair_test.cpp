// The ODE chair: kinematics of the differential drive, stopping, collisions
// with walls, doors, the scenario's obstacles and people, clearance, power
// and determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <thread>

#include "marca/sim/world.hpp"
#include "test_files.hpp"
#include "world_fixture.hpp"

namespace marca::sim {
namespace {

void run(World& w, double seconds) {
  const auto n = static_cast<int>(std::lround(seconds / 0.001));
  for (int i = 0; i < n; ++i) w.step();
}

void drive(World& w, double left_rad_s, double right_rad_s) {
  w.set_wheel_velocity(0, left_rad_s);
  w.set_wheel_velocity(1, right_rad_s);
}

TEST(Chair, RestsStillWhenNotCommanded) {
  const Map m = test::box_room(10, 10);
  World w(m, nullptr);
  w.set_chair_pose({5, 5, 0.3});
  run(w, 2.0);
  EXPECT_NEAR(w.pose().x_m, 5.0, 1e-3);
  EXPECT_NEAR(w.pose().y_m, 5.0, 1e-3);
  EXPECT_NEAR(w.pose().theta_rad, 0.3, 1e-3);
  EXPECT_LT(w.chair_tilt_rad(), 0.02);
  EXPECT_TRUE(w.collisions().empty());
}

TEST(Chair, DrivesStraightAtWheelSpeedTimesRadius) {
  const Map m = test::box_room(20, 10);
  World w(m, nullptr);
  w.set_chair_pose({2, 5, 0});
  drive(w, 5.0, 5.0);
  run(w, 2.0);  // accelerate
  const Pose2 p0 = w.pose();
  const double t0 = w.time_s();
  run(w, 4.0);
  const Pose2 p1 = w.pose();
  const double v = (p1.x_m - p0.x_m) / (w.time_s() - t0);
  EXPECT_NEAR(v, 5.0 * 0.17, 0.02 * 0.85);  // v = omega * r within 2 %
  EXPECT_NEAR(w.twist().vx_mps, 0.85, 0.02);
  EXPECT_NEAR(p1.y_m, 5.0, 0.01);
  EXPECT_NEAR(p1.theta_rad, 0.0, 0.005);
  EXPECT_NEAR(w.twist().wz_rad_s, 0.0, 0.01);
  // Encoders: both wheels turn at the commanded rate and count up.
  EXPECT_NEAR(w.wheel_state(0).velocity_rad_s, 5.0, 0.05);
  EXPECT_NEAR(w.wheel_state(1).velocity_rad_s, 5.0, 0.05);
  EXPECT_NEAR(w.wheel_state(0).position_rad, (p1.x_m - 2.0) / 0.17, 0.5);
  EXPECT_GT(w.motor_power_w(), 0.0);  // rolling resistance of the casters
  EXPECT_TRUE(w.collisions().empty());
}

TEST(Chair, OppositeWheelsTurnInPlace) {
  const Map m = test::box_room(10, 10);
  World w(m, nullptr);
  w.set_chair_pose({5, 5, 0});
  drive(w, 3.0, -3.0);  // left forward, right back: clockwise
  run(w, 1.0);
  const double expected_wz = -(3.0 * 0.17 * 2.0) / 0.56;
  EXPECT_NEAR(w.twist().wz_rad_s, expected_wz, 0.05 * std::fabs(expected_wz));
  EXPECT_NEAR(w.twist().vx_mps, 0.0, 0.01);
  run(w, 3.0);
  EXPECT_NEAR(w.pose().x_m, 5.0, 0.02);
  EXPECT_NEAR(w.pose().y_m, 5.0, 0.02);
}

TEST(Chair, ArcMatchesDifferentialDriveKinematics) {
  const Map m = test::box_room(20, 20);
  World w(m, nullptr);
  w.set_chair_pose({10, 10, 0});
  drive(w, 2.0, 4.0);
  run(w, 2.0);
  const double v = (2.0 + 4.0) * 0.17 / 2.0;
  const double wz = (4.0 - 2.0) * 0.17 / 0.56;
  EXPECT_NEAR(w.twist().vx_mps, v, 0.02 * v);
  EXPECT_NEAR(w.twist().wz_rad_s, wz, 0.03 * wz);
}

TEST(Chair, StopsWhenCommandedZero) {
  const Map m = test::box_room(20, 10);
  World w(m, nullptr);
  w.set_chair_pose({2, 5, 0});
  drive(w, 8.0, 8.0);
  run(w, 2.0);
  ASSERT_GT(w.twist().vx_mps, 1.2);
  drive(w, 0.0, 0.0);
  run(w, 1.5);
  EXPECT_NEAR(w.twist().vx_mps, 0.0, 1e-3);
  const Pose2 stopped = w.pose();
  run(w, 1.0);
  EXPECT_NEAR(w.pose().x_m, stopped.x_m, 1e-3);
  EXPECT_LT(w.chair_tilt_rad(), 0.1);  // braking at the torque limit must not tip the chair
}

TEST(Chair, FreeWheelsWithoutTorque) {
  const Map m = test::box_room(10, 10);
  World w(m, nullptr);
  w.set_chair_pose({5, 5, 0});
  w.set_wheel_torque_limit(0, 0.0);
  w.set_wheel_torque_limit(1, 0.0);
  drive(w, 5.0, 5.0);
  run(w, 1.0);
  EXPECT_NEAR(w.pose().x_m, 5.0, 1e-3);
  EXPECT_NEAR(w.motor_power_w(), 0.0, 1e-6);
}

TEST(Chair, TorqueLimitBoundsAcceleration) {
  const Map m = test::box_room(20, 10);
  World w(m, nullptr);
  w.set_chair_pose({2, 5, 0});
  w.set_wheel_torque_limit(0, 10.0);
  w.set_wheel_torque_limit(1, 10.0);
  drive(w, 8.0, 8.0);
  run(w, 0.2);
  // a <= 2 * tau / (r * m) = 20 / (0.17 * 135) = 0.87 m/s^2, so v(0.2 s) < 0.18 m/s.
  EXPECT_LT(w.twist().vx_mps, 0.18);
  EXPECT_GT(w.twist().vx_mps, 0.10);
  EXPECT_NEAR(std::fabs(w.wheel_state(0).torque_nm), 10.0, 0.5);
}

TEST(Chair, CollidesWithAWallAndReportsIt) {
  const Map m = test::box_room(6, 6);
  World w(m, nullptr);
  w.set_chair_pose({3, 3, 0});
  drive(w, 4.0, 4.0);
  run(w, 5.0);
  ASSERT_FALSE(w.collisions().empty());
  const Collision& c = w.collisions().front();
  EXPECT_EQ(c.kind, HitKind::kWall);
  EXPECT_EQ(c.what, "wall");
  EXPECT_NEAR(c.contact.x_m, 6.0, 0.05);  // the east wall's face
  // Front of the chair (0.6 m ahead of the axle) at the wall: 3 + 0.68 t = 5.4.
  EXPECT_GT(c.time_s, 3.3);
  EXPECT_LT(c.time_s, 3.9);
  EXPECT_NEAR(c.chair.x_m, 5.4, 0.05);
  EXPECT_TRUE(w.in_contact());
  EXPECT_EQ(w.collision_count(), w.collisions().size());
  EXPECT_LT(w.pose().x_m, 5.45);  // the wall holds
  EXPECT_NEAR(w.min_clearance_m(), 0.0, 0.03);
}

TEST(Chair, ClearanceToTheNearestWall) {
  const Map m = test::box_room(6, 6);
  World w(m, nullptr);
  w.set_chair_pose({3, 1.0, 0});  // footprint's right side at y = 0.65
  run(w, 0.01);
  EXPECT_NEAR(w.clearance_m(), 0.65, 0.03);
  EXPECT_NEAR(w.min_clearance_m(), 0.65, 0.03);
}

Places one_door(DoorState state, bool opener) {
  Places p;
  p.places.push_back(Place{"a", "room", {1, 1, 0}, "", 0.5, {}, 1});
  p.places.push_back(Place{"b", "room", {5, 1, 0}, "", 0.5, {}, 2});
  Door d;
  d.name = "door-x";
  d.between = {"a", "b"};
  d.segment = {Point2{4.0, 0.0}, Point2{4.0, 6.0}};
  d.state = state;
  d.opener = opener;
  p.doors.push_back(d);
  return p;
}

TEST(Chair, ClosedDoorBlocksAndOpenDoorLetsThrough) {
  const Map m = test::box_room(8, 6);
  const Places places = one_door(DoorState::kClosed, false);
  World w(m, &places);
  w.set_chair_pose({2, 3, 0});
  EXPECT_FALSE(w.door_is_open("door-x"));
  EXPECT_FALSE(w.trigger_door_opener("door-x"));  // no opener fitted
  drive(w, 3.0, 3.0);
  run(w, 4.0);
  ASSERT_EQ(w.collisions().size(), 1u);
  EXPECT_EQ(w.collisions()[0].kind, HitKind::kDoor);
  EXPECT_EQ(w.collisions()[0].what, "door-x");
  EXPECT_LT(w.pose().x_m, 3.45);
  ASSERT_TRUE(w.open_door("door-x"));
  run(w, 2.0);
  EXPECT_GT(w.pose().x_m, 4.0);
  EXPECT_FALSE(w.open_door("no-such-door"));
}

TEST(Chair, DoorOpenerOpensOnlyFittedDoors) {
  const Map m = test::box_room(8, 6);
  const Places places = one_door(DoorState::kClosed, true);
  World w(m, &places);
  EXPECT_TRUE(w.trigger_door_opener("door-x"));
  EXPECT_TRUE(w.door_is_open("door-x"));
  EXPECT_TRUE(w.close_door("door-x"));
  EXPECT_FALSE(w.door_is_open("door-x"));
}

TEST(Chair, ScenarioDoorEventsApplyAtTheirTime) {
  const Map m = test::box_room(8, 6);
  const Places places = one_door(DoorState::kOpen, false);
  World w(m, &places);
  Scenario s;
  s.start = {2, 3, 0};
  s.door_events.push_back(DoorEvent{0.0, "door-x", DoorState::kClosed, 1});
  s.door_events.push_back(DoorEvent{1.0, "door-x", DoorState::kOpen, 2});
  w.apply_scenario(s);
  EXPECT_FALSE(w.door_is_open("door-x"));
  run(w, 0.999);
  EXPECT_FALSE(w.door_is_open("door-x"));
  run(w, 0.002);
  EXPECT_TRUE(w.door_is_open("door-x"));
}

TEST(Chair, PersonWalkingIntoTheChairIsACollision) {
  const Map m = test::box_room(10, 6);
  World w(m, nullptr);
  w.set_chair_pose({5, 3, 0});
  PersonScript p;
  p.name = "walker";
  p.start_s = 0.5;
  p.speed_mps = 1.0;
  p.radius_m = 0.25;
  p.path = {{5.2, 0.5}, {5.2, 5.5}};
  w.add_person(p);
  EXPECT_NEAR(w.person_positions()[0].y_m, 0.5, 1e-9);
  run(w, 4.0);
  ASSERT_FALSE(w.collisions().empty());
  EXPECT_EQ(w.collisions()[0].kind, HitKind::kPerson);
  EXPECT_EQ(w.collisions()[0].what, "walker");
  // The person reaches the chair's right side (y = 2.65) at 0.5 + (2.65 - 0.25 - 0.5) = 2.4 s.
  EXPECT_NEAR(w.collisions()[0].time_s, 2.4, 0.1);
}

StaticObstacle obstacle(const char* name, Point2 lo, Point2 hi, double from_s = 0.0,
                        double until_s = std::numeric_limits<double>::infinity()) {
  StaticObstacle o;
  o.name = name;
  o.min = lo;
  o.max = hi;
  o.from_s = from_s;
  o.until_s = until_s;
  return o;
}

TEST(Chair, CollidesWithAnObstacleAndReportsItAndItsClearance) {
  const Map m = test::box_room(10, 6);
  World w(m, nullptr);
  w.set_chair_pose({3, 3, 0});  // the front at x = 3.6
  w.add_obstacle(obstacle("cart", {5.0, 2.5}, {5.6, 3.5}));
  EXPECT_TRUE(w.obstacle_is_present("cart"));
  EXPECT_FALSE(w.obstacle_is_present("no-such-obstacle"));
  run(w, 0.01);
  EXPECT_NEAR(w.clearance_m(), 1.4, 1e-3);  // nearer than the walls (2.5 behind, 2.65 aside)
  EXPECT_NEAR(w.min_clearance_m(), 1.4, 1e-3);
  drive(w, 4.0, 4.0);
  run(w, 4.0);
  ASSERT_EQ(w.collisions().size(), 1u);
  const Collision& c = w.collisions().front();
  EXPECT_EQ(c.kind, HitKind::kObstacle);
  EXPECT_STREQ(to_string(c.kind), "obstacle");
  EXPECT_EQ(c.what, "cart");
  EXPECT_NEAR(c.contact.x_m, 5.0, 0.05);  // its near face
  EXPECT_NEAR(c.chair.x_m, 4.4, 0.05);
  EXPECT_TRUE(w.in_contact());
  EXPECT_EQ(w.collision_count(), 1u);
  EXPECT_LT(w.pose().x_m, 4.45);  // the obstacle holds
  EXPECT_NEAR(w.min_clearance_m(), 0.0, 0.01);
}

TEST(Chair, ScenarioObstaclesComeAndGoAtTheirTimes) {
  const Map m = test::box_room(8, 6);
  World w(m, nullptr);
  Scenario s;
  s.start = {2, 3, 0};  // the rear 1.5 m from the wall behind, the front at x = 2.6
  s.obstacles.push_back(obstacle("box", {4.0, 2.5}, {4.5, 3.5}, 0.5, 1.5));
  w.apply_scenario(s);
  EXPECT_FALSE(w.obstacle_is_present("box"));
  EXPECT_NEAR(w.clearance_m(), 1.5, 0.03);
  run(w, 0.499);
  EXPECT_FALSE(w.obstacle_is_present("box"));
  run(w, 0.002);
  EXPECT_TRUE(w.obstacle_is_present("box"));
  EXPECT_NEAR(w.clearance_m(), 1.4, 1e-3);
  run(w, 0.998);
  EXPECT_TRUE(w.obstacle_is_present("box"));
  run(w, 0.002);
  EXPECT_FALSE(w.obstacle_is_present("box"));
  EXPECT_NEAR(w.clearance_m(), 1.5, 0.03);
  // Gone, it is no obstacle: the chair drives through where it stood.
  drive(w, 4.0, 4.0);
  run(w, 4.0);
  EXPECT_GT(w.pose().x_m, 4.6);
  EXPECT_TRUE(w.collisions().empty());
}

TEST(Chair, AnObstacleDueWhereTheChairStandsComesOnceTheChairHasLeft) {
  const Map m = test::box_room(10, 6);
  World w(m, nullptr);
  Scenario s;
  s.start = {5, 3, 0};  // the front at x = 5.6
  s.obstacles.push_back(obstacle("cart", {5.3, 2.8}, {5.5, 3.2}, 0.1));
  w.apply_scenario(s);
  run(w, 0.5);
  EXPECT_FALSE(w.obstacle_is_present("cart"));
  EXPECT_NEAR(w.pose().x_m, 5.0, 1e-3);  // not pushed away by a box inside it
  drive(w, -4.0, -4.0);                  // back away
  run(w, 1.0);
  EXPECT_LT(w.pose().x_m, 4.6);
  EXPECT_TRUE(w.obstacle_is_present("cart"));
  EXPECT_TRUE(w.collisions().empty());
  EXPECT_GT(w.clearance_m(), 0.05);
}

TEST(Chair, PeopleFollowTheirScript) {
  const Map m = test::box_room(10, 6);
  World w(m, nullptr);
  w.set_chair_pose({1, 1, 0});
  PersonScript p;
  p.name = "p";
  p.start_s = 1.0;
  p.speed_mps = 0.5;
  p.path = {{2, 3}, {4, 3}, {4, 5}};
  p.loop = true;
  w.add_person(p);
  run(w, 1.0);
  EXPECT_NEAR(w.person_positions()[0].x_m, 2.0, 1e-6);
  run(w, 4.0);  // 2 m along: at the corner
  EXPECT_NEAR(w.person_positions()[0].x_m, 4.0, 1e-3);
  EXPECT_NEAR(w.person_positions()[0].y_m, 3.0, 1e-3);
  run(w, 2.0);  // 1 m further up
  EXPECT_NEAR(w.person_positions()[0].y_m, 4.0, 1e-3);
  run(w, 4.0);  // 5 m walked: past the end (4 m) and 1 m along the first leg again
  EXPECT_NEAR(w.person_positions()[0].x_m, 3.0, 1e-3);
  EXPECT_NEAR(w.person_positions()[0].y_m, 3.0, 1e-3);
}

// A walker of 0.25 m at 1 m/s who gives way to the chair, from t = 0.
PersonScript yielding_walker(std::vector<Point2> path) {
  PersonScript p;
  p.name = "walker";
  p.yields = true;
  p.speed_mps = 1.0;
  p.radius_m = 0.25;
  p.path = std::move(path);
  return p;
}

// A yielding person who meets the chair stands, then steps aside on the side
// away from it; once the chair has gone by they walk on, back on their path.
TEST(People, AYieldingPersonStandsThenStepsAsideAndWalksOnOnceThePathIsClear) {
  const Map m = test::box_room(10, 4);
  World w(m, nullptr);
  w.set_chair_pose({5, 1.7, 0});  // the chair circle's centre at (5.25, 1.7), below the path
  w.add_person(yielding_walker({{9.0, 2.3}, {1.0, 2.3}}));
  run(w, 3.6);  // reaches the yield distance (1.2 m from the circle's centre) at about 2.3 s
  const Point2 stood = w.person_positions()[0];
  EXPECT_NEAR(std::hypot(stood.x_m - 5.25, stood.y_m - 1.7), 1.2, 0.05);
  EXPECT_NEAR(stood.y_m, 2.3, 1e-6);  // not yet 2 s of waiting
  run(w, 3.0);
  const Point2 aside = w.person_positions()[0];
  EXPECT_NEAR(aside.x_m, stood.x_m, 1e-6);  // stands ...
  EXPECT_GT(aside.y_m, 2.3 + 0.9);          // ... aside, away from the chair (up to 1 m, walls allowing)
  EXPECT_LT(aside.y_m, 4.0 - 0.25);
  // The chair goes by (placed behind them): they walk on and return to the path.
  w.set_chair_pose({8.5, 1.0, 0});
  run(w, 8.0);
  const Point2 end = w.person_positions()[0];
  EXPECT_LT(end.x_m, 2.0);
  EXPECT_NEAR(end.y_m, 2.3, 1e-6);
  EXPECT_TRUE(w.collisions().empty());
}

// A person already off their path who is held again, now with the chair on
// the side they stepped to, stays on that side: crossing the path would walk
// through the chair's way (it did, into a chair's rear corner, in the
// experiment).
TEST(People, APersonAsideNeverCrossesThePathTowardTheOtherSide) {
  const Map m = test::box_room(10, 4);
  World w(m, nullptr);
  w.set_chair_pose({5, 1.7, 0});
  w.add_person(yielding_walker({{9.0, 2.3}, {1.0, 2.3}}));
  run(w, 6.6);  // standing aside above the path (y > 3.2), as in the test before
  ASSERT_GT(w.person_positions()[0].y_m, 3.2);
  w.set_chair_pose({8.5, 1.0, 0});  // the chair goes by: they walk on, still aside
  run(w, 0.3);
  const Point2 on = w.person_positions()[0];
  ASSERT_LT(on.x_m, 6.45);
  ASSERT_GT(on.y_m, 3.0);
  // The chair comes toward them on their side of the path, beside the wall
  // above it: they are held, and the side away from the chair is now the
  // other one, across the path.
  w.set_chair_pose({on.x_m - 1.5, on.y_m + 0.2, 0});
  double lowest = on.y_m;
  for (int k = 0; k < 60; ++k) {  // 6 s: held, then aside again
    run(w, 0.1);
    lowest = std::min(lowest, w.person_positions()[0].y_m);
  }
  EXPECT_GT(lowest, 2.9);  // never back across toward y < 2.3
  EXPECT_TRUE(w.collisions().empty());
}

// In a corridor too narrow to pass, the person walks back to where there is
// room (a niche, like a doorway) and steps into it; they never touch the chair.
TEST(People, InANarrowCorridorTheyWalkBackToRoomAndStepInThere) {
  Map m = test::box_room(12, 4);
  // A 1.4 m corridor (y 1.3 .. 2.7) with a niche above it at x 8 .. 9.
  for (int y = 0; y < m.grid.height(); ++y) {
    for (int x = 0; x < m.grid.width(); ++x) {
      const double xm = m.info.origin.x_m + (x + 0.5) * m.info.resolution_m;
      const double ym = m.info.origin.y_m + (y + 0.5) * m.info.resolution_m;
      const bool niche = xm > 8.0 && xm < 9.0 && ym > 2.7;
      if ((ym < 1.3 || ym > 2.7) && !niche) m.grid.set(x, y, CellClass::kOccupied, 100);
    }
  }
  World w(m, nullptr);
  w.set_chair_pose({4, 1.9, 0});
  w.add_person(yielding_walker({{11.0, 2.1}, {1.0, 2.1}}));
  double closest = 1e9;
  double max_y = 0.0;
  double x_at_max_y = 0.0;
  for (int k = 0; k < 200; ++k) {  // 20 s
    run(w, 0.1);
    const Point2 q = w.person_positions()[0];
    closest = std::min(closest, std::hypot(q.x_m - 4.25, q.y_m - 1.9));
    if (q.y_m > max_y) {
      max_y = q.y_m;
      x_at_max_y = q.x_m;
    }
  }
  EXPECT_GT(max_y, 2.1 + 0.6);  // into the niche
  EXPECT_GT(x_at_max_y, 8.0);
  EXPECT_LT(x_at_max_y, 9.0);
  EXPECT_GE(closest, 0.65 + 0.25 + 0.3 - 0.05);  // held at the yield distance, never nearer
  EXPECT_TRUE(w.collisions().empty());
}

std::vector<Pose2> trajectory() {
  const auto map = load_map(test::kSimDir + "/worlds/lab/lab.yaml");
  EXPECT_TRUE(map.ok());
  World w(*map, nullptr);
  w.set_chair_pose({8.0, 8.0, 0.0});
  std::vector<Pose2> out;
  for (int i = 0; i < 6000; ++i) {
    // A wandering command sequence that also hits the lab bench.
    const double t = i * 0.001;
    w.set_wheel_velocity(0, 4.0 + 2.0 * std::sin(t));
    w.set_wheel_velocity(1, 4.0 + 2.0 * std::cos(1.3 * t));
    w.step();
    if (i % 50 == 0) out.push_back(w.pose());
  }
  return out;
}

TEST(Chair, DeterministicByteIdenticalTrajectories) {
  const auto a = trajectory();
  // Another world alive in between must not change anything.
  {
    const Map m = test::box_room(5, 5);
    World other(m, nullptr);
    other.set_wheel_velocity(0, 3.0);
    for (int i = 0; i < 500; ++i) other.step();
  }
  const auto b = trajectory();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(Pose2)), 0);
  EXPECT_GT(std::hypot(a.back().x_m - a.front().x_m, a.back().y_m - a.front().y_m), 1.0);
}

TEST(Chair, PowerAtCruiseIsRollingResistanceOverEfficiency) {
  const Map m = test::box_room(30, 10);
  World w(m, nullptr);
  w.set_chair_pose({2, 5, 0});
  drive(w, 5.0, 5.0);
  run(w, 3.0);
  // P = c_rr * m * g * v / eta = 0.015 * 135 * 9.81 * 0.85 / 0.8 = 21 W.
  EXPECT_NEAR(w.motor_power_w(), 21.1, 4.0);
  EXPECT_NEAR(w.mechanical_power_w(), 16.9, 3.0);
  // Accelerating costs more; braking regenerates.
  drive(w, 8.0, 8.0);
  w.step();
  EXPECT_GT(w.motor_power_w(), 200.0);
  run(w, 2.0);
  drive(w, 0.0, 0.0);
  w.step();
  EXPECT_LT(w.motor_power_w(), -100.0);
}

TEST(Chair, CoastingChairSlowsDownAndStops) {
  const Map m = test::box_room(30, 10);
  World w(m, nullptr);
  w.set_chair_pose({2, 5, 0});
  drive(w, 5.0, 5.0);
  run(w, 2.0);
  w.set_wheel_torque_limit(0, 0.0);
  w.set_wheel_torque_limit(1, 0.0);
  run(w, 1.0);
  // a = c_rr * g = 0.147 m/s^2: 0.85 -> about 0.70 m/s after 1 s.
  EXPECT_NEAR(w.twist().vx_mps, 0.85 - 0.147, 0.05);
  run(w, 8.0);
  EXPECT_LT(w.twist().vx_mps, 0.01);
}

TEST(Chair, InvalidCallsAreCountedNotApplied) {
  const Map m = test::box_room(10, 10);
  World w(m, nullptr);
  w.set_chair_pose({5, 5, 0});
  w.set_wheel_velocity(2, 1.0);
  w.set_wheel_velocity(0, std::nan(""));
  w.set_wheel_torque_limit(1, std::numeric_limits<double>::infinity());
  w.step(0.0);
  w.step(-1.0);
  w.step(1.0);
  EXPECT_EQ(w.rejected_calls(), 6u);
  EXPECT_EQ(w.steps(), 0u);
  run(w, 0.5);
  EXPECT_NEAR(w.pose().x_m, 5.0, 1e-3);
  EXPECT_TRUE(std::isfinite(w.pose().x_m));
}

TEST(Chair, BuiltOnOneThreadSteppedOnAnother) {
  const Map m = test::box_room(10, 10);
  World w(m, nullptr);
  w.set_chair_pose({5, 5, 0});
  drive(w, 3.0, 3.0);
  std::thread t([&] { run(w, 1.0); });
  t.join();
  EXPECT_GT(w.pose().x_m, 5.3);
}

TEST(Chair, DefaultWorldHasMergedStaticBoxes) {
  const auto map = load_map(test::kSimDir + "/worlds/lab/lab.yaml");
  ASSERT_TRUE(map.ok());
  World w(*map, nullptr);
  EXPECT_GT(w.static_box_count(), 10u);
  EXPECT_LT(w.static_box_count(), 400u);
}

}  // namespace
}  // namespace marca::sim
