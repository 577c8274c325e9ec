// The places file: the symbolic layer (named places, areas, doors, open
// passages) the planner abstracts over, tied to map-frame geometry.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "marca/maps/geometry.hpp"
#include "marca/maps/map.hpp"
#include "marca/maps/result.hpp"

namespace marca::maps {

struct Area {
  std::string name;
  std::string parent;  // empty = top level
  int line{0};
};

struct Place {
  std::string name;    // any text ("Ana's office")
  std::string kind;    // room | corridor | door | elevator | dock | area | ... (free text, lower case by convention)
  Pose2 pose{};        // map frame
  std::string parent;  // an area or another place; empty = top level
  double radius_m{0.5};  // "at the place" tolerance
  std::vector<Point2> path;  // corridors: optional centre-line polyline
  int line{0};         // where it was declared (for later error messages)
};

enum class DoorState : std::uint8_t { kOpen, kClosed };

struct Door {
  std::string name;
  std::array<std::string, 2> between;  // the two places it joins
  std::array<Point2, 2> segment{};     // the door leaf across the opening (hinge side first)
  DoorState state{DoorState::kOpen};   // at the start of the world
  bool critical{false};  // a person must help (the paper's critical obstacle)
  bool opener{false};    // an automatic door opener the controller can trigger
  int line{0};
  [[nodiscard]] double width_m() const;
};

// A doorless connection (a corridor junction, an open archway).
struct Link {
  std::array<std::string, 2> between;
  int line{0};
};

struct Places {
  std::string file;
  std::vector<Area> areas;
  std::vector<Place> places;
  std::vector<Door> doors;
  std::vector<Link> links;

  [[nodiscard]] const Place* find_place(const std::string& name) const;
  [[nodiscard]] const Door* find_door(const std::string& name) const;
  [[nodiscard]] bool is_area(const std::string& name) const;
};

// Loads and validates names and references (unique names across places,
// areas and doors; doors/links name existing places; parents exist).
Result<Places> load_places(const std::string& path);

// Checks the geometry against a map: every pose and door end inside the map,
// every place pose on a free cell. The error names the places file and line.
std::optional<LoadError> check_places_against_map(const Places& places, const OccupancyGrid& grid);

}  // namespace marca::maps
