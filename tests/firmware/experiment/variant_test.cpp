// The world-variant generator on the shipped lab scenarios: deterministic in
// (seed, episode), and over a few hundred episodes every situation the
// experiment needs occurs (low/medium/high energy, a closed critical door,
// the local-minimum trap start, people), with valid starts and goals.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "marca/experiment/variant.hpp"

namespace marca::experiment {
namespace {

std::vector<std::string> lab_worlds() {
  const std::string d = std::string(MARCA_SOURCE_DIR) + "/sim/scenarios/";
  return {d + "default.yaml", d + "critical_door.yaml", d + "local_minimum.yaml", d + "person_crossing.yaml"};
}

class VariantTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string err;
    ASSERT_TRUE(gen_.load(lab_worlds(), err)) << err;
  }
  VariantGenerator gen_;
};

TEST_F(VariantTest, DeterministicInSeedAndEpisode) {
  for (std::size_t e = 0; e < 20; ++e) {
    EXPECT_EQ(gen_.generate(3, e, 150.0).describe(), gen_.generate(3, e, 150.0).describe());
    EXPECT_EQ(gen_.generate(3, e, 150.0).mission_seed, gen_.generate(3, e, 150.0).mission_seed);
  }
  std::size_t same = 0;
  for (std::size_t e = 0; e < 50; ++e) {
    if (gen_.generate(3, e, 150.0).describe() == gen_.generate(4, e, 150.0).describe()) ++same;
  }
  EXPECT_LT(same, 10U);
}

TEST_F(VariantTest, EverySituationOccursAndEveryVariantIsValid) {
  std::set<int> levels;
  std::set<int> occupants;
  std::size_t critical = 0, trap = 0, people = 0;
  std::set<std::size_t> worlds;
  std::string err;
  auto base = sim::load_scenario_world(lab_worlds()[0]);
  ASSERT_TRUE(base) << base.error().message();
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    for (std::size_t e = 0; e < 30; ++e) {
      const WorldVariant v = gen_.generate(seed, e, 150.0);
      levels.insert(v.battery_level);
      worlds.insert(v.world);
      if (!v.critical_door.empty()) {
        ++critical;
        EXPECT_GE(v.door_open_s, 15.0);
        EXPECT_LE(v.door_open_s, 50.0);
        ASSERT_EQ(v.door_events.size(), 2U);
        EXPECT_EQ(v.door_events[0].state, sim::DoorState::kClosed);
      }
      if (v.start_name == "scenario start" && std::fabs(v.start.x_m - 12.1) < 1e-9) ++trap;
      people += v.people.size();
      const sim::Place* g = base->places.find_place(v.goal);
      ASSERT_NE(g, nullptr) << v.goal;
      EXPECT_NE(v.goal, v.start_name);
      EXPECT_GE(std::hypot(g->pose.x_m - v.start.x_m, g->pose.y_m - v.start.y_m), 3.0) << v.describe();
      EXPECT_NE(v.goal, "elevator");  // behind a closed door
      const double lo[3] = {12, 25, 55}, hi[3] = {19, 45, 95};
      EXPECT_GE(v.battery_soc_pct, lo[v.battery_level]);
      EXPECT_LE(v.battery_soc_pct, hi[v.battery_level]);
      EXPECT_EQ(v.duration_s, 150.0);
      occupants.insert(v.fatigue_level);
      const double flo[3] = {0.65, 0.35, 0.0}, fhi[3] = {0.88, 0.60, 0.20};
      EXPECT_GE(v.occupant_fatigue, flo[v.fatigue_level]) << v.describe();
      EXPECT_LE(v.occupant_fatigue, fhi[v.fatigue_level]) << v.describe();
      EXPECT_LT(v.occupant_fatigue, 0.9);  // never a person who answers "unable" to everything
    }
  }
  EXPECT_EQ(levels.size(), 3U);
  EXPECT_EQ(occupants.size(), 3U);
  EXPECT_EQ(worlds.size(), 4U);
  EXPECT_GT(critical, 30U);
  EXPECT_GT(trap, 5U);
  EXPECT_GT(people, 50U);
}

TEST_F(VariantTest, ApplyWritesTheMission) {
  auto w = sim::load_scenario_world(lab_worlds()[1]);
  ASSERT_TRUE(w);
  WorldVariant v;
  for (std::size_t e = 0; e < 100 && v.critical_door.empty(); ++e) v = gen_.generate(9, e, 120.0);
  ASSERT_FALSE(v.critical_door.empty());
  v.apply(*w);
  EXPECT_EQ(w->scenario.goal, v.goal);
  ASSERT_EQ(w->scenario.commands.size(), 1U);
  EXPECT_EQ(w->scenario.commands[0].kind, sim::CommandKind::kGoTo);
  EXPECT_EQ(w->scenario.commands[0].target, v.goal);
  EXPECT_EQ(w->scenario.battery_soc_pct, v.battery_soc_pct);
  EXPECT_EQ(w->scenario.occupant_fatigue, v.occupant_fatigue);
  EXPECT_EQ(w->scenario.seed, v.mission_seed);
  EXPECT_EQ(w->scenario.door_events.size(), 2U);
  EXPECT_TRUE(w->scenario.faults.empty());
  EXPECT_EQ(w->scenario.duration_s, 120.0);
}

TEST(VariantLoad, BadFileNamesIt) {
  VariantGenerator g;
  std::string err;
  EXPECT_FALSE(g.load({"/nonexistent/world.yaml"}, err));
  EXPECT_NE(err.find("/nonexistent/world.yaml"), std::string::npos) << err;
  EXPECT_FALSE(g.load({}, err));
}

}  // namespace
}  // namespace marca::experiment
