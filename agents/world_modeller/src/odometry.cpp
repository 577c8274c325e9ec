// Differential-drive dead reckoning (exact arc per reading) and the SE(2)
// helpers the localiser and the agent share.
#include "marca/agents/world_modeller/odometry.hpp"

#include <cmath>
#include <numbers>

namespace marca::agents::world_modeller {

double wrap_angle(double a_rad) noexcept {
  if (!std::isfinite(a_rad)) return 0.0;
  // Already in (-pi, pi]: the common case in the filter's inner loops, and
  // std::remainder is slow.
  if (a_rad > -std::numbers::pi && a_rad <= std::numbers::pi) return a_rad;
  double a = std::remainder(a_rad, 2.0 * std::numbers::pi);
  if (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

Pose2 relative(const Pose2& from, const Pose2& to) noexcept {
  const double c = std::cos(from.theta_rad);
  const double s = std::sin(from.theta_rad);
  const double dx = to.x_m - from.x_m;
  const double dy = to.y_m - from.y_m;
  return {c * dx + s * dy, -s * dx + c * dy, wrap_angle(to.theta_rad - from.theta_rad)};
}

Pose2 compose(const Pose2& a, const Pose2& d) noexcept {
  const double c = std::cos(a.theta_rad);
  const double s = std::sin(a.theta_rad);
  return {a.x_m + c * d.x_m - s * d.y_m, a.y_m + s * d.x_m + c * d.y_m,
          wrap_angle(a.theta_rad + d.theta_rad)};
}

bool DiffDriveOdometry::update(double left_rad, double right_rad) noexcept {
  if (!std::isfinite(left_rad) || !std::isfinite(right_rad)) {
    ++glitches_;
    return false;
  }
  if (!have_reference_) {
    left_rad_ = left_rad;
    right_rad_ = right_rad;
    have_reference_ = true;
    return false;
  }
  const double dl_rad = left_rad - left_rad_;
  const double dr_rad = right_rad - right_rad_;
  left_rad_ = left_rad;
  right_rad_ = right_rad;
  if (std::fabs(dl_rad) > cfg_.max_step_rad || std::fabs(dr_rad) > cfg_.max_step_rad) {
    ++glitches_;
    return false;
  }
  const double dl_m = cfg_.wheel_radius_m * dl_rad;
  const double dr_m = cfg_.wheel_radius_m * dr_rad;
  const double ds_m = 0.5 * (dl_m + dr_m);
  const double dth_rad = (dr_m - dl_m) / cfg_.track_m;
  const double th = pose_.theta_rad;
  if (std::fabs(dth_rad) < 1e-9) {
    pose_.x_m += ds_m * std::cos(th);
    pose_.y_m += ds_m * std::sin(th);
  } else {
    // Constant curvature between readings: the chord of an arc of radius ds/dθ.
    const double radius_m = ds_m / dth_rad;
    pose_.x_m += radius_m * (std::sin(th + dth_rad) - std::sin(th));
    pose_.y_m -= radius_m * (std::cos(th + dth_rad) - std::cos(th));
  }
  pose_.theta_rad = wrap_angle(th + dth_rad);
  travelled_m_ += std::fabs(ds_m);
  return true;
}

}  // namespace marca::agents::world_modeller
