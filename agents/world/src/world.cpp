// Lookups and bounded inserts of the world data types (configure time), and the
// grid frame transforms used by the World Modeller and the Planner.
#include "marca/agents/world/world.hpp"

#include <cmath>

namespace marca::agents::world {
namespace {

constexpr char fold(char c) noexcept {
  return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
}

}  // namespace

bool Name::assign(std::string_view s) noexcept {
  if (s.size() > kNameBytes) return false;
  for (std::size_t i = 0; i < s.size(); ++i) text_[i] = s[i];
  length_ = static_cast<std::uint8_t>(s.size());
  return true;
}

bool Name::equals_icase(std::string_view s) const noexcept {
  if (s.size() != length_) return false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (fold(s[i]) != fold(text_[i])) return false;
  }
  return true;
}

void GridView::to_grid(double x_m, double y_m, double& gx, double& gy) const noexcept {
  const double dx = x_m - origin_x_m;
  const double dy = y_m - origin_y_m;
  const double c = std::cos(origin_yaw_rad);
  const double s = std::sin(origin_yaw_rad);
  gx = (c * dx + s * dy) / resolution_m;
  gy = (-s * dx + c * dy) / resolution_m;
}

bool GridView::to_cell(double x_m, double y_m, std::uint32_t& col,
                       std::uint32_t& row) const noexcept {
  double gx = 0.0;
  double gy = 0.0;
  to_grid(x_m, y_m, gx, gy);
  if (!(gx >= 0.0) || !(gy >= 0.0)) return false;  // also rejects NaN
  if (gx >= static_cast<double>(width) || gy >= static_cast<double>(height)) return false;
  col = static_cast<std::uint32_t>(gx);
  row = static_cast<std::uint32_t>(gy);
  return true;
}

void GridView::cell_centre(std::uint32_t col, std::uint32_t row, double& x_m,
                           double& y_m) const noexcept {
  const double gx = (static_cast<double>(col) + 0.5) * resolution_m;
  const double gy = (static_cast<double>(row) + 0.5) * resolution_m;
  const double c = std::cos(origin_yaw_rad);
  const double s = std::sin(origin_yaw_rad);
  x_m = origin_x_m + c * gx - s * gy;
  y_m = origin_y_m + s * gx + c * gy;
}

std::string_view to_string(PlaceKind k) noexcept {
  switch (k) {
    case PlaceKind::kBuilding: return "building";
    case PlaceKind::kFloor: return "floor";
    case PlaceKind::kArea: return "area";
    case PlaceKind::kRoom: return "room";
    case PlaceKind::kCorridor: return "corridor";
    case PlaceKind::kDoor: return "door";
    case PlaceKind::kElevator: return "elevator";
    case PlaceKind::kDock: return "dock";
    case PlaceKind::kOther: return "other";
  }
  return "other";
}

std::string_view to_string(DoorState s) noexcept {
  switch (s) {
    case DoorState::kUnknown: return "unknown";
    case DoorState::kOpen: return "open";
    case DoorState::kClosed: return "closed";
    case DoorState::kLocked: return "locked";
  }
  return "unknown";
}

std::uint8_t PlaceTable::add(std::string_view name, PlaceKind kind, double x_m, double y_m,
                             double theta_rad, std::uint8_t parent) noexcept {
  if (count_ >= kMaxPlaces || name.empty() || name.size() > kNameBytes) return kNoIndex;
  if (parent != kNoIndex && parent >= count_) return kNoIndex;
  if (!std::isfinite(x_m) || !std::isfinite(y_m) || !std::isfinite(theta_rad)) return kNoIndex;
  for (std::size_t i = 0; i < count_; ++i) {
    if (items_[i].name.equals_exact(name)) return kNoIndex;
  }
  Place& p = items_[count_];
  (void)p.name.assign(name);
  p.kind = kind;
  p.x_m = x_m;
  p.y_m = y_m;
  p.theta_rad = theta_rad;
  p.parent = parent;
  return count_++;
}

std::uint8_t PlaceTable::find(std::string_view label) const noexcept {
  for (std::size_t i = 0; i < count_; ++i) {
    if (items_[i].name.equals_exact(label)) return static_cast<std::uint8_t>(i);
  }
  for (std::size_t i = 0; i < count_; ++i) {
    if (items_[i].name.equals_icase(label)) return static_cast<std::uint8_t>(i);
  }
  return kNoIndex;
}

bool PlaceTable::set_parent(std::uint8_t index, std::uint8_t parent) noexcept {
  if (index >= count_ || parent == index || (parent != kNoIndex && parent >= count_)) return false;
  // Refuse a cycle: the new parent must not already be enclosed by `index`.
  if (parent != kNoIndex && within(parent, index)) return false;
  items_[index].parent = parent;
  return true;
}

bool PlaceTable::within(std::uint8_t index, std::uint8_t ancestor) const noexcept {
  if (index >= count_ || ancestor >= count_) return false;
  std::uint8_t at = items_[index].parent;
  // add() and set_parent() keep the chain acyclic; the bound is only a guard.
  for (std::size_t hops = 0; hops < kMaxPlaces && at != kNoIndex; ++hops) {
    if (at == ancestor) return true;
    at = items_[at].parent;
  }
  return false;
}

std::uint8_t DoorTable::add(const Door& door, const PlaceTable& places) noexcept {
  if (count_ >= kMaxDoors || door.name.empty()) return kNoIndex;
  if (door.place_a != kNoIndex && places.get(door.place_a) == nullptr) return kNoIndex;
  if (door.place_b != kNoIndex && places.get(door.place_b) == nullptr) return kNoIndex;
  for (std::size_t i = 0; i < count_; ++i) {
    if (items_[i].name.equals_exact(door.name.view())) return kNoIndex;
  }
  items_[count_] = door;
  return count_++;
}

std::uint8_t DoorTable::find(std::string_view label) const noexcept {
  for (std::size_t i = 0; i < count_; ++i) {
    if (items_[i].name.equals_exact(label)) return static_cast<std::uint8_t>(i);
  }
  for (std::size_t i = 0; i < count_; ++i) {
    if (items_[i].name.equals_icase(label)) return static_cast<std::uint8_t>(i);
  }
  return kNoIndex;
}

bool DoorTable::set_state(std::uint8_t index, DoorState s) noexcept {
  if (index >= count_) return false;
  items_[index].state = s;
  return true;
}

}  // namespace marca::agents::world
