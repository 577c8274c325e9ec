// Differential-drive kinematics, rate limiting, wheel odometry and a go-to-point
// controller: the plain, loop-free maths of the controller composition (each
// testable on its own, PX4 AttitudeControl style).
//
// Frames and signs: the chair frame has x forward, y left, z up; yaw (theta) is
// counter-clockwise positive. v is the forward speed of the axle midpoint, omega
// the yaw rate. Wheel angular velocities are "+ = the wheel drives the chair forward".
//
//   wheel speeds      w_left  = (v - omega * track / 2) / r
//                     w_right = (v + omega * track / 2) / r
//   inverse           v       = r * (w_right + w_left) / 2
//                     omega   = r * (w_right - w_left) / track
//   odometry step     ds = r * (dphi_right + dphi_left) / 2
//   (midpoint rule)   dtheta = r * (dphi_right - dphi_left) / track
//                     x += ds * cos(theta + dtheta / 2)
//                     y += ds * sin(theta + dtheta / 2)
//                     theta = wrap(theta + dtheta)
// with r the wheel radius (m), track the distance between the wheel contact
// points (m) and dphi the change of each wheel's accumulated angle (rad).
#pragma once

#include <cstdint>

#include "marca/hal/sensor_snapshot.hpp"

namespace marca::controller {

struct DiffDriveGeometry {
  double wheel_radius_m{0.165};  // 13" drive wheel of a typical power chair
  double track_m{0.56};          // wheel contact points, left to right
  [[nodiscard]] bool valid() const noexcept;
};

struct Twist {
  double v_mps{0.0};
  double omega_rad_s{0.0};
};

struct WheelSpeeds {
  double left_rad_s{0.0};
  double right_rad_s{0.0};
};

struct Pose2d {
  double x_m{0.0};
  double y_m{0.0};
  double theta_rad{0.0};  // (-pi, pi]
};

[[nodiscard]] double wrap_angle(double a) noexcept;

[[nodiscard]] WheelSpeeds to_wheels(const DiffDriveGeometry& g, const Twist& t) noexcept;
[[nodiscard]] Twist to_twist(const DiffDriveGeometry& g, const WheelSpeeds& w) noexcept;
// Scales both wheels by the same factor so neither exceeds max_rad_s: the path
// curvature is kept, only the speed drops.
[[nodiscard]] WheelSpeeds limit_wheels(const WheelSpeeds& w, double max_rad_s) noexcept;

// Moves value toward target by at most rise_per_s * dt when |value| grows and
// fall_per_s * dt when it shrinks (braking may be firmer than accelerating).
class SlewLimiter {
 public:
  SlewLimiter() = default;
  SlewLimiter(double rise_per_s, double fall_per_s) noexcept : rise_(rise_per_s), fall_(fall_per_s) {}
  double step(double target, double dt_s) noexcept;
  void reset(double value = 0.0) noexcept { value_ = value; }
  [[nodiscard]] double value() const noexcept { return value_; }

 private:
  double rise_{1.0};
  double fall_{1.0};
  double value_{0.0};
};

struct OdometryCounters {
  std::uint64_t updates{0};
  std::uint64_t rebased{0};    // baseline re-taken (drives not alive, first sample)
  std::uint64_t rejected{0};   // a wheel jumped farther than physically possible in one step
};

// Dead reckoning from the wheels' accumulated angles (equations above). The
// World Modeller takes this over when the agents land.
class Odometry {
 public:
  explicit Odometry(const DiffDriveGeometry& g = {}, double max_step_rad = 1.0) noexcept
      : geometry_(g), max_step_rad_(max_step_rad) {}

  // Integrates when both drives are alive; otherwise keeps the pose and re-takes
  // the baseline when they come back (no jump from a stale angle).
  void update(const hal::SensorSnapshot& s) noexcept;
  void reset(const Pose2d& p = {}) noexcept;

  [[nodiscard]] const Pose2d& pose() const noexcept { return pose_; }
  [[nodiscard]] double distance_m() const noexcept { return distance_m_; }
  [[nodiscard]] const OdometryCounters& counters() const noexcept { return counters_; }

 private:
  DiffDriveGeometry geometry_;
  double max_step_rad_;
  Pose2d pose_{};
  double distance_m_{0.0};
  bool have_prev_{false};
  double prev_left_rad_{0.0};
  double prev_right_rad_{0.0};
  OdometryCounters counters_{};
};

// What the last filter between the chosen command and the drives decided.
struct FilterVerdict {
  Twist twist{};
  // A reflex: zero at once this cycle (no slew ramp); not a latched stop.
  bool reflex_stop{false};
  // A fault the filter owns (the Sentry's laser checks): the controller
  // latches a quick stop (kStopSentry) in this cycle, with `reason` (static text).
  bool quick_stop{false};
  const char* reason{nullptr};
};

// What the "agents" slot of the task table plugs in: plan() in the agents
// task gives a motion command from the pose (false: nothing to say, the
// joystick then drives); filter() in the drive task sees whatever source won
// (joystick or plan) and may cap or stop it (the Sentry); emit() adds the
// agents' own outputs (prompts for the person) to the cycle's command, also
// while the chair is stopped. A plain planner overrides plan() only.
class MotionPlanner {
 public:
  virtual ~MotionPlanner() = default;
  [[nodiscard]] virtual bool plan(const Pose2d& pose, const hal::SensorSnapshot& s,
                                  std::int64_t now_ns, Twist& out) noexcept = 0;
  // `stopped`: safety latched a stop this cycle (the command will be a quick
  // stop whatever this returns; the filter still runs to see the cycle).
  [[nodiscard]] virtual FilterVerdict filter(const Twist& wanted, const hal::SensorSnapshot& /*s*/,
                                             std::int64_t /*now_ns*/, bool /*stopped*/) noexcept {
    return {wanted, false};
  }
  virtual void emit(hal::ActuatorCommand& /*cmd*/) noexcept {}
  // True when the filter judges the laser (staleness, stuck scans): the
  // SafetyMonitor then leaves those checks to it (one owner per check,
  // docs/architecture.md "Who owns which safety check").
  [[nodiscard]] virtual bool owns_laser_checks() const noexcept { return false; }
};

struct GoToPointConfig {
  double arrive_tolerance_m{0.10};
  double max_speed_mps{0.6};
  double max_yaw_rate_rad_s{0.8};
  double distance_gain_per_s{0.8};  // v = gain * distance, capped
  double heading_gain_per_s{1.5};   // omega = gain * heading error, capped
  double turn_in_place_rad{0.6};    // beyond this heading error: rotate first, no forward motion
};

// Drive to (x, y) in the odometry frame: heading control toward the goal,
// forward speed scaled down by the heading error, zero twist (and arrived())
// once within the tolerance.
class GoToPoint final : public MotionPlanner {
 public:
  explicit GoToPoint(const GoToPointConfig& cfg = {}) noexcept : cfg_(cfg) {}

  void set_goal(double x_m, double y_m) noexcept;
  void cancel() noexcept { active_ = false; }
  [[nodiscard]] bool active() const noexcept { return active_; }
  [[nodiscard]] bool arrived() const noexcept { return arrived_; }
  [[nodiscard]] double distance_to_goal_m() const noexcept { return distance_m_; }

  [[nodiscard]] bool plan(const Pose2d& pose, const hal::SensorSnapshot& s, std::int64_t now_ns,
                          Twist& out) noexcept override;

 private:
  GoToPointConfig cfg_;
  double goal_x_m_{0.0};
  double goal_y_m_{0.0};
  bool active_{false};
  bool arrived_{false};
  double distance_m_{0.0};
};

}  // namespace marca::controller
