// Scenario files: the schema into typed structs, errors with file:line, and
// the shipped scenarios resolving against the default world.
#include "marca/sim/scenario.hpp"

#include <gtest/gtest.h>

#include "test_files.hpp"

namespace marca::sim {
namespace {

using test::TempDir;

const std::string kHead =
    "name: t\nmap: ../worlds/lab/lab.yaml\nplaces: ../worlds/lab/places.yaml\nstart: [1, 2, 0.5]\nduration_s: 100\n";

TEST(Scenario, ParsesEverySection) {
  TempDir d;
  const auto s = load_scenario(d.write("s.yaml", kHead + R"(goal: "Ana's office"
seed: 99
battery_soc_pct: 55.5
occupant_fatigue: 0.7
commands:
  - { at_s: 1, say: "go to Ana's office" }
  - { at_s: 5, say: "Stop" }
  - { at_s: 6, say: "cancel" }
people:
  - name: p1
    start_s: 3
    speed_mps: 1.2
    radius_m: 0.3
    loop: true
    path: [[1, 1], [2, 2]]
doors:
  - { at_s: 10, door: door-3, state: closed }
faults:
  - { at_s: 20, kind: drive_fault, target: right, emcy_code: 0x2310, duration_s: 3 }
  - { at_s: 21, kind: frame_corruption, probability: 0.25 }
  - { at_s: 22, kind: frame_delay, delay_ms: 40 }
  - { at_s: 23, kind: bms_critical }
  - { at_s: 24, kind: controller_freeze, duration_s: 0.5 }
  - { at_s: 25, kind: laser_stuck }
)"));
  ASSERT_TRUE(s.ok()) << s.error().message();
  EXPECT_EQ(s->name, "t");
  EXPECT_EQ(s->map_path, (std::filesystem::path(d.file("s.yaml")).parent_path().parent_path() / "worlds/lab/lab.yaml").string());
  EXPECT_DOUBLE_EQ(s->start.theta_rad, 0.5);
  EXPECT_EQ(s->goal, "Ana's office");
  EXPECT_EQ(s->seed, 99u);
  EXPECT_DOUBLE_EQ(s->battery_soc_pct, 55.5);
  EXPECT_DOUBLE_EQ(s->occupant_fatigue, 0.7);
  ASSERT_EQ(s->commands.size(), 3u);
  EXPECT_EQ(s->commands[0].kind, CommandKind::kGoTo);
  EXPECT_EQ(s->commands[0].target, "Ana's office");
  EXPECT_EQ(s->commands[1].kind, CommandKind::kStop);
  EXPECT_EQ(s->commands[2].kind, CommandKind::kCancel);
  ASSERT_EQ(s->people.size(), 1u);
  EXPECT_TRUE(s->people[0].loop);
  EXPECT_EQ(s->people[0].path.size(), 2u);
  ASSERT_EQ(s->door_events.size(), 1u);
  EXPECT_EQ(s->door_events[0].state, DoorState::kClosed);
  ASSERT_EQ(s->faults.size(), 6u);
  EXPECT_EQ(s->faults[0].kind, FaultKind::kDriveFault);
  EXPECT_EQ(s->faults[0].target, FaultTarget::kRightDrive);
  EXPECT_EQ(s->faults[0].emcy_code, 0x2310);
  EXPECT_DOUBLE_EQ(s->faults[0].duration_s, 3.0);
  EXPECT_DOUBLE_EQ(s->faults[1].probability, 0.25);
  EXPECT_EQ(s->faults[1].target, FaultTarget::kBus);
  EXPECT_DOUBLE_EQ(s->faults[2].delay_ms, 40.0);
  EXPECT_DOUBLE_EQ(s->faults[3].soc_pct, 3.0);
  EXPECT_EQ(s->faults[4].target, FaultTarget::kController);
  EXPECT_EQ(s->faults[5].target, FaultTarget::kLaser);
}

TEST(Scenario, ParsesObstacles) {
  TempDir d;
  const auto s = load_scenario(d.write("s.yaml", kHead + R"(obstacles:
  - { name: cart, box: [3.0, 1.5, 3.6, 2.1] }
  - name: box
    box: [5, 5, 5.5, 5.4]
    from_s: 10
    until_s: 20.5
)"));
  ASSERT_TRUE(s.ok()) << s.error().message();
  ASSERT_EQ(s->obstacles.size(), 2u);
  const StaticObstacle& cart = s->obstacles[0];
  EXPECT_EQ(cart.name, "cart");
  EXPECT_EQ(cart.line, 7);
  EXPECT_DOUBLE_EQ(cart.min.x_m, 3.0);
  EXPECT_DOUBLE_EQ(cart.min.y_m, 1.5);
  EXPECT_DOUBLE_EQ(cart.max.x_m, 3.6);
  EXPECT_DOUBLE_EQ(cart.max.y_m, 2.1);
  // Defaults: there for the whole run.
  EXPECT_DOUBLE_EQ(cart.from_s, 0.0);
  EXPECT_TRUE(cart.present_at(0.0));
  EXPECT_TRUE(cart.present_at(1e6));
  const StaticObstacle& box = s->obstacles[1];
  EXPECT_EQ(box.line, 8);
  EXPECT_DOUBLE_EQ(box.from_s, 10.0);
  EXPECT_DOUBLE_EQ(box.until_s, 20.5);
  EXPECT_FALSE(box.present_at(9.99));
  EXPECT_TRUE(box.present_at(10.0));
  EXPECT_TRUE(box.present_at(20.49));
  EXPECT_FALSE(box.present_at(20.5));
  // None given: none.
  const auto none = load_scenario(d.write("s.yaml", kHead));
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->obstacles.empty());
}

TEST(Scenario, CommandText) {
  CommandKind k{};
  std::string t;
  EXPECT_TRUE(parse_command_text("Go to Ana's office.", k, t));
  EXPECT_EQ(k, CommandKind::kGoTo);
  EXPECT_EQ(t, "Ana's office");
  EXPECT_TRUE(parse_command_text("  STOP! ", k, t));
  EXPECT_EQ(k, CommandKind::kStop);
  EXPECT_FALSE(parse_command_text("go to ", k, t));
  EXPECT_FALSE(parse_command_text("dance", k, t));
}

struct Bad {
  std::string body;
  std::string expect;
};

TEST(Scenario, ErrorsNameFileLineAndProblem) {
  TempDir d;
  const std::vector<Bad> cases = {
      {"name: t\n", "s.yaml:1: missing required field 'map'"},
      {kHead + "commands:\n  - { at_s: 1, say: \"fly me to the moon\" }\n",
       "s.yaml:7: 'say' must be \"go to <place>\", \"stop\" or \"cancel\""},
      {kHead + "commands:\n  - { at_s: 101, say: stop }\n", "s.yaml:7: 'at_s' = 101.000000 s is after the end of the run"},
      {kHead + "commands:\n  - { at_s: -1, say: stop }\n", "'at_s' must be >= 0"},
      {kHead + "commands:\n  - { at_s: 5, say: stop }\n  - { at_s: 2, say: stop }\n",
       "s.yaml:8: commands must be in time order"},
      {kHead + "faults:\n  - { at_s: 1, kind: gremlins }\n", "s.yaml:7: unknown fault kind 'gremlins' (expected one of: drive_fault"},
      {kHead + "faults:\n  - { at_s: 1, kind: drive_fault }\n", "s.yaml:7: missing required field 'target'"},
      {kHead + "faults:\n  - { at_s: 1, kind: drive_fault, target: middle }\n",
       "'target' of a drive fault must be left, right or both"},
      {kHead + "faults:\n  - { at_s: 1, kind: bus_off, target: left }\n", "'target' is only for drive faults"},
      {kHead + "faults:\n  - { at_s: 1, kind: drive_fault, target: left, emcy_code: 0x12345 }\n",
       "'emcy_code' must be a 16-bit error code"},
      {kHead + "faults:\n  - { at_s: 1, kind: frame_corruption }\n", "missing required field 'probability'"},
      {kHead + "faults:\n  - { at_s: 1, kind: frame_corruption, probability: 2 }\n", "'probability' must be in (0, 1]"},
      {kHead + "faults:\n  - { at_s: 1, kind: frame_delay, delay_ms: 0 }\n", "'delay_ms' must be in (0, 10000]"},
      {kHead + "faults:\n  - { at_s: 1, kind: controller_freeze }\n", "needs 'duration_s' > 0"},
      {kHead + "faults:\n  - { at_s: 1, kind: laser_stale, delay_ms: 3 }\n", "'delay_ms' is only for frame_delay faults"},
      {kHead + "people:\n  - { name: p, path: [[1, 1]], speed_mps: 9 }\n", "s.yaml:7: 'speed_mps' must be in (0, 5]"},
      {kHead + "people:\n  - { name: p, path: [] }\n", "'path' must be a sequence of at least 1 points"},
      {kHead + "people:\n  - { name: p, path: [[1, 1]] }\n  - { name: p, path: [[1, 1]] }\n", "duplicate person name 'p'"},
      {kHead + "doors:\n  - { at_s: 1, door: d, state: ajar }\n", "'state' must be open or closed"},
      {kHead + "battery_soc_pct: 120\n", "s.yaml:6: 'battery_soc_pct' must be in 0..100"},
      {kHead + "occupant_fatigue: 1.5\n", "s.yaml:6: 'occupant_fatigue' must be in 0..1"},
      {kHead + "occupant_fatigue: -0.1\n", "s.yaml:6: 'occupant_fatigue' must be in 0..1"},
      {kHead + "seed: -3\n", "'seed' must be a non-negative integer"},
      {kHead + "obstacles:\n  - { name: cart, box: [3, 1, 2, 2] }\n",
       "s.yaml:7: 'box' [x0, y0, x1, y1] needs x1 > x0 (got x0 = 3, x1 = 2)"},
      {kHead + "obstacles:\n  - { name: cart, box: [3, 1, 3, 2] }\n",
       "s.yaml:7: 'box' [x0, y0, x1, y1] needs x1 > x0"},
      {kHead + "obstacles:\n  - { name: cart, box: [3, 2, 4, 1.5] }\n",
       "s.yaml:7: 'box' [x0, y0, x1, y1] needs y1 > y0 (got y0 = 2, y1 = 1.5)"},
      {kHead + "obstacles:\n  - { name: cart, box: [3, 2, 4] }\n",
       "s.yaml:7: 'box' must be a sequence of 4 numbers [x0, y0, x1, y1]"},
      {kHead + "obstacles:\n  - { name: cart, box: [3, 2, 4, wide] }\n",
       "'box' must be a sequence of 4 numbers"},
      {kHead + "obstacles:\n  - { name: cart, box: 3 }\n", "'box' must be a sequence of 4 numbers"},
      {kHead + "obstacles:\n  - { name: pole, box: [3, 2, 3.01, 3] }\n",
       "s.yaml:7: 'box' must be at least 0.05 m on each side (got 0.01 x 1 m)"},
      {kHead + "obstacles:\n  - { name: cart }\n", "s.yaml:7: missing required field 'box'"},
      {kHead + "obstacles:\n  - { box: [3, 2, 4, 3] }\n",
       "s.yaml:7: missing required field 'name'"},
      {kHead + "obstacles:\n  - { name: cart, box: [3, 2, 4, 3], height_m: 1 }\n",
       "s.yaml:7: unknown field 'height_m' in an obstacle (expected one of: name, box, from_s, "
       "until_s)"},
      {kHead + "obstacles:\n  - { name: cart, box: [3, 2, 4, 3], from_s: 101 }\n",
       "s.yaml:7: 'from_s' = 101.000000 s is after the end of the run"},
      {kHead + "obstacles:\n  - { name: cart, box: [3, 2, 4, 3], until_s: -1 }\n",
       "'until_s' must be >= 0"},
      {kHead + "obstacles:\n  - { name: cart, box: [3, 2, 4, 3], from_s: 5, until_s: 5 }\n",
       "s.yaml:7: 'until_s' (5 s) must be after 'from_s' (5 s)"},
      {kHead + "obstacles:\n  - { name: cart, box: [3, 2, 4, 3] }\n  - { name: cart, box: [5, 2, "
               "6, 3] }\n",
       "s.yaml:8: duplicate obstacle name 'cart'"},
      {kHead + "obstacles:\n  - not a map\n", "s.yaml:7: an 'obstacles' entry must be a map"},
      {kHead + "obstacles: { name: cart }\n",
       "s.yaml:6: 'obstacles' must be a sequence (a YAML list)"},
      // kHead starts the chair at [1, 2, 0.5]: its footprint reaches about
      // (1.35, 2.6) ahead-left; a box there is one the chair would start in.
      {kHead + "obstacles:\n  - { name: far, box: [8, 8, 9, 9] }\n  - { name: cart, box: [1.2, "
               "2.2, 1.6, 2.8] }\n",
       "s.yaml:8: obstacle 'cart' overlaps the chair's footprint at the start (1, 2, 0.5)"},
      // ... and one across it.
      {kHead + "obstacles:\n  - { name: rail, box: [-3, 1.9, 5, 2.1] }\n",
       "s.yaml:7: obstacle 'rail' overlaps the chair's footprint at the start"},
      {kHead + "wind: strong\n", "s.yaml:6: unknown field 'wind' in the scenario file"},
      {"name: t\nmap: m\nplaces: p\nstart: [1, 2]\nduration_s: 10\n", "s.yaml:4: 'start' must be a sequence of 3 numbers"},
      {"name: t\nmap: m\nplaces: p\nstart: [1, 2, 0]\nduration_s: 0\n", "s.yaml:5: 'duration_s' must be in (0, 86400]"},
  };
  for (const auto& c : cases) {
    const auto s = load_scenario(d.write("s.yaml", c.body));
    ASSERT_FALSE(s.ok()) << c.body;
    EXPECT_NE(s.error().message().find(c.expect), std::string::npos)
        << "file:\n" << c.body << "\ngot:    " << s.error().message() << "\nwanted: " << c.expect;
  }
}

TEST(Scenario, ResolveChecksNamesAgainstPlaces) {
  TempDir d;
  const auto places = load_places(test::kSimDir + "/worlds/lab/places.yaml");
  ASSERT_TRUE(places.ok()) << places.error().message();
  auto s = load_scenario(d.write("s.yaml", kHead + "goal: nowhere\n"));
  ASSERT_TRUE(s.ok()) << s.error().message();
  auto e = resolve_scenario(*s, *places);
  ASSERT_TRUE(e.has_value());
  EXPECT_NE(e->message().find("s.yaml:6: 'goal' names unknown place 'nowhere'"), std::string::npos) << e->message();

  s = load_scenario(d.write("s.yaml", kHead + "commands:\n  - { at_s: 1, say: \"go to Bob's office\" }\n"));
  ASSERT_TRUE(s.ok());
  e = resolve_scenario(*s, *places);
  ASSERT_TRUE(e.has_value());
  EXPECT_NE(e->message().find("s.yaml:7: command \"go to Bob's office\": unknown place"), std::string::npos) << e->message();

  s = load_scenario(d.write("s.yaml", kHead + "doors:\n  - { at_s: 1, door: door-99, state: open }\n"));
  ASSERT_TRUE(s.ok());
  e = resolve_scenario(*s, *places);
  ASSERT_TRUE(e.has_value());
  EXPECT_NE(e->message().find("unknown door 'door-99'"), std::string::npos) << e->message();

  s = load_scenario(d.write("s.yaml", "name: t\nmap: m\nplaces: p\nstart: kitchen\nduration_s: 10\n"));
  ASSERT_TRUE(s.ok());
  EXPECT_FALSE(resolve_scenario(*s, *places).has_value());
  EXPECT_DOUBLE_EQ(s->start.x_m, places->find_place("kitchen")->pose.x_m);

  // A start place: the obstacles are checked once it is resolved (the kitchen
  // is at (35.5, 6.0) facing -y: the chair's front reaches y = 5.4).
  const std::string kitchen =
      "name: t\nmap: m\nplaces: p\nstart: kitchen\nduration_s: 10\nobstacles:\n";
  s = load_scenario(
      d.write("s.yaml", kitchen + "  - { name: bin, box: [35.4, 5.0, 35.6, 5.5] }\n"));
  ASSERT_TRUE(s.ok()) << s.error().message();
  e = resolve_scenario(*s, *places);
  ASSERT_TRUE(e.has_value());
  EXPECT_NE(e->message().find("s.yaml:7: obstacle 'bin' overlaps the chair's footprint at the "
                              "start (35.5, 6, -1.5708)"),
            std::string::npos)
      << e->message();
  s = load_scenario(
      d.write("s.yaml", kitchen + "  - { name: bin, box: [35.4, 5.0, 35.6, 5.35] }\n"));
  ASSERT_TRUE(s.ok()) << s.error().message();
  e = resolve_scenario(*s, *places);
  EXPECT_FALSE(e.has_value()) << e->message();
}

// The start check is exact on the footprint (0.6 m ahead of the axle, 0.5 m
// behind, 0.7 m wide), whatever the heading.
TEST(Scenario, ObstaclesJustClearOfTheStartFootprintAreFine) {
  TempDir d;
  struct Case {
    const char* start;
    const char* box;
    bool meets;
  };
  const std::vector<Case> cases = {
      {"[5, 5, 0]", "[5.61, 4, 6, 6]", false},  // ahead: the front at x = 5.6
      {"[5, 5, 0]", "[5.59, 4, 6, 6]", true},
      {"[5, 5, 0]", "[4, 4, 4.49, 6]", false},  // behind: the rear at x = 4.5
      {"[5, 5, 0]", "[4, 4, 4.51, 6]", true},
      {"[5, 5, 0]", "[4, 5.36, 6, 6]", false},  // left: y = 5.35
      {"[5, 5, 0]", "[4, 5.34, 6, 6]", true},
      {"[5, 5, 1.5708]", "[4, 5.61, 6, 6]", false},  // facing +y: the front at y = 5.6
      {"[5, 5, 1.5708]", "[4, 5.59, 6, 6]", true},
      {"[5, 5, 1.5708]", "[5.36, 4, 6, 6]", false},  // its right side at x = 5.35
      {"[5, 5, 1.5708]", "[5.34, 4, 6, 6]", true},
      // Facing 45 degrees the front edge runs from (5.177, 5.672) to (5.672,
      // 5.177), along x + y = 10.85: a small box beyond it is clear, one
      // across it is not.
      {"[5, 5, 0.7854]", "[5.6, 5.6, 5.7, 5.7]", false},
      {"[5, 5, 0.7854]", "[5.3, 5.3, 5.4, 5.4]", true},
  };
  for (const Case& c : cases) {
    const std::string body = std::string("name: t\nmap: m\nplaces: p\nstart: ") + c.start +
                             "\nduration_s: 10\nobstacles:\n  - { name: b, box: " + c.box + " }\n";
    const auto s = load_scenario(d.write("s.yaml", body));
    EXPECT_EQ(s.ok(), !c.meets) << "start " << c.start << ", box " << c.box
                                << (s.ok() ? std::string() : ": " + s.error().message());
  }
}

TEST(Scenario, ShippedScenariosLoadAndResolve) {
  for (const char* name : {"default", "abort", "critical_door", "person_crossing", "local_minimum", "battery_critical",
                           "drive_fault", "comm_faults"}) {
    SCOPED_TRACE(name);
    auto s = load_scenario(test::kSimDir + "/scenarios/" + name + ".yaml");
    ASSERT_TRUE(s.ok()) << s.error().message();
    const auto map = load_map(s->map_path);
    ASSERT_TRUE(map.ok()) << map.error().message();
    const auto places = load_places(s->places_path);
    ASSERT_TRUE(places.ok()) << places.error().message();
    const auto e = resolve_scenario(*s, *places);
    EXPECT_FALSE(e.has_value()) << e->message();
    int ix = 0;
    int iy = 0;
    ASSERT_TRUE(map->grid.world_to_cell({s->start.x_m, s->start.y_m}, ix, iy));
    EXPECT_EQ(map->grid.cell(ix, iy), CellClass::kFree);
  }
  const auto def = load_scenario(test::kSimDir + "/scenarios/default.yaml");
  ASSERT_TRUE(def.ok());
  EXPECT_EQ(def->goal, "Ana's office");
  const auto crit = load_scenario(test::kSimDir + "/scenarios/critical_door.yaml");
  ASSERT_TRUE(crit.ok());
  ASSERT_FALSE(crit->door_events.empty());
  EXPECT_EQ(crit->door_events[0].state, DoorState::kClosed);
  EXPECT_EQ(crit->door_events[0].at_s, 0.0);
}

TEST(Scenario, LoadScenarioWorldChecksEverythingTogether) {
  const auto ok = load_scenario_world(test::kSimDir + "/scenarios/person_crossing.yaml");
  ASSERT_TRUE(ok.ok()) << ok.error().message();
  EXPECT_EQ(ok->scenario.people.size(), 2u);
  EXPECT_EQ(ok->map.grid.width(), 820);
  EXPECT_NE(ok->places.find_door("door-meeting"), nullptr);

  TempDir d;
  const std::string head = "name: t\nmap: " + test::kSimDir + "/worlds/lab/lab.yaml\nplaces: " + test::kSimDir +
                           "/worlds/lab/places.yaml\nduration_s: 10\n";
  auto r = load_scenario_world(d.write("s.yaml", head + "start: [10.0, 10.0, 0]\n"));  // inside the corridor wall
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("s.yaml:5: 'start' is not on a free cell"), std::string::npos)
      << r.error().message();
  r = load_scenario_world(
      d.write("s.yaml", head + "start: lab\npeople:\n  - { name: ghost, path: [[8, 8], [8, 10.0]] }\n"));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("s.yaml:7: person 'ghost': path point 1 is not on a free cell"), std::string::npos)
      << r.error().message();
  r = load_scenario_world(d.write(
      "s.yaml", head + "start: lab\nobstacles:\n  - { name: cart, box: [12, 8, 12.5, 8.6] }\n"));
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_EQ(r->scenario.obstacles.size(), 1u);
  r = load_scenario_world(d.write(
      "s.yaml",
      head + "start: lab\nobstacles:\n  - { name: cart, box: [40, 8, 42, 8.6] }\n"));  // 41 m wide
  ASSERT_FALSE(r.ok());
  EXPECT_NE(
      r.error().message().find("s.yaml:7: obstacle 'cart': box corner (42, 8) is off the map"),
      std::string::npos)
      << r.error().message();
  r = load_scenario_world(d.write("s.yaml", "name: t\nmap: nope.yaml\nplaces: p.yaml\nstart: lab\nduration_s: 10\n"));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find("nope.yaml: cannot open file"), std::string::npos) << r.error().message();
}

}  // namespace
}  // namespace marca::sim
