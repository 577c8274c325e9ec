// The agents' world (agents::world::WorldModel) from the map and places files
// both the chair and the simulator load: the ROS map_server grid, the places
// with their hierarchy, the doors. Off the real-time path (allocates). The
// loaders are the ODE-free ones of marca::maps (agents/maps).
//
// How the file's notions map onto the model (docs/world-format.md):
//   places           in file order, so the human channel's place indices agree
//   areas            after the places, as grouping nodes the route graph does
//                    not traverse (top-level: kBuilding, nested: kFloor)
//   links (a, b)     containment: b is enclosed by a (the planner's graph then
//                    joins them); b must not already sit in a traversable place
//   doors            in file order with their annotated state; critical doors
//                    start unknown (the World Modeller sees them with the laser)
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "marca/agents/world/world.hpp"

namespace marca::maps {
struct Map;
struct Places;
}  // namespace marca::maps

namespace marca::team {

struct WorldFiles {
  std::vector<std::int8_t> cells;  // the grid view points here: do not move the object
  agents::world::WorldModel model;
};

// Null and `error` set ("places.yaml:12: ..." style) when something does not fit.
[[nodiscard]] std::unique_ptr<WorldFiles> world_from_maps(const maps::Map& map,
                                                          const maps::Places& places,
                                                          std::string& error);
[[nodiscard]] std::unique_ptr<WorldFiles> load_world_files(const std::string& map_yaml,
                                                           const std::string& places_yaml,
                                                           std::string& error);

}  // namespace marca::team
