// Places files: the schema, every validation error with file:line, and the
// check against a map.
#include "marca/maps/places.hpp"

#include <gtest/gtest.h>

#include "../../sim/test_files.hpp"

namespace marca::maps {
namespace {
namespace test = marca::sim::test;

using test::TempDir;

const char* kGood = R"(areas:
  - name: building
  - name: east-wing
    parent: building
places:
  - name: "Ana's office"
    kind: room
    pose: [12.5, 3.0, 1.57]
    parent: east-wing
  - name: corridor-2
    kind: corridor
    pose: [10.5, 7.0, 0]
    parent: building
    radius: 1.5
    path: [[5, 7], [15, 7]]
doors:
  - name: door-3
    between: ["corridor-2", "Ana's office"]
    segment: [[10.0, 6.0], [11.0, 6.0]]
    state: closed
    critical: true
    opener: true
links:
  - between: [corridor-2, "Ana's office"]
)";

TEST(Places, LoadsTheSchema) {
  TempDir d;
  const auto p = load_places(d.write("places.yaml", kGood));
  ASSERT_TRUE(p.ok()) << p.error().message();
  ASSERT_EQ(p->places.size(), 2u);
  const Place* ana = p->find_place("Ana's office");
  ASSERT_NE(ana, nullptr);
  EXPECT_EQ(ana->kind, "room");
  EXPECT_DOUBLE_EQ(ana->pose.x_m, 12.5);
  EXPECT_DOUBLE_EQ(ana->pose.theta_rad, 1.57);
  EXPECT_EQ(ana->parent, "east-wing");
  EXPECT_EQ(ana->line, 6);
  EXPECT_DOUBLE_EQ(p->find_place("corridor-2")->radius_m, 1.5);
  EXPECT_EQ(p->find_place("corridor-2")->path.size(), 2u);
  const Door* door = p->find_door("door-3");
  ASSERT_NE(door, nullptr);
  EXPECT_EQ(door->between[1], "Ana's office");
  EXPECT_EQ(door->state, DoorState::kClosed);
  EXPECT_TRUE(door->critical);
  EXPECT_TRUE(door->opener);
  EXPECT_DOUBLE_EQ(door->width_m(), 1.0);
  EXPECT_TRUE(p->is_area("east-wing"));
  EXPECT_EQ(p->links.size(), 1u);
}

struct Bad {
  std::string text;
  std::string expect;
};

TEST(Places, ErrorsNameFileLineAndWhatWasExpected) {
  TempDir d;
  const std::vector<Bad> cases = {
      {"places:\n  - name: a\n    kind: room\n    pose: [1, 2]\n", "places.yaml:4: 'pose' must be a sequence of 3 numbers [x, y, theta]"},
      {"places:\n  - name: a\n    kind: room\n    pose: [1, x, 2]\n", "places.yaml:4: 'pose' must be a sequence of 3 numbers"},
      {"places:\n  - name: a\n    pose: [1, 2, 0]\n", "places.yaml:2: missing required field 'kind'"},
      {"places:\n  - kind: room\n    pose: [1, 2, 0]\n", "places.yaml:2: missing required field 'name'"},
      {"places: []\n", "places.yaml:1: 'places' must be a non-empty sequence"},
      {"doors: []\n", "places.yaml:1: missing required field 'places'"},
      {"places:\n  - name: a\n    kind: room\n    pose: [1, 2, 0]\n  - name: a\n    kind: room\n    pose: [1, 2, 0]\n",
       "places.yaml:5: duplicate name 'a' (first declared at line 2)"},
      {"places:\n  - name: a\n    kind: room\n    pose: [1, 2, 0]\n    parent: nowhere\n",
       "places.yaml:2: place 'a': parent 'nowhere' is neither a declared area nor a place"},
      {"places:\n  - name: a\n    kind: room\n    pose: [1, 2, 0]\ndoors:\n  - name: d\n    between: [a, b]\n    segment: [[0, 0], [1, 0]]\n",
       "places.yaml:6: door 'd': 'between' names unknown place 'b'"},
      {"places:\n  - name: a\n    kind: room\n    pose: [1, 2, 0]\ndoors:\n  - name: d\n    between: [a]\n    segment: [[0, 0], [1, 0]]\n",
       "places.yaml:7: 'between' must be a sequence of 2 place names"},
      {"places:\n  - name: a\n    kind: room\n    pose: [1, 2, 0]\ndoors:\n  - name: d\n    between: [a, a]\n    segment: [[0, 0], [1, 0]]\n",
       "places.yaml:7: 'between' names the same place twice"},
      {"places:\n  - name: a\n    kind: room\n    pose: [1, 2, 0]\n  - name: b\n    kind: room\n    pose: [1, 2, 0]\ndoors:\n  - name: d\n    between: [a, b]\n    segment: [[0, 0], [1]]\n",
       "places.yaml:11: 'segment' end 2 must be a point [x, y]"},
      {"places:\n  - name: a\n    kind: room\n    pose: [1, 2, 0]\n  - name: b\n    kind: room\n    pose: [1, 2, 0]\ndoors:\n  - name: d\n    between: [a, b]\n    segment: [[0, 0], [1, 0]]\n    state: ajar\n",
       "places.yaml:12: 'state' must be open or closed (got 'ajar')"},
      {"places:\n  - name: a\n    kind: room\n    pose: [1, 2, 0]\n    colour: blue\n", "places.yaml:5: unknown field 'colour' in a place"},
      {"areas:\n  - name: x\n    parent: y\nplaces:\n  - name: a\n    kind: room\n    pose: [1, 2, 0]\n",
       "places.yaml:2: area 'x': parent 'y' is not a declared area"},
      {"areas:\n  - name: x\n    parent: y\n  - name: y\n    parent: x\nplaces:\n  - name: a\n    kind: room\n    pose: [1, 2, 0]\n",
       "parent chain loops"},
      {"places:\n  - name: a\n    kind: room\n    pose: [1, 2, 0\n", "places.yaml:"},
      {"places:\n  - name: a\n    kind: room\n    pose: [1, 2, 0]\nlinks:\n  - between: [a, zz]\n",
       "places.yaml:6: link: 'between' names unknown place 'zz'"},
  };
  for (const auto& c : cases) {
    const auto p = load_places(d.write("places.yaml", c.text));
    ASSERT_FALSE(p.ok()) << c.text;
    EXPECT_NE(p.error().message().find(c.expect), std::string::npos)
        << "file:\n" << c.text << "\ngot:    " << p.error().message() << "\nwanted: " << c.expect;
  }
}

TEST(Places, CheckedAgainstTheMap) {
  TempDir d;
  // 4x4 map of 1 m cells at the origin: a wall column at x in [2, 3).
  d.write("m.pgm", std::string("P5 4 4 255\n") + std::string("\xfe\xfe\x00\xfe\xfe\xfe\x00\xfe\xfe\xfe\x00\xfe\xfe\xfe\x00\xcd", 16));
  const auto map = load_map(d.write("m.yaml", "image: m.pgm\nresolution: 1.0\norigin: [0, 0, 0]\n"));
  ASSERT_TRUE(map.ok()) << map.error().message();
  auto places_with = [&](const std::string& pose) {
    return load_places(d.write("places.yaml", "places:\n  - name: ok\n    kind: room\n    pose: [0.5, 0.5, 0]\n"
                                              "  - name: p\n    kind: room\n    pose: " + pose + "\n"));
  };
  auto p = places_with("[1.5, 3.5, 0]");
  ASSERT_TRUE(p.ok()) << p.error().message();
  EXPECT_FALSE(check_places_against_map(*p, map->grid).has_value());

  p = places_with("[2.5, 1.5, 0]");
  ASSERT_TRUE(p.ok());
  auto e = check_places_against_map(*p, map->grid);
  ASSERT_TRUE(e.has_value());
  EXPECT_NE(e->message().find("places.yaml:5: place 'p': pose (2.50, 1.50) is inside an obstacle"), std::string::npos)
      << e->message();

  p = places_with("[9, 1, 0]");
  ASSERT_TRUE(p.ok());
  e = check_places_against_map(*p, map->grid);
  ASSERT_TRUE(e.has_value());
  EXPECT_NE(e->message().find("is outside the map"), std::string::npos) << e->message();

  p = places_with("[3.5, 0.5, 0]");  // the unknown cell (bottom right)
  ASSERT_TRUE(p.ok());
  e = check_places_against_map(*p, map->grid);
  ASSERT_TRUE(e.has_value());
  EXPECT_NE(e->message().find("unknown cell"), std::string::npos) << e->message();
}

TEST(Places, DefaultWorldIsValid) {
  const auto map = load_map(test::kSimDir + "/worlds/lab/lab.yaml");
  ASSERT_TRUE(map.ok()) << map.error().message();
  const auto p = load_places(test::kSimDir + "/worlds/lab/places.yaml");
  ASSERT_TRUE(p.ok()) << p.error().message();
  const auto e = check_places_against_map(*p, map->grid);
  EXPECT_FALSE(e.has_value()) << e->message();
  ASSERT_NE(p->find_place("Ana's office"), nullptr);
  ASSERT_NE(p->find_place("lab"), nullptr);
  bool narrow_critical = false;
  for (const auto& door : p->doors) {
    if (door.critical && !door.opener) narrow_critical = true;  // only a person opens it
    // A door's opening is free in the map: the door itself is a separate body.
    const Point2 mid{(door.segment[0].x_m + door.segment[1].x_m) / 2, (door.segment[0].y_m + door.segment[1].y_m) / 2};
    int ix = 0;
    int iy = 0;
    ASSERT_TRUE(map->grid.world_to_cell(mid, ix, iy));
    EXPECT_EQ(map->grid.cell(ix, iy), CellClass::kFree) << door.name;
  }
  EXPECT_TRUE(narrow_critical);
}

}  // namespace
}  // namespace marca::maps
