// map_server-compatible map loading, box merging and the distance field.
#include "marca/maps/map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "marca/maps/yaml_util.hpp"

namespace marca::maps {

OccupancyGrid::OccupancyGrid(int width, int height, double resolution_m, Pose2 origin)
    : width_(std::max(width, 0)),
      height_(std::max(height, 0)),
      resolution_m_(resolution_m),
      origin_(origin),
      cos_(std::cos(origin.theta_rad)),
      sin_(std::sin(origin.theta_rad)),
      cells_(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_), CellClass::kFree),
      values_(cells_.size(), 0) {}

void OccupancyGrid::set(int ix, int iy, CellClass c, std::int16_t value) {
  cells_[index(ix, iy)] = c;
  values_[index(ix, iy)] = value;
}

bool OccupancyGrid::blocking(int ix, int iy) const {
  if (!in_bounds(ix, iy)) return true;
  const CellClass c = cells_[index(ix, iy)];
  return c == CellClass::kOccupied || (c == CellClass::kUnknown && unknown_is_obstacle_);
}

Point2 OccupancyGrid::to_grid_frame(Point2 m) const {
  const double dx = m.x_m - origin_.x_m;
  const double dy = m.y_m - origin_.y_m;
  return {cos_ * dx + sin_ * dy, -sin_ * dx + cos_ * dy};
}

Point2 OccupancyGrid::to_map_frame(Point2 g) const {
  return {origin_.x_m + cos_ * g.x_m - sin_ * g.y_m, origin_.y_m + sin_ * g.x_m + cos_ * g.y_m};
}

bool OccupancyGrid::world_to_cell(Point2 map, int& ix, int& iy) const {
  const Point2 g = to_grid_frame(map);
  const double fx = std::floor(g.x_m / resolution_m_);
  const double fy = std::floor(g.y_m / resolution_m_);
  if (fx < 0.0 || fy < 0.0 || fx >= width_ || fy >= height_) return false;
  ix = static_cast<int>(fx);
  iy = static_cast<int>(fy);
  return true;
}

Point2 OccupancyGrid::cell_center(int ix, int iy) const {
  return to_map_frame({(ix + 0.5) * resolution_m_, (iy + 0.5) * resolution_m_});
}

std::size_t OccupancyGrid::count(CellClass c) const {
  return static_cast<std::size_t>(std::count(cells_.begin(), cells_.end(), c));
}

OccupancyGrid grid_from_image(const PgmImage& image, const MapInfo& info) {
  OccupancyGrid grid(image.width, image.height, info.resolution_m, info.origin);
  const double maxval = image.maxval;
  for (int row = 0; row < image.height; ++row) {
    const int iy = image.height - 1 - row;  // image row 0 is the top of the map
    for (int ix = 0; ix < image.width; ++ix) {
      const double v = image.at(ix, row);
      const double p = info.negate ? v / maxval : (maxval - v) / maxval;
      CellClass c = CellClass::kUnknown;
      std::int16_t value = -1;
      if (info.mode == MapMode::kRaw) {
        // Raw: the pixel is the occupancy value itself (0..100, else unknown).
        value = static_cast<std::int16_t>(image.at(ix, row));
        const double pct = value;
        if (value > 100) {
          c = CellClass::kUnknown;
        } else if (pct > info.occupied_thresh * 100.0) {
          c = CellClass::kOccupied;
        } else if (pct < info.free_thresh * 100.0) {
          c = CellClass::kFree;
        }
      } else if (p > info.occupied_thresh) {
        c = CellClass::kOccupied;
        value = 100;
      } else if (p < info.free_thresh) {
        c = CellClass::kFree;
        value = 0;
      } else if (info.mode == MapMode::kScale) {
        value = static_cast<std::int16_t>(
            std::lround(99.0 * (p - info.free_thresh) / (info.occupied_thresh - info.free_thresh)));
      }
      grid.set(ix, iy, c, value);
    }
  }
  return grid;
}

Result<Map> load_map(const std::string& yaml_path, const MapLoadOptions& options) {
  using detail::FieldError;
  const detail::YamlDoc doc(yaml_path);
  Map map;
  try {
    const YAML::Node root = doc.load();
    doc.only_keys(root, {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode"},
                  "the map file");
    MapInfo& info = map.info;
    info.image = doc.text(root, "image");
    info.image_path = detail::resolve_relative(yaml_path, info.image);
    info.resolution_m = doc.number(root, "resolution");
    if (!(info.resolution_m > 0.0)) doc.fail(root["resolution"], "'resolution' must be > 0 (metres per cell)");
    info.origin = doc.pose(root, "origin");
    info.negate = doc.flag_or(root, "negate", false);
    info.occupied_thresh = doc.number_or(root, "occupied_thresh", 0.65);
    info.free_thresh = doc.number_or(root, "free_thresh", 0.196);
    if (info.occupied_thresh < 0.0 || info.occupied_thresh > 1.0) {
      doc.fail(root["occupied_thresh"], "'occupied_thresh' must be in 0..1");
    }
    if (info.free_thresh < 0.0 || info.free_thresh > 1.0) doc.fail(root["free_thresh"], "'free_thresh' must be in 0..1");
    if (info.free_thresh >= info.occupied_thresh) {
      doc.fail(root["free_thresh"], "'free_thresh' must be lower than 'occupied_thresh'");
    }
    const std::string mode = doc.text_or(root, "mode", "trinary");
    if (mode == "trinary") {
      info.mode = MapMode::kTrinary;
    } else if (mode == "scale") {
      info.mode = MapMode::kScale;
    } else if (mode == "raw") {
      info.mode = MapMode::kRaw;
    } else {
      doc.fail(root["mode"], "'mode' must be trinary, scale or raw (got '" + mode + "')");
    }
    auto image = load_pgm(info.image_path);
    if (!image.ok()) {
      LoadError e = image.error();
      e.what = e.what + " (image of map " + yaml_path + ":" + std::to_string(doc.line_of(root["image"])) + ")";
      return e;
    }
    map.grid = grid_from_image(*image, info);
    map.grid.set_unknown_is_obstacle(options.unknown_is_obstacle);
  } catch (const FieldError& e) {
    return e.error;
  }
  return map;
}

std::vector<CellRect> merge_boxes(const OccupancyGrid& grid) {
  std::vector<CellRect> done;
  // Rectangles still open at the previous row, ordered by ix0 (runs do not overlap).
  std::vector<CellRect> open;
  std::vector<CellRect> next;
  for (int iy = 0; iy < grid.height(); ++iy) {
    next.clear();
    std::size_t k = 0;  // cursor into `open`, which is sorted like the runs
    int ix = 0;
    while (ix < grid.width()) {
      if (!grid.blocking(ix, iy)) {
        ++ix;
        continue;
      }
      const int x0 = ix;
      while (ix < grid.width() && grid.blocking(ix, iy)) ++ix;
      const int x1 = ix;
      while (k < open.size() && open[k].ix0 < x0) done.push_back(open[k++]);
      if (k < open.size() && open[k].ix0 == x0 && open[k].ix1 == x1) {
        CellRect r = open[k++];
        r.iy1 = iy + 1;
        next.push_back(r);
      } else {
        next.push_back(CellRect{x0, iy, x1, iy + 1});
      }
    }
    while (k < open.size()) done.push_back(open[k++]);
    std::swap(open, next);
  }
  done.insert(done.end(), open.begin(), open.end());
  return done;
}

namespace {

// 1-D squared distance transform of f (lower envelope of parabolas).
// v and z are scratch of n and n + 1 entries.
void edt_1d(const double* f, double* d, int n, int* v, double* z) {
  const double inf = std::numeric_limits<double>::infinity();
  int k = 0;
  v[0] = 0;
  z[0] = -inf;
  z[1] = inf;
  for (int q = 1; q < n; ++q) {
    double s = 0.0;
    for (;;) {
      const int p = v[k];
      s = ((f[q] + q * static_cast<double>(q)) - (f[p] + p * static_cast<double>(p))) / (2.0 * (q - p));
      if (s > z[k]) break;
      --k;  // z[0] is -inf, so k never drops below 0
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = inf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = q - v[k];
    d[q] = dq * dq + f[v[k]];
  }
}

}  // namespace

DistanceField::DistanceField(const OccupancyGrid& grid)
    : frame_(0, 0, grid.resolution_m(), grid.origin()), width_(grid.width()), height_(grid.height()) {
  const auto w = static_cast<std::size_t>(width_);
  const auto h = static_cast<std::size_t>(height_);
  // Large but finite: keeps the parabola arithmetic away from inf - inf.
  const double far = 1e12;
  std::vector<double> sq(w * h, far);
  for (int iy = 0; iy < height_; ++iy) {
    for (int ix = 0; ix < width_; ++ix) {
      if (grid.blocking(ix, iy)) sq[static_cast<std::size_t>(iy) * w + static_cast<std::size_t>(ix)] = 0.0;
    }
  }
  const std::size_t n = std::max(w, h);
  std::vector<double> f(n);
  std::vector<double> d(n);
  std::vector<int> v(n);
  std::vector<double> z(n + 1);
  for (std::size_t ix = 0; ix < w; ++ix) {  // columns
    for (std::size_t iy = 0; iy < h; ++iy) f[iy] = sq[iy * w + ix];
    edt_1d(f.data(), d.data(), height_, v.data(), z.data());
    for (std::size_t iy = 0; iy < h; ++iy) sq[iy * w + ix] = d[iy];
  }
  for (std::size_t iy = 0; iy < h; ++iy) {  // rows
    edt_1d(&sq[iy * w], d.data(), width_, v.data(), z.data());
    for (std::size_t ix = 0; ix < w; ++ix) sq[iy * w + ix] = d[ix];
  }
  dist_m_.resize(w * h);
  const double res = grid.resolution_m();
  for (std::size_t i = 0; i < w * h; ++i) dist_m_[i] = static_cast<float>(std::sqrt(sq[i]) * res);
}

double DistanceField::clearance_m(Point2 map) const {
  if (dist_m_.empty()) return 0.0;
  const Point2 g = frame_.to_grid_frame(map);
  const double res = frame_.resolution_m();
  const double fx = std::floor(g.x_m / res);
  const double fy = std::floor(g.y_m / res);
  if (fx < 0.0 || fy < 0.0 || fx >= width_ || fy >= height_) return 0.0;
  const double d = cell_distance_m(static_cast<int>(fx), static_cast<int>(fy)) - 0.5 * res;
  return std::max(d, 0.0);
}

double cast_ray_grid(const OccupancyGrid& grid, Point2 from, double angle_rad, double max_range_m) {
  const double res = grid.resolution_m();
  const Point2 g = grid.to_grid_frame(from);
  const double a = angle_rad - grid.origin().theta_rad;
  const double dx = std::cos(a);
  const double dy = std::sin(a);
  // Everything below is in cell units.
  const double x = g.x_m / res;
  const double y = g.y_m / res;
  const double fx = std::floor(x);
  const double fy = std::floor(y);
  if (fx < 0.0 || fy < 0.0 || fx >= grid.width() || fy >= grid.height()) return max_range_m;
  int ix = static_cast<int>(fx);
  int iy = static_cast<int>(fy);
  const double inf = std::numeric_limits<double>::infinity();
  const int step_x = dx > 0.0 ? 1 : -1;
  const int step_y = dy > 0.0 ? 1 : -1;
  const double delta_x = dx != 0.0 ? 1.0 / std::fabs(dx) : inf;
  const double delta_y = dy != 0.0 ? 1.0 / std::fabs(dy) : inf;
  double t_x = dx != 0.0 ? (dx > 0.0 ? fx + 1.0 - x : x - fx) * delta_x : inf;
  double t_y = dy != 0.0 ? (dy > 0.0 ? fy + 1.0 - y : y - fy) * delta_y : inf;
  const double t_max = max_range_m / res;
  double t = 0.0;
  // Each iteration crosses one cell boundary: bounded by the cells within range.
  const int max_iter = static_cast<int>(2.0 * t_max) + 4;
  for (int i = 0; i < max_iter; ++i) {
    if (grid.blocking(ix, iy)) return std::min(t * res, max_range_m);
    if (t_x < t_y) {
      t = t_x;
      t_x += delta_x;
      ix += step_x;
    } else {
      t = t_y;
      t_y += delta_y;
      iy += step_y;
    }
    if (t > t_max || !grid.in_bounds(ix, iy)) return max_range_m;
  }
  return max_range_m;
}

}  // namespace marca::maps
