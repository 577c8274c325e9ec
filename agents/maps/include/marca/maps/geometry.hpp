// Plain 2-D geometry types shared by the map, places, scenario and physics
// code. Map frame: x east, y north, theta counter-clockwise from +x.
#pragma once

namespace marca::maps {

struct Point2 {
  double x_m{0.0};
  double y_m{0.0};
};

struct Pose2 {
  double x_m{0.0};
  double y_m{0.0};
  double theta_rad{0.0};
};

}  // namespace marca::maps
