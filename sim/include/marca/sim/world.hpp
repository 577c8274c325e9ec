// The simulated world: the chair as an ODE multibody (chassis + occupant, two
// driven wheels on motorised hinges, two casters), the map's static geometry
// as merged boxes, doors as removable boxes, the scenario's obstacles (boxes
// the map does not have, there for a time) and people as kinematic cylinders
// on scripted paths. Passive and deterministic: nothing moves unless step()
// is called, nothing reads a clock, the same calls give the same trajectory.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "marca/sim/geometry.hpp"
#include "marca/sim/map.hpp"
#include "marca/sim/places.hpp"
#include "marca/sim/scenario.hpp"

namespace marca::sim {

// Chair model parameters (docs/sim.md explains the choices). Chair frame:
// origin at the midpoint of the drive axle on the floor, x forward, y left.
struct ChairParams {
  double chair_mass_kg{90.0};      // frame, seat, batteries, motors, wheels
  double occupant_mass_kg{45.0};   // lumped into the chassis body
  double wheel_mass_kg{3.0};       // each drive wheel (part of chair_mass_kg)
  double wheel_radius_m{0.17};
  double track_m{0.56};            // distance between the drive wheels' contact points
  double footprint_front_m{ChairFootprint{}.front_m};  // footprint: 1.1 m long, 0.7 m wide
  double footprint_rear_m{ChairFootprint{}.rear_m};
  double footprint_width_m{ChairFootprint{}.width_m};
  double body_height_m{0.90};      // collision box, from body_clearance_m up
  double body_clearance_m{0.06};   // gap between floor and the collision box
  double caster_radius_m{0.06};
  double caster_front_x_m{0.45};   // casters on the centre line
  double caster_rear_x_m{-0.40};
  double max_wheel_torque_nm{40.0};  // default motor torque limit (dParamFMax)
  double wheel_mu{0.9};            // rubber on a vinyl floor
  double caster_mu{0.002};         // swivel casters: free in any direction (their rolling
                                   // resistance is part of rolling_resistance)
  double body_mu{0.3};             // chassis against walls, doors, people
  double motor_efficiency{0.8};    // electrical <-> mechanical, both ways
  double rolling_resistance{0.015};  // tyre + caster rolling resistance coefficient (force / weight)
};

struct WorldConfig {
  ChairParams chair{};
  double default_step_s{0.001};
  bool exact_solver{false};        // true: dWorldStep (Dantzig LCP; reports LCP errors on box contacts)
  int solver_iterations{10};       // dWorldQuickStep iterations
  int clearance_every_steps{5};    // running minimum clearance update period
};

enum class HitKind : std::uint8_t { kWall, kDoor, kPerson, kObstacle };
[[nodiscard]] const char* to_string(HitKind k);

// One collision: the first step of a contact between the chair and one object
// (a contact held over many steps is one event; contact_steps counts them all).
struct Collision {
  double time_s{0.0};
  Point2 contact{};   // map frame
  Pose2 chair{};      // chair pose at that moment
  HitKind kind{HitKind::kWall};
  std::string what;   // "wall", the door's, the person's or the obstacle's name
};

struct Twist {
  double vx_mps{0.0};     // chair frame, forward
  double vy_mps{0.0};     // chair frame, left (non-zero only when sliding)
  double wz_rad_s{0.0};   // yaw rate, counter-clockwise
};

struct WheelSensor {
  double position_rad{0.0};     // accumulated (unwrapped) since the world was built, + forward
  double velocity_rad_s{0.0};   // relative to the chassis, + forward
  double torque_nm{0.0};        // motor torque applied last step
};

class World {
 public:
  static constexpr std::size_t kMaxCollisionEvents = 4096;  // then counted, not stored

  // The map's blocking cells become static boxes. Doors come from `places`
  // (may be null); each starts in its file state.
  World(const Map& map, const Places* places, const WorldConfig& config = {});
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Puts the chair at rest at `pose` (resets wheels' accumulated angles too).
  void set_chair_pose(Pose2 pose);
  // Adds the scenario's people; each is a kinematic cylinder on its path.
  void add_person(const PersonScript& person);
  // Adds an obstacle the map does not have: a static box 1 m tall, in the
  // collisions, the clearance and the laser while it is there (from_s until
  // until_s on time_s(); one due where the chair stands comes once the
  // chair's footprint has left its box).
  void add_obstacle(const StaticObstacle& obstacle);
  // Applies a whole scenario: start pose, people, obstacles. Door events are
  // applied by step() at their times.
  void apply_scenario(const Scenario& scenario);

  // Doors. False when there is no such door.
  bool open_door(const std::string& name);
  bool close_door(const std::string& name);
  bool set_door(const std::string& name, DoorState state);
  [[nodiscard]] bool door_is_open(const std::string& name) const;
  // The automatic door opener: opens only doors fitted with one.
  bool trigger_door_opener(const std::string& name);
  // Whether the obstacle is there now (false when there is no such obstacle).
  [[nodiscard]] bool obstacle_is_present(const std::string& name) const;

  // Motor commands, wheel 0 left / 1 right, + drives the chair forward.
  void set_wheel_velocity(std::size_t wheel, double rad_s);
  // 0 makes the wheel free-rolling (drive disabled).
  void set_wheel_torque_limit(std::size_t wheel, double nm);

  void step() { step(config_.default_step_s); }
  void step(double dt_s);

  [[nodiscard]] double time_s() const { return time_s_; }
  [[nodiscard]] std::uint64_t steps() const { return steps_; }
  [[nodiscard]] Pose2 pose() const;
  [[nodiscard]] Twist twist() const;
  [[nodiscard]] WheelSensor wheel_state(std::size_t wheel) const;
  // Electrical power drawn by both motors (negative when regenerating).
  [[nodiscard]] double motor_power_w() const;
  [[nodiscard]] double mechanical_power_w() const;
  [[nodiscard]] double chair_tilt_rad() const;  // angle of the chassis' z axis from vertical

  [[nodiscard]] const std::vector<Collision>& collisions() const { return collisions_; }
  [[nodiscard]] std::uint64_t collision_count() const { return collision_count_; }  // includes unstored ones
  [[nodiscard]] std::uint64_t contact_steps() const { return contact_steps_; }
  [[nodiscard]] bool in_contact() const { return in_contact_; }
  // Distance from the chair footprint to the nearest wall, closed door,
  // obstacle that is there, or person.
  [[nodiscard]] double clearance_m() const;
  // Distance from the chair footprint to the nearest walking person (1e9 with
  // none): what the occupant watches for (the simulated person's alerts).
  [[nodiscard]] double people_clearance_m() const;
  [[nodiscard]] double min_clearance_m() const { return min_clearance_m_; }
  // Calls ignored because an argument was invalid (wheel index, NaN/inf
  // value, step size outside (0, 0.1] s): counted, never applied.
  [[nodiscard]] std::uint64_t rejected_calls() const { return rejected_calls_; }

  [[nodiscard]] std::size_t static_box_count() const;
  [[nodiscard]] const OccupancyGrid& grid() const { return grid_; }
  [[nodiscard]] const ChairParams& chair() const { return config_.chair; }
  // Footprint corners in the map frame (front-left, rear-left, rear-right, front-right).
  [[nodiscard]] std::array<Point2, 4> footprint() const;
  [[nodiscard]] std::vector<Point2> person_positions() const;
  // The chair said "excuse me": every yielding person within reach ahead of
  // it (or beside it) steps aside now, as far as the walls allow, or, with
  // no room beside them, walks back to where there is. Returns how many heard.
  std::size_t excuse_me();
  [[nodiscard]] std::uint32_t excuses_heard() const { return excuses_heard_; }

  // Nearest hit of a horizontal ray at height z_m against doors, obstacles and
  // people (what the map does not have); max_range_m when nothing is hit.
  // Used by the laser.
  [[nodiscard]] double cast_ray_dynamic(Point2 from, double angle_rad, double z_m, double max_range_m) const;

 private:
  struct Impl;
  void update_people(double t_s);
  std::uint32_t excuses_heard_{0};
  void apply_door_events();
  void update_obstacles();
  void update_clearance();

  WorldConfig config_;
  OccupancyGrid grid_;
  DistanceField distance_;
  std::unique_ptr<Impl> impl_;
  double time_s_{0.0};
  std::uint64_t steps_{0};
  std::vector<Collision> collisions_;
  std::uint64_t collision_count_{0};
  std::uint64_t contact_steps_{0};
  bool in_contact_{false};
  double min_clearance_m_{1e9};
  std::uint64_t rejected_calls_{0};
  std::vector<DoorEvent> door_events_;
  std::size_t next_door_event_{0};
};

}  // namespace marca::sim
