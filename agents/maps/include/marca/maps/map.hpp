// Occupancy maps in the ROS map_server format (YAML + PGM) and what is derived
// from them: the occupancy grid, the obstacle boxes the physics uses and the
// distance field used for clearance. ODE-free: the controller's World Modeller
// holds the same grid.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "marca/maps/geometry.hpp"
#include "marca/maps/pgm.hpp"
#include "marca/maps/result.hpp"

namespace marca::maps {

enum class MapMode : std::uint8_t { kTrinary, kScale, kRaw };
enum class CellClass : std::uint8_t { kFree, kOccupied, kUnknown };

// The YAML side of a map, as map_server reads it.
struct MapInfo {
  std::string image;             // as written in the YAML
  std::string image_path;        // resolved against the YAML file's folder
  double resolution_m{0.05};     // cell edge
  Pose2 origin{};                // pose of the lower-left pixel's corner in the map frame
  bool negate{false};
  double occupied_thresh{0.65};
  double free_thresh{0.196};
  MapMode mode{MapMode::kTrinary};
};

// Grid indices: ix grows with x, iy grows with y (iy = 0 is the BOTTOM row,
// i.e. the image's last row), as in nav_msgs/OccupancyGrid.
class OccupancyGrid {
 public:
  OccupancyGrid() = default;
  OccupancyGrid(int width, int height, double resolution_m, Pose2 origin);

  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  [[nodiscard]] double resolution_m() const { return resolution_m_; }
  [[nodiscard]] const Pose2& origin() const { return origin_; }
  [[nodiscard]] double width_m() const { return width_ * resolution_m_; }
  [[nodiscard]] double height_m() const { return height_ * resolution_m_; }

  [[nodiscard]] bool in_bounds(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < width_ && iy < height_; }
  [[nodiscard]] CellClass cell(int ix, int iy) const { return cells_[index(ix, iy)]; }
  // nav_msgs/OccupancyGrid value: 0..100, -1 unknown (raw mode: the pixel value).
  [[nodiscard]] std::int16_t value(int ix, int iy) const { return values_[index(ix, iy)]; }
  void set(int ix, int iy, CellClass c, std::int16_t value);

  // Is this cell static geometry? Occupied always; unknown when the grid was
  // built with unknown_is_obstacle (out of bounds counts as an obstacle).
  [[nodiscard]] bool blocking(int ix, int iy) const;
  void set_unknown_is_obstacle(bool b) { unknown_is_obstacle_ = b; }
  [[nodiscard]] bool unknown_is_obstacle() const { return unknown_is_obstacle_; }

  // Map frame <-> grid frame (the grid frame is the origin pose's frame).
  [[nodiscard]] Point2 to_grid_frame(Point2 map) const;
  [[nodiscard]] Point2 to_map_frame(Point2 grid) const;
  // False when outside the grid.
  [[nodiscard]] bool world_to_cell(Point2 map, int& ix, int& iy) const;
  [[nodiscard]] Point2 cell_center(int ix, int iy) const;

  [[nodiscard]] std::size_t count(CellClass c) const;

 private:
  [[nodiscard]] std::size_t index(int ix, int iy) const {
    return static_cast<std::size_t>(iy) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(ix);
  }
  int width_{0};
  int height_{0};
  double resolution_m_{0.05};
  Pose2 origin_{};
  double cos_{1.0};
  double sin_{0.0};
  bool unknown_is_obstacle_{true};
  std::vector<CellClass> cells_;
  std::vector<std::int16_t> values_;
};

struct Map {
  MapInfo info;
  OccupancyGrid grid;
};

struct MapLoadOptions {
  bool unknown_is_obstacle{true};  // unknown cells become static geometry too
};

// Applies map_server's rules to a decoded image (useful without files).
OccupancyGrid grid_from_image(const PgmImage& image, const MapInfo& info);

Result<Map> load_map(const std::string& yaml_path, const MapLoadOptions& options = {});

// A rectangle of blocking cells, half-open: [ix0, ix1) x [iy0, iy1).
struct CellRect {
  int ix0{0};
  int iy0{0};
  int ix1{0};
  int iy1{0};
  [[nodiscard]] int cells() const { return (ix1 - ix0) * (iy1 - iy0); }
};

// Covers exactly the blocking cells with disjoint rectangles: runs along each
// row, then identical runs of consecutive rows merged into one rectangle.
std::vector<CellRect> merge_boxes(const OccupancyGrid& grid);

// Euclidean distance from every cell centre to the nearest blocking cell
// centre (exact, Felzenszwalb-Huttenlocher). Clearance of a point is
// distance_m() minus half a cell.
class DistanceField {
 public:
  DistanceField() = default;
  explicit DistanceField(const OccupancyGrid& grid);

  [[nodiscard]] bool empty() const { return dist_m_.empty(); }
  // Distance to the nearest obstacle cell's boundary from a map point; 0 inside
  // an obstacle or outside the grid.
  [[nodiscard]] double clearance_m(Point2 map) const;
  [[nodiscard]] double cell_distance_m(int ix, int iy) const {
    return static_cast<double>(dist_m_[static_cast<std::size_t>(iy) * static_cast<std::size_t>(width_) +
                                       static_cast<std::size_t>(ix)]);
  }

 private:
  OccupancyGrid frame_;  // geometry only (no cells): the copy keeps the field self-contained
  int width_{0};
  int height_{0};
  std::vector<float> dist_m_;
};

// Static part of a laser beam: distance to the first blocking cell along the
// ray (Amanatides-Woo grid traversal), max_range_m when there is none within
// range or the ray leaves the map first; 0 when `from` is in a blocking cell.
[[nodiscard]] double cast_ray_grid(const OccupancyGrid& grid, Point2 from, double angle_rad, double max_range_m);

}  // namespace marca::maps
