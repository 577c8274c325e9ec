// Places file loading and validation.
#include "marca/maps/places.hpp"

#include <cmath>
#include <cstdio>
#include <map>

#include "marca/maps/yaml_util.hpp"

namespace marca::maps {

double Door::width_m() const { return std::hypot(segment[1].x_m - segment[0].x_m, segment[1].y_m - segment[0].y_m); }

const Place* Places::find_place(const std::string& name) const {
  for (const auto& p : places) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

const Door* Places::find_door(const std::string& name) const {
  for (const auto& d : doors) {
    if (d.name == name) return &d;
  }
  return nullptr;
}

bool Places::is_area(const std::string& name) const {
  for (const auto& a : areas) {
    if (a.name == name) return true;
  }
  return false;
}

namespace {

std::array<std::string, 2> read_between(const detail::YamlDoc& doc, const YAML::Node& item) {
  const YAML::Node b = doc.need(item, "between");
  if (!b.IsSequence() || b.size() != 2 || !b[0].IsScalar() || !b[1].IsScalar()) {
    doc.fail(b, "'between' must be a sequence of 2 place names [\"a\", \"b\"]");
  }
  if (b[0].Scalar() == b[1].Scalar()) doc.fail(b, "'between' names the same place twice");
  return {b[0].Scalar(), b[1].Scalar()};
}

}  // namespace

Result<Places> load_places(const std::string& path) {
  const detail::YamlDoc doc(path);
  Places out;
  out.file = path;
  try {
    const YAML::Node root = doc.load();
    doc.only_keys(root, {"areas", "places", "doors", "links"}, "the places file");
    std::map<std::string, int> names;  // every name -> line of its declaration
    auto claim = [&](const YAML::Node& at, const std::string& name) {
      const auto [it, fresh] = names.emplace(name, doc.line_of(at));
      if (!fresh) {
        doc.fail(at, "duplicate name '" + name + "' (first declared at line " + std::to_string(it->second) + ")");
      }
    };

    const YAML::Node areas = doc.sequence_or_empty(root, "areas");
    for (const auto& item : areas) {
      doc.need_map(areas, item, "an 'areas' entry");
      doc.only_keys(item, {"name", "parent"}, "an area");
      Area a;
      a.name = doc.text(item, "name");
      a.parent = doc.text_or(item, "parent", "");
      a.line = doc.line_of(item);
      claim(item["name"], a.name);
      out.areas.push_back(std::move(a));
    }

    const YAML::Node places = doc.need(root, "places");
    if (!places.IsSequence() || places.size() == 0) doc.fail(places, "'places' must be a non-empty sequence");
    for (const auto& item : places) {
      doc.need_map(places, item, "a 'places' entry");
      doc.only_keys(item, {"name", "kind", "pose", "parent", "radius", "path"}, "a place");
      Place p;
      p.name = doc.text(item, "name");
      p.kind = doc.text(item, "kind");
      p.pose = doc.pose(item, "pose");
      p.parent = doc.text_or(item, "parent", "");
      p.radius_m = doc.number_or(item, "radius", 0.5);
      if (!(p.radius_m > 0.0)) doc.fail(item["radius"], "'radius' must be > 0 (metres)");
      if (item["path"].IsDefined()) p.path = doc.points(item, "path", 2);
      p.line = doc.line_of(item);
      claim(item["name"], p.name);
      out.places.push_back(std::move(p));
    }

    const YAML::Node doors = doc.sequence_or_empty(root, "doors");
    for (const auto& item : doors) {
      doc.need_map(doors, item, "a 'doors' entry");
      doc.only_keys(item, {"name", "between", "segment", "state", "critical", "opener"}, "a door");
      Door d;
      d.name = doc.text(item, "name");
      d.between = read_between(doc, item);
      const YAML::Node seg = doc.need(item, "segment");
      if (!seg.IsSequence() || seg.size() != 2) doc.fail(seg, "'segment' must be 2 points [[x1, y1], [x2, y2]]");
      d.segment = {doc.point(seg[0], "'segment' end 1"), doc.point(seg[1], "'segment' end 2")};
      if (d.width_m() < 0.1) doc.fail(seg, "'segment' is shorter than 0.1 m: a door needs a width");
      const std::string state = doc.text_or(item, "state", "open");
      if (state == "open") {
        d.state = DoorState::kOpen;
      } else if (state == "closed") {
        d.state = DoorState::kClosed;
      } else {
        doc.fail(item["state"], "'state' must be open or closed (got '" + state + "')");
      }
      d.critical = doc.flag_or(item, "critical", false);
      d.opener = doc.flag_or(item, "opener", false);
      d.line = doc.line_of(item);
      claim(item["name"], d.name);
      out.doors.push_back(std::move(d));
    }

    const YAML::Node links = doc.sequence_or_empty(root, "links");
    for (const auto& item : links) {
      doc.need_map(links, item, "a 'links' entry");
      doc.only_keys(item, {"between"}, "a link");
      out.links.push_back(Link{read_between(doc, item), doc.line_of(item)});
    }

    // References, checked after everything is declared so order does not matter.
    for (const auto& a : out.areas) {
      if (!a.parent.empty() && !out.is_area(a.parent)) {
        doc.fail_line(a.line, "area '" + a.name + "': parent '" + a.parent + "' is not a declared area");
      }
    }
    // Parent chains must end (an area's parent is an area, so only areas can loop).
    for (const auto& a : out.areas) {
      std::string cur = a.parent;
      for (std::size_t hops = 0; !cur.empty(); ++hops) {
        if (hops > out.areas.size()) doc.fail_line(a.line, "area '" + a.name + "': parent chain loops");
        for (const auto& b : out.areas) {
          if (b.name == cur) {
            cur = b.parent;
            break;
          }
        }
      }
    }
    for (const auto& p : out.places) {
      if (!p.parent.empty() && !out.is_area(p.parent) && out.find_place(p.parent) == nullptr) {
        doc.fail_line(p.line, "place '" + p.name + "': parent '" + p.parent +
                                  "' is neither a declared area nor a place (declare it under 'areas:')");
      }
      if (p.parent == p.name) doc.fail_line(p.line, "place '" + p.name + "' is its own parent");
    }
    for (const auto& d : out.doors) {
      for (const auto& b : d.between) {
        if (out.find_place(b) == nullptr) {
          doc.fail_line(d.line, "door '" + d.name + "': 'between' names unknown place '" + b + "'");
        }
      }
    }
    for (const auto& l : out.links) {
      for (const auto& b : l.between) {
        if (out.find_place(b) == nullptr) doc.fail_line(l.line, "link: 'between' names unknown place '" + b + "'");
      }
    }
  } catch (const detail::FieldError& e) {
    return e.error;
  }
  return out;
}

std::optional<LoadError> check_places_against_map(const Places& places, const OccupancyGrid& grid) {
  auto where = [&](const Point2 p) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "(%.2f, %.2f)", p.x_m, p.y_m);
    return std::string(buf);
  };
  for (const auto& p : places.places) {
    int ix = 0;
    int iy = 0;
    const Point2 at{p.pose.x_m, p.pose.y_m};
    if (!grid.world_to_cell(at, ix, iy)) {
      return LoadError{places.file, p.line, "place '" + p.name + "': pose " + where(at) + " is outside the map"};
    }
    if (grid.cell(ix, iy) == CellClass::kOccupied) {
      return LoadError{places.file, p.line, "place '" + p.name + "': pose " + where(at) + " is inside an obstacle"};
    }
    if (grid.cell(ix, iy) == CellClass::kUnknown) {
      return LoadError{places.file, p.line, "place '" + p.name + "': pose " + where(at) + " is on an unknown cell"};
    }
  }
  for (const auto& d : places.doors) {
    for (const auto& e : d.segment) {
      int ix = 0;
      int iy = 0;
      if (!grid.world_to_cell(e, ix, iy)) {
        return LoadError{places.file, d.line, "door '" + d.name + "': segment end " + where(e) + " is outside the map"};
      }
    }
  }
  return std::nullopt;
}

}  // namespace marca::maps
