// RealWorld: missions through maps that look like what users bring (SLAM
// output: ragged walls, speckle, unknown cells inside furniture, 3-5 cm cells;
// sim/worlds/README.md), each run once in lockstep through the same team
// marca-fw hosts. Every one must arrive with no collision; the ward's must
// pass the cart and the bed in its corridor, the depot's must turn into a
// 1.8 m aisle between racks, the floor's must cross a whole hospital floor.
// Each prints its row of the table in docs/navigation.md.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "marca/simrun/mission.hpp"

namespace {

namespace fs = std::filesystem;

struct Sample {
  double t, x, y;
};

struct WorldRun {
  nlohmann::json s;
  std::vector<Sample> path;
};

// One shipped scenario in lockstep; its summary.json (and the out folder).
WorldRun run_scenario(const std::string& name) {
  marca::simrun::MissionOptions o;
  o.scenario_path = std::string(MARCA_SOURCE_DIR) + "/sim/scenarios/" + name + ".yaml";
  const fs::path dir =
      fs::temp_directory_path() / ("marca_realworld_" + std::to_string(getpid())) / name;
  fs::remove_all(dir);
  o.out_dir = dir.string();
  o.quiet = true;
  o.progress = false;
  o.plot = false;
  const marca::simrun::MissionResult r = marca::simrun::run_mission(o);
  EXPECT_EQ(r.exit_code, 0) << r.error;
  WorldRun out;
  std::ifstream in(dir / "summary.json");
  std::stringstream ss;
  ss << in.rdbuf();
  out.s = nlohmann::json::parse(ss.str(), nullptr, false);
  return out;
}

WorldRun run_world(const std::string& world) {
  WorldRun out = run_scenario("realworld_" + world);
  const fs::path dir = fs::temp_directory_path() / ("marca_realworld_" + std::to_string(getpid())) /
                       ("realworld_" + world);
  std::ifstream csv(dir / "trajectory.csv");
  std::string line;
  std::getline(csv, line);  // header
  while (std::getline(csv, line)) {
    Sample p{};
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf", &p.t, &p.x, &p.y) == 3) out.path.push_back(p);
  }
  return out;
}

// The row of the table (docs/navigation.md), and the checks every world shares.
void expect_arrived_safely(const std::string& world, const WorldRun& r) {
  const nlohmann::json& s = r.s;
  ASSERT_TRUE(s.is_object()) << world << ": no summary";
  const nlohmann::json& loc = s["localisation"];
  // world | arrived | time | distance | min clearance | collisions | planner (longest step, wall
  // clock) | localisation max | rms
  std::printf("| %s | %s | %.1f s | %.1f m | %.2f m | %d | %.1f ms | %.3f m | %.3f m |\n",
              world.c_str(), s["arrived"].get<bool>() ? "yes" : "no", s["sim_time_s"].get<double>(),
              s["distance_m"].get<double>(), s["min_clearance_m"].get<double>(),
              s["collisions"].get<int>(), s["navigation"]["planner_max_ms"].get<double>(),
              loc["max_error_m"].get<double>(), loc["rms_error_m"].get<double>());
  ::testing::Test::RecordProperty("arrived", s["arrived"].get<bool>() ? "yes" : "no");
  ::testing::Test::RecordProperty("loc_max_m", std::to_string(loc["max_error_m"].get<double>()));
  EXPECT_TRUE(s["arrived"].get<bool>()) << world << ": " << s["stop_reason"];
  EXPECT_EQ(s["collisions"].get<int>(), 0) << world << ": " << s["collision_events"].dump();
  EXPECT_TRUE(s["agents"]["healthy"].get<bool>()) << world;
  EXPECT_GT(s["min_clearance_m"].get<double>(), 0.0) << world;
  // The particle filter keeps the pose error under 10 cm over the whole
  // mission on a noisy SLAM map, at every cycle its estimate is used.
  EXPECT_GT(loc["samples"].get<int>(), 1000) << world;
  EXPECT_LT(loc["max_error_m"].get<double>(), 0.10) << world;
  EXPECT_LT(loc["rms_error_m"].get<double>(), 0.05) << world;
}

TEST(RealWorld, TheWardsCorridorIsDrivenPastTheCartAndTheBed) {
  const WorldRun r = run_world("ward");
  expect_arrived_safely("ward", r);
  // The cart stands against the corridor's south wall at x 8.3 .. 9.5 m, the
  // bed against its north wall at x 23.2 .. 25.3 m (sim/tools/gen_slam_worlds.py).
  bool beside_cart = false;
  bool beside_bed = false;
  for (const Sample& p : r.path) {
    if (p.x > 8.3 && p.x < 9.5 && p.y > 6.3 && p.y < 8.5) beside_cart = true;
    if (p.x > 23.2 && p.x < 25.3 && p.y > 6.3 && p.y < 8.5) beside_bed = true;
  }
  EXPECT_TRUE(beside_cart) << "the chair never drove past the cart";
  EXPECT_TRUE(beside_bed) << "the chair never drove past the bed";
}

TEST(RealWorld, TheHomeIsCrossedThroughItsDoorsAndPastTheTable) {
  const WorldRun r = run_world("home");
  expect_arrived_safely("home", r);
}

TEST(RealWorld, TheDepotsChairTurnsFromTheMainAisleIntoA18mAisle) {
  const WorldRun r = run_world("depot");
  expect_arrived_safely("depot", r);
  // Aisle 3 runs north along x = 9.95 m between racks 1.8 m apart; bay 5 is at
  // y = 22.35 m. The chair drives at least 3 m inside it.
  double in_aisle_from = 1e9;
  double in_aisle_to = -1e9;
  for (const Sample& p : r.path) {
    if (std::fabs(p.x - 9.95) < 0.45 && p.y > 7.8) {
      in_aisle_from = std::min(in_aisle_from, p.y);
      in_aisle_to = std::max(in_aisle_to, p.y);
    }
  }
  EXPECT_GT(in_aisle_to - in_aisle_from, 3.0) << "the chair did not drive down the aisle";
}

TEST(RealWorld, TheHospitalFloorIsCrossedFromWingToWing) {
  const WorldRun r = run_world("floor");
  expect_arrived_safely("floor", r);
  EXPECT_GT(r.s["distance_m"].get<double>(), 50.0);
}

}  // namespace

// ---------------------------------------------------------------------------
// NotInTheMap: what SLAM could not have mapped (docs/navigation.md, "Obstacles
// that are not in the map"). Lab and ward missions with a person standing in
// a corridor, a person walking against the chair, a cart left in a doorway.

namespace {

TEST(NotInTheMap, APersonStandingInTheCorridorWithRoomBesideIsPassedWithoutAsking) {
  // corridor-1 is 1.8 m wide; the person leaves 1.0 m: the footprint fits.
  const WorldRun r = run_scenario("person_standing");
  ASSERT_TRUE(r.s.is_object());
  EXPECT_TRUE(r.s["arrived"].get<bool>()) << r.s["stop_reason"];
  EXPECT_EQ(r.s["collisions"].get<int>(), 0) << r.s["collision_events"].dump();
  EXPECT_GE(r.s["navigation"]["local_paths"].get<int>(), 1);  // the local planner's way round
  EXPECT_EQ(r.s["navigation"]["excuses"].get<int>(), 0);
}

TEST(NotInTheMap, APersonInTheMiddleHearsExcuseMeStepsAsideAndTheChairGoesOn) {
  // 0.6 m either side: nothing fits until they move.
  const WorldRun r = run_scenario("person_in_the_way");
  ASSERT_TRUE(r.s.is_object());
  EXPECT_TRUE(r.s["arrived"].get<bool>()) << r.s["stop_reason"];
  EXPECT_EQ(r.s["collisions"].get<int>(), 0) << r.s["collision_events"].dump();
  EXPECT_GE(r.s["navigation"]["excuses"].get<int>(), 1);
  EXPECT_GE(r.s["navigation"]["excuses_heard"].get<int>(), 1);
  // Then either the way cleared for the robotic units, or (the person pressed
  // against the wall, the chair-wide corridor still not clear to them) the
  // occupant took the wheel and drove past: either way, past them.
  EXPECT_GE(
      r.s["navigation"]["ways_cleared"].get<int>() + r.s["navigation"]["human_offers"].get<int>(),
      1);
}

TEST(NotInTheMap, APersonWalkingAgainstTheChairInTheWardIsPassed) {
  const WorldRun r = run_scenario("person_oncoming");
  ASSERT_TRUE(r.s.is_object());
  EXPECT_TRUE(r.s["arrived"].get<bool>()) << r.s["stop_reason"];
  EXPECT_EQ(r.s["collisions"].get<int>(), 0) << r.s["collision_events"].dump();
}

TEST(NotInTheMap, ACartInTheDoorwayIsAskedAboutOfferedToThePersonAndRefusedWithTheSpot) {
  // The only door into Ana's office: "excuse me" (a cart does not move), the
  // wheel offered to the occupant, the go-to failed with the spot, the
  // Planner's replan marks it: the chair stops, no collision, nothing forced.
  const WorldRun r = run_scenario("cart_in_doorway");
  ASSERT_TRUE(r.s.is_object());
  EXPECT_FALSE(r.s["arrived"].get<bool>());
  EXPECT_EQ(r.s["collisions"].get<int>(), 0) << r.s["collision_events"].dump();
  EXPECT_GE(r.s["navigation"]["excuses"].get<int>(), 1);
  EXPECT_EQ(r.s["navigation"]["excuses_heard"].get<int>(), 0);
  EXPECT_GE(r.s["navigation"]["human_offers"].get<int>(), 1);
  EXPECT_GE(r.s["navigation"]["blocked_marks"].get<int>(), 1);
  EXPECT_LT(std::fabs(r.s["final_speed_mps"].get<double>()), 0.02);
  std::ifstream acl(fs::temp_directory_path() / ("marca_realworld_" + std::to_string(getpid())) /
                    "cart_in_doorway" / "acl.log");
  std::stringstream ss;
  ss << acl.rdbuf();
  EXPECT_NE(ss.str().find("blocked by something not in the map at ("), std::string::npos);
}

}  // namespace
