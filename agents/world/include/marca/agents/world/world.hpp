// Controller-side world data: the occupancy grid (a view of caller-owned cells),
// the symbolic places with their hierarchy and the doors. Filled once at
// configure time (off the RT path), read-only afterwards except door states,
// which the World Modeller updates. No simulator code: firmware converts files.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace marca::agents::world {

inline constexpr std::size_t kMaxPlaces = 64;
inline constexpr std::size_t kMaxDoors = 32;
inline constexpr std::size_t kNameBytes = 40;      // bytes of a label, no terminator
inline constexpr std::uint8_t kNoIndex = 0xFF;     // "no place/door": root parent, not found

// A label people understand ("Ana's office") or a world-model symbol ("p1").
// Any bytes are allowed (spaces, apostrophes, UTF-8); too long is refused, not cut.
class Name {
 public:
  constexpr Name() noexcept = default;
  [[nodiscard]] bool assign(std::string_view s) noexcept;
  [[nodiscard]] std::string_view view() const noexcept { return {text_.data(), length_}; }
  [[nodiscard]] bool empty() const noexcept { return length_ == 0; }
  [[nodiscard]] bool equals_exact(std::string_view s) const noexcept { return view() == s; }
  [[nodiscard]] bool equals_icase(std::string_view s) const noexcept;  // ASCII folding only

 private:
  std::array<char, kNameBytes> text_{};
  std::uint8_t length_{0};
};

// Occupancy grid over cells the caller owns (the configuration loader keeps them
// alive for the controller's lifetime).
// Cell encoding (ROS nav_msgs/OccupancyGrid): -1 unknown, 0 free .. 100 occupied
// (percent). Row order: row 0 is the LOWEST y of the map frame, index =
// row * width + col, col 0 the lowest x (ROS convention; PGM files, which start
// with the top row, must be flipped by the loader). Cell (col,row) covers
// [col, col+1) x [row, row+1) cells from the origin, in the grid's own frame,
// which is rotated by origin_yaw_rad about (origin_x_m, origin_y_m).
struct GridView {
  std::uint32_t width{0};
  std::uint32_t height{0};
  double resolution_m{0.05};   // cell edge
  double origin_x_m{0.0};      // map-frame pose of the corner of cell (0, 0)
  double origin_y_m{0.0};
  double origin_yaw_rad{0.0};
  const std::int8_t* cells{nullptr};

  static constexpr std::int8_t kUnknown = -1;
  static constexpr std::int8_t kOccupiedThreshold = 65;  // >= : an obstacle (map_server default)

  [[nodiscard]] bool valid() const noexcept {
    return cells != nullptr && width > 0 && height > 0 && resolution_m > 0.0;
  }
  [[nodiscard]] std::size_t size() const noexcept {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  }
  [[nodiscard]] std::int8_t at(std::uint32_t col, std::uint32_t row) const noexcept {
    return cells[static_cast<std::size_t>(row) * width + col];
  }
  [[nodiscard]] bool occupied(std::uint32_t col, std::uint32_t row) const noexcept {
    return at(col, row) >= kOccupiedThreshold;
  }
  // Map frame -> cell; false outside the grid.
  [[nodiscard]] bool to_cell(double x_m, double y_m, std::uint32_t& col,
                             std::uint32_t& row) const noexcept;
  // Map frame -> continuous grid coordinates in cells (may be outside).
  void to_grid(double x_m, double y_m, double& gx, double& gy) const noexcept;
  // Centre of a cell in the map frame.
  void cell_centre(std::uint32_t col, std::uint32_t row, double& x_m, double& y_m) const noexcept;
};

enum class PlaceKind : std::uint8_t {
  kBuilding, kFloor, kArea, kRoom, kCorridor, kDoor, kElevator, kDock, kOther
};
[[nodiscard]] std::string_view to_string(PlaceKind k) noexcept;

struct Place {
  Name name;
  PlaceKind kind{PlaceKind::kRoom};
  double x_m{0.0};        // map frame; for an area, its representative point
  double y_m{0.0};
  double theta_rad{0.0};  // heading to arrive with
  std::uint8_t parent{kNoIndex};  // enclosing place (room -> area -> floor), kNoIndex = root
};

// Bounded table; indices are stable (no removal), which the hmi "go-to <index>"
// command and door place references rely on.
class PlaceTable {
 public:
  // Index of the new place, or kNoIndex when full, the name is empty/too long,
  // already used (exact) or the parent index is not an existing place.
  [[nodiscard]] std::uint8_t add(std::string_view name, PlaceKind kind, double x_m, double y_m,
                                 double theta_rad, std::uint8_t parent = kNoIndex) noexcept;
  // Re-parents a place (files may name a parent declared after the child, and
  // indices must stay in file order). False for a bad index or a cycle.
  [[nodiscard]] bool set_parent(std::uint8_t index, std::uint8_t parent) noexcept;
  // Exact match first, else the first case-insensitive match; kNoIndex if none.
  [[nodiscard]] std::uint8_t find(std::string_view label) const noexcept;
  [[nodiscard]] const Place* get(std::uint8_t index) const noexcept {
    return index < count_ ? &items_[index] : nullptr;
  }
  [[nodiscard]] std::size_t size() const noexcept { return count_; }
  // True if `ancestor` encloses `index` (transitively); bounded by kMaxPlaces hops.
  [[nodiscard]] bool within(std::uint8_t index, std::uint8_t ancestor) const noexcept;

 private:
  std::array<Place, kMaxPlaces> items_{};
  std::uint8_t count_{0};
};

enum class DoorState : std::uint8_t { kUnknown, kOpen, kClosed, kLocked };
[[nodiscard]] std::string_view to_string(DoorState s) noexcept;  // "unknown", "open", ...

struct Door {
  Name name;
  std::uint8_t place_a{kNoIndex};  // the two places it joins
  std::uint8_t place_b{kNoIndex};
  double x0_m{0.0}, y0_m{0.0}, x1_m{0.0}, y1_m{0.0};  // the doorway segment, map frame
  DoorState state{DoorState::kUnknown};  // the only field mutable at run time
  bool critical{false};    // passing it needs care (narrow, heavy): planners may prefer people
  bool has_opener{false};  // an automatic opener the robot can trigger
};

class DoorTable {
 public:
  // Index of the new door or kNoIndex (full, bad name, duplicate, unknown place).
  [[nodiscard]] std::uint8_t add(const Door& door, const PlaceTable& places) noexcept;
  [[nodiscard]] std::uint8_t find(std::string_view label) const noexcept;
  [[nodiscard]] const Door* get(std::uint8_t index) const noexcept {
    return index < count_ ? &items_[index] : nullptr;
  }
  [[nodiscard]] std::size_t size() const noexcept { return count_; }
  bool set_state(std::uint8_t index, DoorState s) noexcept;  // false: no such door

 private:
  std::array<Door, kMaxDoors> items_{};
  std::uint8_t count_{0};
};

struct WorldModel {
  GridView grid;
  PlaceTable places;
  DoorTable doors;
};

}  // namespace marca::agents::world
