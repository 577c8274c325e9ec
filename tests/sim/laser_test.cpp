// The simulated laser: exact ranges in a known room, max range, the noise's
// statistics and determinism, and dynamic bodies (people, doors, the
// scenario's obstacles) in the scan.
#include "marca/sim/laser.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "marca/sim/world.hpp"
#include "test_files.hpp"
#include "world_fixture.hpp"

namespace marca::sim {
namespace {

LaserParams exact() {
  LaserParams p;
  p.noise_sigma_m = 0.0;
  return p;
}

// Beam index closest to `angle` (chair frame) for the default 541 x 0.5 degree scan.
std::size_t beam(double angle_deg) { return static_cast<std::size_t>(std::lround((angle_deg + 135.0) / 0.5)); }

TEST(Laser, ScanLayoutMatchesTheHalContract) {
  const Map m = test::box_room(6, 4);
  World w(m, nullptr);
  w.set_chair_pose({3, 2, 0});
  Laser laser(exact());
  hal::LaserScan scan;
  laser.scan(w, 123'000'000, scan);
  EXPECT_EQ(scan.beam_count, 541);
  EXPECT_EQ(scan.seq, 1u);
  EXPECT_EQ(scan.stamp_ns, 123'000'000);
  EXPECT_NEAR(scan.angle_min_rad, -135.0 * M_PI / 180.0, 1e-6);
  EXPECT_NEAR(scan.angle_increment_rad, 0.5 * M_PI / 180.0, 1e-7);
  EXPECT_FLOAT_EQ(scan.range_max_m, 20.0f);
  laser.scan(w, 223'000'000, scan);
  EXPECT_EQ(scan.seq, 2u);
  EXPECT_EQ(laser.period_ns(), 100'000'000);
}

TEST(Laser, KnownRangesInABoxRoom) {
  const Map m = test::box_room(6, 4);  // interior x 0..6, y 0..4
  World w(m, nullptr);
  w.set_chair_pose({3, 2, 0});  // laser at (3.45, 2)
  Laser laser(exact());
  hal::LaserScan scan;
  laser.scan(w, 0, scan);
  EXPECT_NEAR(scan.ranges_m[beam(0)], 6.0 - 3.45, 1e-4);
  EXPECT_NEAR(scan.ranges_m[beam(90)], 2.0, 1e-4);
  EXPECT_NEAR(scan.ranges_m[beam(-90)], 2.0, 1e-4);
  EXPECT_NEAR(scan.ranges_m[beam(45)], std::min(2.55 / std::cos(M_PI / 4), 2.0 / std::sin(M_PI / 4)), 1e-4);
  EXPECT_NEAR(scan.ranges_m[beam(135)], 2.0 / std::sin(M_PI / 4), 1e-4);  // back-left corner side: min(3.45/cos, 2/sin)
  // Rotating the chair rotates the scan.
  w.set_chair_pose({3, 2, M_PI / 2});  // laser at (3, 2.45) facing +y
  laser.scan(w, 0, scan);
  EXPECT_NEAR(scan.ranges_m[beam(0)], 4.0 - 2.45, 1e-4);
  EXPECT_NEAR(scan.ranges_m[beam(-90)], 3.0, 1e-4);
}

TEST(Laser, NothingInRangeReadsMaxRange) {
  const Map m = test::box_room(60, 60, 0.1);
  World w(m, nullptr);
  w.set_chair_pose({30, 30, 0});
  LaserParams p = exact();
  p.range_max_m = 8.0;
  Laser laser(p);
  hal::LaserScan scan;
  laser.scan(w, 0, scan);
  for (std::size_t i = 0; i < scan.beam_count; ++i) EXPECT_FLOAT_EQ(scan.ranges_m[i], 8.0f) << i;
}

TEST(Laser, NoiseIsGaussianWithTheConfiguredSigma) {
  const Map m = test::box_room(6, 4);
  World w(m, nullptr);
  w.set_chair_pose({3, 2, 0});
  LaserParams p;
  p.noise_sigma_m = 0.02;
  p.seed = 77;
  Laser laser(p);
  hal::LaserScan scan;
  double sum = 0.0;
  double sum2 = 0.0;
  int n = 0;
  int within_1_sigma = 0;
  for (int k = 0; k < 40; ++k) {
    laser.scan(w, k, scan);
    for (std::size_t i = beam(-30); i <= beam(30); ++i) {
      const double a = (static_cast<double>(i) * 0.5 - 135.0) * M_PI / 180.0;
      const double truth = 2.55 / std::cos(a);
      const double e = static_cast<double>(scan.ranges_m[i]) - truth;
      sum += e;
      sum2 += e * e;
      within_1_sigma += std::fabs(e) < 0.02 ? 1 : 0;
      ++n;
    }
  }
  const double mean = sum / n;
  const double sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.002);
  EXPECT_NEAR(sd, 0.02, 0.002);
  EXPECT_NEAR(static_cast<double>(within_1_sigma) / n, 0.683, 0.03);
}

TEST(Laser, SameSeedSameScanDifferentSeedDifferentScan) {
  const Map m = test::box_room(6, 4);
  World w(m, nullptr);
  w.set_chair_pose({3, 2, 0.2});
  LaserParams p;
  p.seed = 5;
  Laser a(p);
  Laser b(p);
  p.seed = 6;
  Laser c(p);
  hal::LaserScan sa;
  hal::LaserScan sb;
  hal::LaserScan sc;
  a.scan(w, 0, sa);
  b.scan(w, 0, sb);
  c.scan(w, 0, sc);
  EXPECT_EQ(sa.ranges_m, sb.ranges_m);
  EXPECT_NE(sa.ranges_m, sc.ranges_m);
}

TEST(Laser, APersonAppearsInTheScan) {
  const Map m = test::box_room(10, 6);
  World w(m, nullptr);
  w.set_chair_pose({2, 3, 0});  // laser at (2.45, 3)
  Laser laser(exact());
  hal::LaserScan scan;
  laser.scan(w, 0, scan);
  EXPECT_NEAR(scan.ranges_m[beam(0)], 10.0 - 2.45, 1e-4);
  PersonScript p;
  p.name = "standing";
  p.radius_m = 0.3;
  p.path = {{5.0, 3.0}};
  w.add_person(p);
  laser.scan(w, 0, scan);
  EXPECT_NEAR(scan.ranges_m[beam(0)], 5.0 - 0.3 - 2.45, 1e-3);
  // The person's width: beams at +-5 degrees (0.22 m off-axis at 2.5 m) still hit it.
  EXPECT_LT(scan.ranges_m[beam(5)], 3.0f);
  EXPECT_LT(scan.ranges_m[beam(-5)], 3.0f);
  EXPECT_GT(scan.ranges_m[beam(10)], 7.0f);
}

TEST(Laser, ClosedDoorsAreSeenOpenDoorsAreNot) {
  const Map m = test::box_room(8, 6);
  Places places;
  places.places.push_back(Place{"a", "room", {1, 1, 0}, "", 0.5, {}, 1});
  places.places.push_back(Place{"b", "room", {5, 1, 0}, "", 0.5, {}, 2});
  Door d;
  d.name = "door-x";
  d.between = {"a", "b"};
  d.segment = {Point2{4.0, 0.0}, Point2{4.0, 6.0}};
  d.state = DoorState::kClosed;
  places.doors.push_back(d);
  World w(m, &places);
  w.set_chair_pose({2, 3, 0});
  Laser laser(exact());
  hal::LaserScan scan;
  laser.scan(w, 0, scan);
  EXPECT_NEAR(scan.ranges_m[beam(0)], 4.0 - 0.025 - 2.45, 1e-3);  // the leaf is 5 cm thick
  ASSERT_TRUE(w.open_door("door-x"));
  laser.scan(w, 0, scan);
  EXPECT_NEAR(scan.ranges_m[beam(0)], 8.0 - 2.45, 1e-4);
}

TEST(Laser, AnObstacleIsSeenWhileItIsThere) {
  const Map m = test::box_room(10, 6);
  World w(m, nullptr);
  Scenario s;
  s.start = {2, 3, 0};  // laser at (2.45, 3)
  StaticObstacle cart;
  cart.name = "cart";
  cart.min = {5.0, 2.6};
  cart.max = {5.8, 3.4};
  cart.from_s = 0.5;
  cart.until_s = 1.0;
  s.obstacles.push_back(cart);
  w.apply_scenario(s);
  Laser laser(exact());
  hal::LaserScan scan;
  laser.scan(w, 0, scan);
  EXPECT_FALSE(w.obstacle_is_present("cart"));
  EXPECT_NEAR(scan.ranges_m[beam(0)], 10.0 - 2.45, 1e-4);  // not there yet: the far wall
  for (int i = 0; i < 600; ++i) w.step();
  ASSERT_TRUE(w.obstacle_is_present("cart"));
  laser.scan(w, 0, scan);
  EXPECT_NEAR(scan.ranges_m[beam(0)], 5.0 - 2.45, 2e-3);  // its near face
  // Its width: 0.4 m either side at 2.55 m is 8.9 degrees.
  EXPECT_NEAR(scan.ranges_m[beam(8)], 2.55 / std::cos(8.0 * M_PI / 180.0), 2e-3);
  EXPECT_NEAR(scan.ranges_m[beam(-8)], 2.55 / std::cos(8.0 * M_PI / 180.0), 2e-3);
  EXPECT_GT(scan.ranges_m[beam(10)], 7.0f);
  EXPECT_GT(scan.ranges_m[beam(-10)], 7.0f);
  // Gone at until_s.
  for (int i = 0; i < 500; ++i) w.step();
  EXPECT_FALSE(w.obstacle_is_present("cart"));
  laser.scan(w, 0, scan);
  EXPECT_NEAR(scan.ranges_m[beam(0)], 10.0 - 2.45, 2e-3);
}

TEST(Laser, DefaultWorldScanFromTheLab) {
  const auto map = load_map(test::kSimDir + "/worlds/lab/lab.yaml");
  ASSERT_TRUE(map.ok());
  const auto places = load_places(test::kSimDir + "/worlds/lab/places.yaml");
  ASSERT_TRUE(places.ok());
  World w(*map, &*places);
  w.set_chair_pose({8.0, 8.0, 0.0});  // lab place, facing east; laser at (8.45, 8)
  Laser laser(exact());
  hal::LaserScan scan;
  laser.scan(w, 0, scan);
  // East: the lab bench starts at x = 15.5 (it spans y 7.5..8.3).
  EXPECT_NEAR(scan.ranges_m[beam(0)], 15.5 - 8.45, 0.051);
  // North: the corridor wall at y = 9.9.
  EXPECT_NEAR(scan.ranges_m[beam(90)], 9.9 - 8.0, 0.051);
}

}  // namespace
}  // namespace marca::sim
