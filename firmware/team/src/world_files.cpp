// Map + places files -> agents::world::WorldModel (see the header for the rules).
#include "marca/team/world_files.hpp"

#include <cmath>
#include <string_view>

#include "marca/maps/map.hpp"
#include "marca/maps/places.hpp"

namespace marca::team {

namespace w = agents::world;

namespace {

w::PlaceKind kind_of(const std::string& k) {
  if (k == "room") return w::PlaceKind::kRoom;
  if (k == "corridor") return w::PlaceKind::kCorridor;
  if (k == "door") return w::PlaceKind::kDoor;
  if (k == "elevator") return w::PlaceKind::kElevator;
  if (k == "dock") return w::PlaceKind::kDock;
  if (k == "area") return w::PlaceKind::kArea;
  return w::PlaceKind::kOther;
}

bool traversable(const w::Place* p) {
  return p != nullptr && p->kind != w::PlaceKind::kBuilding && p->kind != w::PlaceKind::kFloor;
}

std::string at(const maps::Places& places, int line) {
  return places.file + (line > 0 ? ":" + std::to_string(line) : std::string{}) + ": ";
}

}  // namespace

std::unique_ptr<WorldFiles> world_from_maps(const maps::Map& map, const maps::Places& places,
                                            std::string& error) {
  auto out = std::make_unique<WorldFiles>();
  const maps::OccupancyGrid& g = map.grid;
  if (g.width() <= 0 || g.height() <= 0) {
    error = "the map has no cells";
    return nullptr;
  }
  out->cells.resize(static_cast<std::size_t>(g.width()) * static_cast<std::size_t>(g.height()));
  for (int iy = 0; iy < g.height(); ++iy) {
    for (int ix = 0; ix < g.width(); ++ix) {
      const std::int16_t v = g.value(ix, iy);
      // The grid's blocking() is what the simulator collides with; the value
      // keeps map_server's percentages for the rest.
      std::int8_t c = v < 0 ? w::GridView::kUnknown : static_cast<std::int8_t>(v > 100 ? 100 : v);
      if (g.blocking(ix, iy)) c = 100;
      out->cells[static_cast<std::size_t>(iy) * static_cast<std::size_t>(g.width()) +
                 static_cast<std::size_t>(ix)] = c;
    }
  }
  w::WorldModel& m = out->model;
  m.grid.width = static_cast<std::uint32_t>(g.width());
  m.grid.height = static_cast<std::uint32_t>(g.height());
  m.grid.resolution_m = g.resolution_m();
  m.grid.origin_x_m = g.origin().x_m;
  m.grid.origin_y_m = g.origin().y_m;
  m.grid.origin_yaw_rad = g.origin().theta_rad;
  m.grid.cells = out->cells.data();

  // Places in file order (the human channel numbers them so), parents later.
  for (const maps::Place& p : places.places) {
    if (m.places.add(p.name, kind_of(p.kind), p.pose.x_m, p.pose.y_m, p.pose.theta_rad) ==
        w::kNoIndex) {
      error = at(places, p.line) + "place \"" + p.name +
              "\" does not fit the agents' world (at most " + std::to_string(w::kMaxPlaces) +
              " places, names up to " + std::to_string(w::kNameBytes) + " bytes)";
      return nullptr;
    }
  }
  // Areas: grouping nodes, at the mean of what they enclose.
  for (const maps::Area& a : places.areas) {
    double sx = 0.0;
    double sy = 0.0;
    int n = 0;
    for (const maps::Place& p : places.places) {
      if (p.parent == a.name) {
        sx += p.pose.x_m;
        sy += p.pose.y_m;
        ++n;
      }
    }
    const w::PlaceKind k = a.parent.empty() ? w::PlaceKind::kBuilding : w::PlaceKind::kFloor;
    if (m.places.add(a.name, k, n > 0 ? sx / n : 0.0, n > 0 ? sy / n : 0.0, 0.0) == w::kNoIndex) {
      error = at(places, a.line) + "area \"" + a.name + "\" does not fit the agents' world";
      return nullptr;
    }
  }
  auto set_parent = [&](const std::string& child, const std::string& parent, int line) {
    if (parent.empty()) return true;
    const std::uint8_t c = m.places.find(child);
    const std::uint8_t p = m.places.find(parent);
    if (c == w::kNoIndex || p == w::kNoIndex || !m.places.set_parent(c, p)) {
      error = at(places, line) + "\"" + child + "\" cannot be placed inside \"" + parent + "\"";
      return false;
    }
    return true;
  };
  for (const maps::Area& a : places.areas) {
    if (!set_parent(a.name, a.parent, a.line)) return nullptr;
  }
  for (const maps::Place& p : places.places) {
    if (!set_parent(p.name, p.parent, p.line)) return nullptr;
  }
  // Links: an open passage without a door becomes containment.
  for (const maps::Link& l : places.links) {
    const std::uint8_t a = m.places.find(l.between[0]);
    const std::uint8_t b = m.places.find(l.between[1]);
    const w::Place* pa = m.places.get(a);
    const w::Place* pb = m.places.get(b);
    if (pa == nullptr || pb == nullptr) {
      error = at(places, l.line) + "link names an unknown place";
      return nullptr;
    }
    bool ok = false;
    if (!traversable(m.places.get(pb->parent))) ok = m.places.set_parent(b, a);
    if (!ok && !traversable(m.places.get(pa->parent))) ok = m.places.set_parent(a, b);
    if (!ok) {
      error = at(places, l.line) + "link between \"" + l.between[0] + "\" and \"" + l.between[1] +
              "\": both already sit inside traversable places; join them with a door instead";
      return nullptr;
    }
  }
  for (const maps::Door& d : places.doors) {
    w::Door door;
    if (!door.name.assign(d.name)) {
      error = at(places, d.line) + "door name \"" + d.name + "\" is longer than " +
              std::to_string(w::kNameBytes) + " bytes";
      return nullptr;
    }
    door.place_a = m.places.find(d.between[0]);
    door.place_b = m.places.find(d.between[1]);
    door.x0_m = d.segment[0].x_m;
    door.y0_m = d.segment[0].y_m;
    door.x1_m = d.segment[1].x_m;
    door.y1_m = d.segment[1].y_m;
    door.critical = d.critical;
    door.has_opener = d.opener;
    door.state = d.critical ? w::DoorState::kUnknown
                            : (d.state == maps::DoorState::kOpen ? w::DoorState::kOpen
                                                                 : w::DoorState::kClosed);
    if (m.doors.add(door, m.places) == w::kNoIndex) {
      error = at(places, d.line) + "door \"" + d.name +
              "\" does not fit the agents' world (at most " + std::to_string(w::kMaxDoors) +
              " doors)";
      return nullptr;
    }
  }
  return out;
}

std::unique_ptr<WorldFiles> load_world_files(const std::string& map_yaml,
                                             const std::string& places_yaml, std::string& error) {
  auto map = maps::load_map(map_yaml);
  if (!map) {
    error = map.error().message();
    return nullptr;
  }
  auto places = maps::load_places(places_yaml);
  if (!places) {
    error = places.error().message();
    return nullptr;
  }
  if (auto e = maps::check_places_against_map(*places, map->grid)) {
    error = e->message();
    return nullptr;
  }
  return world_from_maps(*map, *places, error);
}

}  // namespace marca::team
