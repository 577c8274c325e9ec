// ODE implementation of World. ODE types stay in this file (pimpl), so users
// of marca::sim never see <ode/ode.h>.
#include "marca/sim/world.hpp"

#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <mutex>

namespace marca::sim {

const char* to_string(HitKind k) {
  switch (k) {
    case HitKind::kWall: return "wall";
    case HitKind::kDoor: return "door";
    case HitKind::kPerson: return "person";
    case HitKind::kObstacle: return "obstacle";
  }
  return "?";
}

namespace {

// Geom tags (dGeomSetData): what a geom is, as an integer, so a contact names its object.
enum class Tag : std::uintptr_t { kGround = 1, kChassis, kWheel, kCaster, kStatic, kDoor, kPerson, kObstacle };
constexpr std::uintptr_t kTagShift = 24;

void* make_tag(Tag t, std::size_t index) {
  return reinterpret_cast<void*>((static_cast<std::uintptr_t>(t) << kTagShift) | static_cast<std::uintptr_t>(index));
}
Tag tag_kind(dGeomID g) { return static_cast<Tag>(reinterpret_cast<std::uintptr_t>(dGeomGetData(g)) >> kTagShift); }
std::size_t tag_index(dGeomID g) {
  return static_cast<std::size_t>(reinterpret_cast<std::uintptr_t>(dGeomGetData(g)) & ((1u << kTagShift) - 1u));
}

// ODE needs one global init and per-thread data in every thread that steps
// or collides; a World may be built on one thread and stepped on another.
void ode_init_for_this_thread() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  thread_local bool ready = false;
  if (!ready) {
    dAllocateODEDataForThread(static_cast<unsigned>(dAllocateMaskAll));
    ready = true;
  }
}

double wrap_pi(double a) {
  while (a > M_PI) a -= 2.0 * M_PI;
  while (a < -M_PI) a += 2.0 * M_PI;
  return a;
}

// Distance from point p to the segment ab.
double point_segment_distance(Point2 p, Point2 a, Point2 b) {
  const double vx = b.x_m - a.x_m;
  const double vy = b.y_m - a.y_m;
  const double len2 = vx * vx + vy * vy;
  double t = len2 > 0.0 ? ((p.x_m - a.x_m) * vx + (p.y_m - a.y_m) * vy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p.x_m - (a.x_m + t * vx), p.y_m - (a.y_m + t * vy));
}

// Distance from p to an oriented rectangle given in the chair frame extents.
double point_rect_distance(Point2 p, Pose2 frame, double x_min, double x_max, double half_w) {
  const double c = std::cos(frame.theta_rad);
  const double s = std::sin(frame.theta_rad);
  const double dx = p.x_m - frame.x_m;
  const double dy = p.y_m - frame.y_m;
  const double lx = c * dx + s * dy;
  const double ly = -s * dx + c * dy;
  const double ox = std::max({x_min - lx, 0.0, lx - x_max});
  const double oy = std::max(std::fabs(ly) - half_w, 0.0);
  return std::hypot(ox, oy);
}

bool segments_intersect(Point2 a, Point2 b, Point2 c, Point2 d) {
  auto cross = [](Point2 o, Point2 p, Point2 q) {
    return (p.x_m - o.x_m) * (q.y_m - o.y_m) - (p.y_m - o.y_m) * (q.x_m - o.x_m);
  };
  const double d1 = cross(c, d, a);
  const double d2 = cross(c, d, b);
  const double d3 = cross(a, b, c);
  const double d4 = cross(a, b, d);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0));
}

// Distance from p to the axis-aligned box lo..hi (0 inside).
double point_box_distance(Point2 p, Point2 lo, Point2 hi) {
  const double ox = std::max({lo.x_m - p.x_m, 0.0, p.x_m - hi.x_m});
  const double oy = std::max({lo.y_m - p.y_m, 0.0, p.y_m - hi.y_m});
  return std::hypot(ox, oy);
}

// Distance between the chair's footprint (corners `fp`, at `pose`) and the
// axis-aligned box lo..hi, 0 when they overlap: for two convex polygons apart
// it is a corner of one to the other; crossing edges are an overlap too.
double footprint_box_distance(const std::array<Point2, 4>& fp, Pose2 pose, const ChairParams& c,
                              Point2 lo, Point2 hi) {
  const std::array<Point2, 4> box{lo, Point2{hi.x_m, lo.y_m}, hi, Point2{lo.x_m, hi.y_m}};
  const double hw = 0.5 * c.footprint_width_m;
  double dist = 1e9;
  for (std::size_t e = 0; e < 4; ++e) {
    dist = std::min(dist, point_box_distance(fp[e], lo, hi));
    dist = std::min(
        dist, point_rect_distance(box[e], pose, -c.footprint_rear_m, c.footprint_front_m, hw));
    for (std::size_t k = 0; k < 4; ++k) {
      if (segments_intersect(fp[e], fp[(e + 1) % 4], box[k], box[(k + 1) % 4])) return 0.0;
    }
  }
  return dist;
}

}  // namespace

struct DoorBody {
  Door spec;
  dGeomID geom{nullptr};
  bool open{true};
  bool touching{false};
};

struct ObstacleBody {
  StaticObstacle spec;
  dGeomID geom{nullptr};
  bool present{false};
  bool touching{false};
};

struct PersonBody {
  PersonScript script;
  dBodyID body{nullptr};
  dGeomID geom{nullptr};
  std::vector<double> cumulative_m;  // path length at each vertex
  Point2 position{};
  bool touching{false};
  double walked_m{0.0};   // along the path (a yielding person may have waited)
  double last_t_s{-1.0};
  double waited_s{0.0};   // how long a yielding person has stood for the chair
  double offset_m{0.0};   // to the left of the path (a person who stepped aside)
  // A yielding person: walks; stands aside for the chair; walks back to
  // where there is room to (a narrow corridor).
  enum class Mode : std::uint8_t { kWalk, kAside, kRetreat };
  Mode mode{Mode::kWalk};
  double aside_target_m{0.0};
  bool excused{false};  // the chair said "excuse me": step aside at the next update, started or not
};

struct World::Impl {
  dWorldID world{nullptr};
  // One step threading implementation per world: ODE's shared default is not
  // safe with worlds stepping in several threads (the experiment's --jobs).
  dThreadingImplementationID threading{nullptr};
  dGeomID ground{nullptr};
  dJointGroupID contacts{nullptr};
  dBodyID chassis{nullptr};
  dGeomID chassis_box{nullptr};
  std::array<dGeomID, 2> casters{};
  std::array<dBodyID, 2> wheels{};
  std::array<dGeomID, 2> wheel_geoms{};
  std::array<dJointID, 2> hinges{};
  std::array<dJointFeedback, 2> feedback{};
  std::array<double, 2> wheel_angle_last{};
  std::array<double, 2> wheel_angle_acc{};
  std::array<double, 2> wheel_torque{};
  dGeomID ray{nullptr};

  std::vector<CellRect> rects;
  std::vector<dGeomID> statics;
  // Spatial hash of the static boxes: bucket (bx, by) of kBucketM metres lists
  // the boxes overlapping it, so a step tests only the few boxes near the chair.
  static constexpr double kBucketM = 1.0;
  int buckets_x{0};
  int buckets_y{0};
  std::vector<std::vector<std::uint32_t>> buckets;
  std::vector<std::uint32_t> seen_stamp;  // per static box: last query that tested it
  std::uint32_t query{0};
  bool touching_static{false};

  std::vector<DoorBody> doors;
  std::vector<ObstacleBody> obstacles;
  std::vector<PersonBody> people;

  // Per-step contact scratch.
  bool static_hit{false};
  Point2 static_point{};
  std::vector<std::uint8_t> door_hit;
  std::vector<Point2> door_point;
  std::vector<std::uint8_t> person_hit;
  std::vector<Point2> person_point;
  std::vector<std::uint8_t> obstacle_hit;
  std::vector<Point2> obstacle_point;

  ~Impl() {
    for (auto* g : statics) dGeomDestroy(g);
    for (auto& d : doors) dGeomDestroy(d.geom);
    for (auto& o : obstacles) dGeomDestroy(o.geom);
    for (auto& p : people) {
      dGeomDestroy(p.geom);
      dBodyDestroy(p.body);
    }
    for (auto* g : wheel_geoms) {
      if (g != nullptr) dGeomDestroy(g);
    }
    for (auto* g : casters) {
      if (g != nullptr) dGeomDestroy(g);
    }
    if (chassis_box != nullptr) dGeomDestroy(chassis_box);
    if (ground != nullptr) dGeomDestroy(ground);
    if (ray != nullptr) dGeomDestroy(ray);
    if (contacts != nullptr) dJointGroupDestroy(contacts);
    if (world != nullptr) {
      dWorldSetStepThreadingImplementation(world, nullptr, nullptr);
      dWorldDestroy(world);  // destroys bodies and joints
    }
    if (threading != nullptr) dThreadingFreeImplementation(threading);
  }
};

World::World(const Map& map, const Places* places, const WorldConfig& config)
    : config_(config), grid_(map.grid), distance_(map.grid), impl_(std::make_unique<Impl>()) {
  ode_init_for_this_thread();
  Impl& m = *impl_;
  m.world = dWorldCreate();
  m.threading = dThreadingAllocateSelfThreadedImplementation();
  if (m.threading != nullptr) {
    dWorldSetStepThreadingImplementation(m.world, dThreadingImplementationGetFunctions(m.threading), m.threading);
  }
  dWorldSetGravity(m.world, 0, 0, -9.81);
  dWorldSetQuickStepNumIterations(m.world, config_.solver_iterations);
  dWorldSetAutoDisableFlag(m.world, 0);
  dWorldSetERP(m.world, 0.2);
  dWorldSetCFM(m.world, 1e-6);
  dWorldSetContactSurfaceLayer(m.world, 0.001);
  m.contacts = dJointGroupCreate(0);
  m.ground = dCreatePlane(nullptr, 0, 0, 1, 0);
  dGeomSetData(m.ground, make_tag(Tag::kGround, 0));
  m.ray = dCreateRay(nullptr, 1.0);

  // Static geometry: merged boxes, 2 m tall, in the grid's frame.
  m.rects = merge_boxes(grid_);
  const double res = grid_.resolution_m();
  const double yaw = grid_.origin().theta_rad;
  dMatrix3 r_grid;
  dRFromAxisAndAngle(r_grid, 0, 0, 1, yaw);
  m.buckets_x = std::max(1, static_cast<int>(std::ceil(grid_.width_m() / Impl::kBucketM)));
  m.buckets_y = std::max(1, static_cast<int>(std::ceil(grid_.height_m() / Impl::kBucketM)));
  m.buckets.resize(static_cast<std::size_t>(m.buckets_x) * static_cast<std::size_t>(m.buckets_y));
  for (std::size_t i = 0; i < m.rects.size(); ++i) {
    const CellRect& r = m.rects[i];
    const double lx = (r.ix1 - r.ix0) * res;
    const double ly = (r.iy1 - r.iy0) * res;
    const Point2 c = grid_.to_map_frame({(r.ix0 + r.ix1) * 0.5 * res, (r.iy0 + r.iy1) * 0.5 * res});
    dGeomID g = dCreateBox(nullptr, lx, ly, 2.0);
    dGeomSetPosition(g, c.x_m, c.y_m, 1.0);
    dGeomSetRotation(g, r_grid);
    dGeomSetData(g, make_tag(Tag::kStatic, i));
    m.statics.push_back(g);
    // Buckets are in the grid frame, like the rectangles.
    const int bx0 = static_cast<int>(r.ix0 * res / Impl::kBucketM);
    const int bx1 = std::min(m.buckets_x - 1, static_cast<int>((r.ix1 * res - 1e-9) / Impl::kBucketM));
    const int by0 = static_cast<int>(r.iy0 * res / Impl::kBucketM);
    const int by1 = std::min(m.buckets_y - 1, static_cast<int>((r.iy1 * res - 1e-9) / Impl::kBucketM));
    for (int by = by0; by <= by1; ++by) {
      for (int bx = bx0; bx <= bx1; ++bx) {
        m.buckets[static_cast<std::size_t>(by) * static_cast<std::size_t>(m.buckets_x) + static_cast<std::size_t>(bx)]
            .push_back(static_cast<std::uint32_t>(i));
      }
    }
  }
  m.seen_stamp.assign(m.rects.size(), 0);

  // Doors: thin boxes across the opening, 2 m tall.
  if (places != nullptr) {
    for (const Door& d : places->doors) {
      DoorBody b;
      b.spec = d;
      const Point2 a = d.segment[0];
      const Point2 e = d.segment[1];
      b.geom = dCreateBox(nullptr, d.width_m(), 0.05, 2.0);
      dGeomSetPosition(b.geom, (a.x_m + e.x_m) * 0.5, (a.y_m + e.y_m) * 0.5, 1.0);
      dMatrix3 rd;
      dRFromAxisAndAngle(rd, 0, 0, 1, std::atan2(e.y_m - a.y_m, e.x_m - a.x_m));
      dGeomSetRotation(b.geom, rd);
      dGeomSetData(b.geom, make_tag(Tag::kDoor, m.doors.size()));
      b.open = d.state == DoorState::kOpen;
      m.doors.push_back(b);
    }
  }
  m.door_hit.assign(m.doors.size(), 0);
  m.door_point.assign(m.doors.size(), Point2{});

  // The chair. Bodies are created once; set_chair_pose() places them.
  const ChairParams& c = config_.chair;
  m.chassis = dBodyCreate(m.world);
  dMass mass;
  const double body_mass = c.chair_mass_kg - 2.0 * c.wheel_mass_kg + c.occupant_mass_kg;
  const double length = c.footprint_front_m + c.footprint_rear_m;
  dMassSetBoxTotal(&mass, body_mass, length, c.footprint_width_m, c.body_height_m);
  dBodySetMass(m.chassis, &mass);
  m.chassis_box = dCreateBox(nullptr, length, c.footprint_width_m, c.body_height_m);
  dGeomSetBody(m.chassis_box, m.chassis);
  // Body origin is the axle midpoint at wheel-centre height; the box sits above the floor.
  dGeomSetOffsetPosition(m.chassis_box, (c.footprint_front_m - c.footprint_rear_m) * 0.5, 0,
                         c.body_clearance_m + c.body_height_m * 0.5 - c.wheel_radius_m);
  dGeomSetData(m.chassis_box, make_tag(Tag::kChassis, 0));
  const std::array<double, 2> caster_x{c.caster_front_x_m, c.caster_rear_x_m};
  for (std::size_t i = 0; i < 2; ++i) {
    m.casters[i] = dCreateSphere(nullptr, c.caster_radius_m);
    dGeomSetBody(m.casters[i], m.chassis);
    dGeomSetOffsetPosition(m.casters[i], caster_x[i], 0, c.caster_radius_m - c.wheel_radius_m);
    dGeomSetData(m.casters[i], make_tag(Tag::kCaster, i));
    m.wheels[i] = dBodyCreate(m.world);
    dMass wm;
    dMassSetCylinderTotal(&wm, c.wheel_mass_kg, 2, c.wheel_radius_m, 0.06);  // axis along body y
    dBodySetMass(m.wheels[i], &wm);
    m.wheel_geoms[i] = dCreateSphere(nullptr, c.wheel_radius_m);
    dGeomSetBody(m.wheel_geoms[i], m.wheels[i]);
    dGeomSetData(m.wheel_geoms[i], make_tag(Tag::kWheel, i));
    m.hinges[i] = dJointCreateHinge(m.world, nullptr);
  }
  set_chair_pose(Pose2{});
  for (std::size_t i = 0; i < 2; ++i) set_wheel_torque_limit(i, c.max_wheel_torque_nm);
}

World::~World() = default;

void World::set_chair_pose(Pose2 pose) {
  Impl& m = *impl_;
  const ChairParams& c = config_.chair;
  dMatrix3 r;
  dRFromAxisAndAngle(r, 0, 0, 1, pose.theta_rad);
  const double cs = std::cos(pose.theta_rad);
  const double sn = std::sin(pose.theta_rad);
  dBodySetPosition(m.chassis, pose.x_m, pose.y_m, c.wheel_radius_m);
  dBodySetRotation(m.chassis, r);
  dBodySetLinearVel(m.chassis, 0, 0, 0);
  dBodySetAngularVel(m.chassis, 0, 0, 0);
  for (std::size_t i = 0; i < 2; ++i) {
    const double side = i == 0 ? 0.5 * c.track_m : -0.5 * c.track_m;  // wheel 0 is left (+y)
    const double wx = pose.x_m - sn * side;
    const double wy = pose.y_m + cs * side;
    dBodySetPosition(m.wheels[i], wx, wy, c.wheel_radius_m);
    dBodySetRotation(m.wheels[i], r);
    dBodySetLinearVel(m.wheels[i], 0, 0, 0);
    dBodySetAngularVel(m.wheels[i], 0, 0, 0);
    // Re-attach so the hinge's reference angle is zero at this pose.
    dJointAttach(m.hinges[i], m.wheels[i], m.chassis);
    dJointSetHingeAnchor(m.hinges[i], wx, wy, c.wheel_radius_m);
    dJointSetHingeAxis(m.hinges[i], -sn, cs, 0);  // chair +y: + rotation rolls forward
    dJointSetFeedback(m.hinges[i], &m.feedback[i]);
    m.wheel_angle_last[i] = 0.0;
    m.wheel_angle_acc[i] = 0.0;
    m.wheel_torque[i] = 0.0;
  }
}

void World::add_person(const PersonScript& person) {
  Impl& m = *impl_;
  PersonBody p;
  p.script = person;
  p.body = dBodyCreate(m.world);
  dBodySetKinematic(p.body);
  p.geom = dCreateCylinder(nullptr, person.radius_m, 1.7);
  dGeomSetBody(p.geom, p.body);
  dGeomSetData(p.geom, make_tag(Tag::kPerson, m.people.size()));
  double acc = 0.0;
  p.cumulative_m.push_back(0.0);
  for (std::size_t i = 1; i < person.path.size(); ++i) {
    acc += std::hypot(person.path[i].x_m - person.path[i - 1].x_m, person.path[i].y_m - person.path[i - 1].y_m);
    p.cumulative_m.push_back(acc);
  }
  m.people.push_back(std::move(p));
  m.person_hit.assign(m.people.size(), 0);
  m.person_point.assign(m.people.size(), Point2{});
  update_people(time_s_);
}

void World::add_obstacle(const StaticObstacle& obstacle) {
  Impl& m = *impl_;
  ObstacleBody o;
  o.spec = obstacle;
  const double lx = obstacle.max.x_m - obstacle.min.x_m;
  const double ly = obstacle.max.y_m - obstacle.min.y_m;
  o.geom = dCreateBox(nullptr, lx, ly, 1.0);
  dGeomSetPosition(o.geom, (obstacle.min.x_m + obstacle.max.x_m) * 0.5,
                   (obstacle.min.y_m + obstacle.max.y_m) * 0.5, 0.5);
  dGeomSetData(o.geom, make_tag(Tag::kObstacle, m.obstacles.size()));
  m.obstacles.push_back(std::move(o));
  m.obstacle_hit.assign(m.obstacles.size(), 0);
  m.obstacle_point.assign(m.obstacles.size(), Point2{});
  update_obstacles();
}

void World::apply_scenario(const Scenario& scenario) {
  set_chair_pose(scenario.start);
  for (const auto& p : scenario.people) add_person(p);
  for (const auto& o : scenario.obstacles) add_obstacle(o);
  door_events_ = scenario.door_events;
  std::stable_sort(door_events_.begin(), door_events_.end(),
                   [](const DoorEvent& a, const DoorEvent& b) { return a.at_s < b.at_s; });
  next_door_event_ = 0;
  apply_door_events();
}

bool World::set_door(const std::string& name, DoorState state) {
  for (auto& d : impl_->doors) {
    if (d.spec.name == name) {
      d.open = state == DoorState::kOpen;
      return true;
    }
  }
  return false;
}

bool World::open_door(const std::string& name) { return set_door(name, DoorState::kOpen); }
bool World::close_door(const std::string& name) { return set_door(name, DoorState::kClosed); }

bool World::door_is_open(const std::string& name) const {
  for (const auto& d : impl_->doors) {
    if (d.spec.name == name) return d.open;
  }
  return false;
}

bool World::obstacle_is_present(const std::string& name) const {
  for (const auto& o : impl_->obstacles) {
    if (o.spec.name == name) return o.present;
  }
  return false;
}

bool World::trigger_door_opener(const std::string& name) {
  for (auto& d : impl_->doors) {
    if (d.spec.name == name) {
      if (!d.spec.opener) return false;
      d.open = true;
      return true;
    }
  }
  return false;
}

void World::set_wheel_velocity(std::size_t wheel, double rad_s) {
  if (wheel >= 2 || !std::isfinite(rad_s)) {
    ++rejected_calls_;
    return;
  }
  dJointSetHingeParam(impl_->hinges[wheel], dParamVel, rad_s);
}

void World::set_wheel_torque_limit(std::size_t wheel, double nm) {
  if (wheel >= 2 || !std::isfinite(nm)) {
    ++rejected_calls_;
    return;
  }
  dJointSetHingeParam(impl_->hinges[wheel], dParamFMax, std::max(nm, 0.0));
}

namespace {
// Where `s` metres along a person's path lies (clamped to its ends) and the
// unit normal to the left of that segment ({0, 0} for a path without length).
struct PathFrame {
  Point2 at{};
  Point2 left{};
};
PathFrame frame_at(const PersonBody& p, double s) {
  const auto& path = p.script.path;
  if (path.size() < 2) return {path.empty() ? Point2{} : path.front(), {}};
  std::size_t k = 1;
  while (k + 1 < p.cumulative_m.size() && p.cumulative_m[k] < s) ++k;
  const double seg = p.cumulative_m[k] - p.cumulative_m[k - 1];
  const double f = seg > 0.0 ? std::clamp((s - p.cumulative_m[k - 1]) / seg, 0.0, 1.0) : 0.0;
  const double dx = path[k].x_m - path[k - 1].x_m;
  const double dy = path[k].y_m - path[k - 1].y_m;
  const double len = std::hypot(dx, dy);
  PathFrame out;
  out.at = {path[k - 1].x_m + f * dx, path[k - 1].y_m + f * dy};
  if (len > 0.0) out.left = {-dy / len, dx / len};
  return out;
}

// The point `o` metres to the left of the path at frame `f` (right: o < 0).
Point2 offset_point(const PathFrame& f, double o) { return {f.at.x_m + o * f.left.x_m, f.at.y_m + o * f.left.y_m}; }
double dist(Point2 a, double bx, double by) { return std::hypot(a.x_m - bx, a.y_m - by); }

// A yielding person who has stood this long for the chair steps aside, as
// far as the walls allow (up to kStepAsideMaxM), at kStepAsideMps; once the
// chair is well clear they drift back onto their path.
constexpr double kStepAsidePatienceS = 2.0;
constexpr double kStepAsideMaxM = 1.0;
// Less room than this beside the path (a narrow corridor: the chair cannot
// pass): the person walks back along their path to where there is this much
// (a doorway, a junction) and steps aside there.
constexpr double kRoomToPassM = 0.7;
// Standing aside ends when the chair is this far away, or after this long.
constexpr double kAsideReleaseM = 8.0;
constexpr double kAsideMaxS = 30.0;
constexpr double kStepAsideMps = 0.5;
constexpr double kWallMarginM = 0.05;
// The chair as a circle for the people: centre 0.25 m ahead of the axle, radius 0.65 m.
constexpr double kChairAheadM = 0.25;
constexpr double kChairRadiusM = 0.65;
// ... and what it reaches with its corners (the rear ones are 0.74 m from
// that centre): sideways and backward steps keep this much more room.
constexpr double kChairReachM = 0.8;
constexpr double kYieldGapM = 0.3;    // a yielding person keeps this from the chair circle
constexpr double kNeverCloserM = 0.15;  // stepping aside never brings them closer than this to the reach
}  // namespace

void World::update_people(double t_s) {
  Impl& m = *impl_;
  const bool have_chair = m.chassis != nullptr;
  double cx = 0.0;
  double cy = 0.0;
  if (have_chair) {
    const dReal* cp = dBodyGetPosition(m.chassis);
    const dReal* cr = dBodyGetRotation(m.chassis);
    cx = cp[0] + kChairAheadM * cr[0];
    cy = cp[1] + kChairAheadM * cr[4];
  }
  for (auto& p : m.people) {
    const double total = p.cumulative_m.back();
    double s = t_s < p.script.start_s ? 0.0 : (t_s - p.script.start_s) * p.script.speed_mps;
    const double dt = p.last_t_s < 0.0 ? 0.0 : std::max(0.0, t_s - p.last_t_s);
    if (p.script.yields) {
      p.last_t_s = t_s;
      const double keep = kChairRadiusM + p.script.radius_m + kYieldGapM;
      // The room beside the path at `at` on one side (+1 left, -1 right).
      auto room = [&](double at, double side) {
        if (distance_.empty()) return 0.0;
        const PathFrame f = frame_at(p, at);
        double free = 0.0;
        for (int k = 1; k <= 10; ++k) {  // 0.1 m steps up to kStepAsideMaxM
          const double o = kStepAsideMaxM * k / 10.0;
          if (distance_.clearance_m(offset_point(f, side * o)) < p.script.radius_m + kWallMarginM) break;
          free = o;
        }
        return free;
      };
      // The side of the path away from the chair at `at`.
      auto away_side = [&](double at) {
        const PathFrame f = frame_at(p, at);
        return (cx - f.at.x_m) * f.left.x_m + (cy - f.at.y_m) * f.left.y_m > 0.0 ? -1.0 : 1.0;
      };
      // A step to `q` that ends within `limit` of the chair circle's centre
      // and nearer it than the person stands now.
      auto nearer_than = [&](Point2 q, double limit) {
        const double d = dist(q, cx, cy);
        return have_chair && d < limit && d < dist(p.position, cx, cy);
      };
      const bool started = t_s >= p.script.start_s;
      double next = p.walked_m;
      if (!have_chair) p.mode = PersonBody::Mode::kWalk;
      switch (p.mode) {
        case PersonBody::Mode::kWalk: {
          // Walk on, but hold while the next step would come within
          // kYieldGapM of the chair circle and closer to it than now.
          next = started ? p.walked_m + dt * p.script.speed_mps : 0.0;
          bool held = false;
          if (next > 0.0 && nearer_than(offset_point(frame_at(p, std::min(next, total)), p.offset_m), keep)) {
            next = p.walked_m;
            held = true;
          }
          p.waited_s = held ? p.waited_s + dt : 0.0;
          const bool asked = p.excused;
          p.excused = false;
          if (((held && p.waited_s >= kStepAsidePatienceS) || asked) && !distance_.empty()) {
            const double side = away_side(next);
            const double free = room(next, side);
            if (std::fabs(p.offset_m) > 1e-9) {
              // Already off the path: further out on this side, never across
              // the path (that would walk through the chair's way).
              p.mode = PersonBody::Mode::kAside;
              p.aside_target_m = side * p.offset_m > 0.0 ? side * std::max(free, std::fabs(p.offset_m)) : p.offset_m;
            } else if (free >= kRoomToPassM) {
              // Asked, they stand against the wall even where the chair may
              // not fit past (it asks because it does not yet; it will see).
              p.mode = PersonBody::Mode::kAside;
              p.aside_target_m = side * free;
            } else {
              p.mode = PersonBody::Mode::kRetreat;  // no room here: back to where there is
            }
            p.waited_s = 0.0;
          }
          break;
        }
        case PersonBody::Mode::kRetreat: {
          next = std::max(0.0, p.walked_m - dt * p.script.speed_mps);
          // A step back that would come nearer the chair (the path bends) waits.
          if (nearer_than(offset_point(frame_at(p, next), p.offset_m), kChairReachM + p.script.radius_m + kYieldGapM)) {
            next = p.walked_m;
          }
          const double side = away_side(next);
          const double free = room(next, side);
          if (free >= kRoomToPassM || next <= 0.0) {
            p.mode = PersonBody::Mode::kAside;
            p.aside_target_m = side * free;
            p.waited_s = 0.0;
          }
          break;
        }
        case PersonBody::Mode::kAside: {
          // Stand aside until the chair has gone by (its centre behind the
          // person along their way), has gone elsewhere, or kAsideMaxS.
          p.waited_s += dt;
          const PathFrame f = frame_at(p, std::min(p.walked_m, total));
          const Point2 along{f.left.y_m, -f.left.x_m};
          const double ahead = (cx - f.at.x_m) * along.x_m + (cy - f.at.y_m) * along.y_m;
          if (ahead < -keep || dist(f.at, cx, cy) > kAsideReleaseM || p.waited_s > kAsideMaxS) {
            p.mode = PersonBody::Mode::kWalk;
            p.waited_s = 0.0;
          }
          break;
        }
      }
      // Across the path: toward the side chosen while aside; back onto the
      // path once the chair is well clear; never into the chair or a wall.
      const PathFrame here = frame_at(p, std::min(next, total));
      double target = p.offset_m;
      if (p.mode == PersonBody::Mode::kAside) {
        target = p.aside_target_m;
      } else if (p.mode == PersonBody::Mode::kWalk && (!have_chair || dist(here.at, cx, cy) > keep + 1.0)) {
        target = 0.0;
      }
      const double step = std::clamp(target - p.offset_m, -kStepAsideMps * dt, kStepAsideMps * dt);
      if (step != 0.0) {
        const Point2 moved = offset_point(here, p.offset_m + step);
        const bool into_chair = nearer_than(moved, kChairReachM + p.script.radius_m + kNeverCloserM);
        const bool into_wall = !distance_.empty() && std::fabs(p.offset_m + step) > std::fabs(p.offset_m) &&
                               distance_.clearance_m(moved) < p.script.radius_m + kWallMarginM;
        if (!into_chair && !into_wall) p.offset_m += step;
      }
      p.walked_m = next;
      s = next;
    }
    bool moving = t_s >= p.script.start_s && total > 0.0;
    if (s >= total) {
      if (p.script.loop && total > 0.0) {
        s = std::fmod(s, total);
      } else {
        s = total;
        moving = false;
      }
    }
    const PathFrame f = frame_at(p, s);
    const Point2 pos = offset_point(f, p.offset_m);
    double vx = 0.0;
    double vy = 0.0;
    if (moving && p.script.path.size() > 1) {
      vx = f.left.y_m * p.script.speed_mps;  // along the path: the left normal turned back right
      vy = -f.left.x_m * p.script.speed_mps;
    }
    if (dt > 0.0 && p.script.yields) {  // what the person really did this step (waited, stepped aside)
      vx = (pos.x_m - p.position.x_m) / dt;
      vy = (pos.y_m - p.position.y_m) / dt;
    }
    p.position = pos;
    dBodySetPosition(p.body, pos.x_m, pos.y_m, 0.85);
    dBodySetLinearVel(p.body, vx, vy, 0);
  }
}

void World::apply_door_events() {
  while (next_door_event_ < door_events_.size() && door_events_[next_door_event_].at_s <= time_s_ + 1e-9) {
    set_door(door_events_[next_door_event_].door, door_events_[next_door_event_].state);
    ++next_door_event_;
  }
}

// An obstacle comes at from_s (once the chair's footprint is off its box:
// nobody puts a cart onto a wheelchair) and goes at until_s. Geoms outside a
// space are only met when collided by hand, so "there" is this flag.
void World::update_obstacles() {
  Impl& m = *impl_;
  if (m.obstacles.empty()) return;
  const auto fp = footprint();
  const Pose2 p = pose();
  for (auto& o : m.obstacles) {
    if (!o.spec.present_at(time_s_)) {
      o.present = false;
    } else if (!o.present) {
      o.present = footprint_box_distance(fp, p, config_.chair, o.spec.min, o.spec.max) > 0.0;
    }
  }
}

void World::step(double dt_s) {
  if (!(dt_s > 0.0) || dt_s > 0.1) {  // a bad step size must not blow the model up
    ++rejected_calls_;
    return;
  }
  ode_init_for_this_thread();
  Impl& m = *impl_;
  const ChairParams& c = config_.chair;
  update_people(time_s_);

  std::fill(m.door_hit.begin(), m.door_hit.end(), 0);
  std::fill(m.person_hit.begin(), m.person_hit.end(), 0);
  std::fill(m.obstacle_hit.begin(), m.obstacle_hit.end(), 0);
  m.static_hit = false;

  constexpr int kMaxContacts = 8;
  dContact contact[kMaxContacts];
  // Friction axes of the floor contacts follow the chair's heading, so the
  // pyramid's rolling and lateral directions match the wheels' at any yaw.
  const dReal* rot = dBodyGetRotation(m.chassis);
  const dReal heading[3] = {rot[0], rot[4], 0.0};
  auto add_contacts = [&](dGeomID a, dGeomID b, double mu, bool record) {
    const int n = dCollide(a, b, kMaxContacts, &contact[0].geom, sizeof(dContact));
    for (int i = 0; i < n; ++i) {
      contact[i].surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
      if (!record) {
        contact[i].surface.mode |= dContactFDir1;
        contact[i].fdir1[0] = heading[0];
        contact[i].fdir1[1] = heading[1];
        contact[i].fdir1[2] = heading[2];
      }
      contact[i].surface.mu = mu;
      contact[i].surface.soft_erp = 0.2;
      contact[i].surface.soft_cfm = 1e-5;
      dJointID j = dJointCreateContact(m.world, m.contacts, &contact[i]);
      dJointAttach(j, dGeomGetBody(contact[i].geom.g1), dGeomGetBody(contact[i].geom.g2));
    }
    if (n > 0 && record) {
      const Point2 p{contact[0].geom.pos[0], contact[0].geom.pos[1]};
      switch (tag_kind(b)) {
        case Tag::kStatic:
          m.static_hit = true;
          m.static_point = p;
          break;
        case Tag::kDoor:
          m.door_hit[tag_index(b)] = 1;
          m.door_point[tag_index(b)] = p;
          break;
        case Tag::kPerson:
          m.person_hit[tag_index(b)] = 1;
          m.person_point[tag_index(b)] = p;
          break;
        case Tag::kObstacle:
          m.obstacle_hit[tag_index(b)] = 1;
          m.obstacle_point[tag_index(b)] = p;
          break;
        default:
          break;
      }
    }
    return n;
  };

  // Floor: wheels grip, casters slide, the body should never touch it.
  for (std::size_t i = 0; i < 2; ++i) {
    add_contacts(m.wheel_geoms[i], m.ground, c.wheel_mu, false);
    add_contacts(m.casters[i], m.ground, c.caster_mu, false);
  }
  add_contacts(m.chassis_box, m.ground, c.body_mu, false);

  // Static boxes near the chassis (spatial hash in the grid frame).
  dReal aabb[6];
  dGeomGetAABB(m.chassis_box, aabb);
  {
    const Point2 corners[4] = {{aabb[0], aabb[2]}, {aabb[1], aabb[2]}, {aabb[0], aabb[3]}, {aabb[1], aabb[3]}};
    double gx0 = 1e18;
    double gy0 = 1e18;
    double gx1 = -1e18;
    double gy1 = -1e18;
    for (const auto& p : corners) {
      const Point2 g = grid_.to_grid_frame(p);
      gx0 = std::min(gx0, g.x_m);
      gx1 = std::max(gx1, g.x_m);
      gy0 = std::min(gy0, g.y_m);
      gy1 = std::max(gy1, g.y_m);
    }
    const int bx0 = std::clamp(static_cast<int>(std::floor(gx0 / Impl::kBucketM)), 0, m.buckets_x - 1);
    const int bx1 = std::clamp(static_cast<int>(std::floor(gx1 / Impl::kBucketM)), 0, m.buckets_x - 1);
    const int by0 = std::clamp(static_cast<int>(std::floor(gy0 / Impl::kBucketM)), 0, m.buckets_y - 1);
    const int by1 = std::clamp(static_cast<int>(std::floor(gy1 / Impl::kBucketM)), 0, m.buckets_y - 1);
    ++m.query;
    if (m.query == 0) {  // wrapped: restart the stamps
      std::fill(m.seen_stamp.begin(), m.seen_stamp.end(), 0);
      m.query = 1;
    }
    for (int by = by0; by <= by1; ++by) {
      for (int bx = bx0; bx <= bx1; ++bx) {
        for (const std::uint32_t i :
             m.buckets[static_cast<std::size_t>(by) * static_cast<std::size_t>(m.buckets_x) + static_cast<std::size_t>(bx)]) {
          if (m.seen_stamp[i] == m.query) continue;
          m.seen_stamp[i] = m.query;
          add_contacts(m.chassis_box, m.statics[i], c.body_mu, true);
        }
      }
    }
  }
  for (auto& d : m.doors) {
    if (!d.open) add_contacts(m.chassis_box, d.geom, c.body_mu, true);
  }
  for (auto& o : m.obstacles) {
    // The chassis' bounding box first: most obstacles are far from the chair.
    constexpr double kNearM = 0.01;
    if (!o.present || aabb[1] + kNearM < o.spec.min.x_m || aabb[0] - kNearM > o.spec.max.x_m ||
        aabb[3] + kNearM < o.spec.min.y_m || aabb[2] - kNearM > o.spec.max.y_m) {
      continue;
    }
    add_contacts(m.chassis_box, o.geom, c.body_mu, true);
  }
  for (auto& p : m.people) add_contacts(m.chassis_box, p.geom, c.body_mu, true);

  // Rolling resistance as a torque between each wheel and the chassis that
  // opposes the wheel's rotation; the velocity servo pays for it, so it shows
  // in the motor torque and power, and a coasting chair slows down. Below
  // 0.05 rad/s it fades linearly so a stopped wheel is not dithered.
  {
    const double total_kg = c.chair_mass_kg + c.occupant_mass_kg;
    const double torque_max = c.rolling_resistance * total_kg * 9.81 * 0.5 * c.wheel_radius_m;
    for (std::size_t i = 0; i < 2; ++i) {
      const double rate = dJointGetHingeAngleRate(m.hinges[i]);
      const double tau = -torque_max * std::clamp(rate / 0.05, -1.0, 1.0);
      dJointAddHingeTorque(m.hinges[i], tau);
    }
  }

  // ODE's QuickStep draws from a process-global random generator to reorder
  // constraints; reseeding each step makes a world independent of any other.
  dRandSetSeed(0);
  if (config_.exact_solver) {
    dWorldStep(m.world, dt_s);
  } else {
    dWorldQuickStep(m.world, dt_s);
  }
  dJointGroupEmpty(m.contacts);
  time_s_ += dt_s;
  ++steps_;

  for (std::size_t i = 0; i < 2; ++i) {
    const double a = dJointGetHingeAngle(m.hinges[i]);
    m.wheel_angle_acc[i] += wrap_pi(a - m.wheel_angle_last[i]);
    m.wheel_angle_last[i] = a;
    dVector3 axis;
    dJointGetHingeAxis(m.hinges[i], axis);
    const dJointFeedback& fb = m.feedback[i];  // body1 is the wheel
    m.wheel_torque[i] = fb.t1[0] * axis[0] + fb.t1[1] * axis[1] + fb.t1[2] * axis[2];
  }

  // Collision events: one per contact onset with each object.
  const Pose2 now = pose();
  bool any = false;
  auto record = [&](bool hit, bool& touching, Point2 at, HitKind kind, const std::string& what) {
    if (hit && !touching) {
      ++collision_count_;
      if (collisions_.size() < kMaxCollisionEvents) collisions_.push_back(Collision{time_s_, at, now, kind, what});
    }
    touching = hit;
    any = any || hit;
  };
  record(m.static_hit, m.touching_static, m.static_point, HitKind::kWall, "wall");
  for (std::size_t i = 0; i < m.doors.size(); ++i) {
    record(m.door_hit[i] != 0, m.doors[i].touching, m.door_point[i], HitKind::kDoor, m.doors[i].spec.name);
  }
  for (std::size_t i = 0; i < m.people.size(); ++i) {
    record(m.person_hit[i] != 0, m.people[i].touching, m.person_point[i], HitKind::kPerson, m.people[i].script.name);
  }
  for (std::size_t i = 0; i < m.obstacles.size(); ++i) {
    record(m.obstacle_hit[i] != 0, m.obstacles[i].touching, m.obstacle_point[i], HitKind::kObstacle,
           m.obstacles[i].spec.name);
  }
  in_contact_ = any;
  if (any) ++contact_steps_;

  apply_door_events();
  update_obstacles();
  if (config_.clearance_every_steps <= 1 ||
      steps_ % static_cast<std::uint64_t>(config_.clearance_every_steps) == 0) {
    update_clearance();
  }
}

Pose2 World::pose() const {
  const dReal* p = dBodyGetPosition(impl_->chassis);
  const dReal* r = dBodyGetRotation(impl_->chassis);
  return Pose2{p[0], p[1], std::atan2(r[4], r[0])};
}

Twist World::twist() const {
  const dReal* v = dBodyGetLinearVel(impl_->chassis);
  const dReal* w = dBodyGetAngularVel(impl_->chassis);
  const double th = pose().theta_rad;
  const double c = std::cos(th);
  const double s = std::sin(th);
  return Twist{c * v[0] + s * v[1], -s * v[0] + c * v[1], w[2]};
}

WheelSensor World::wheel_state(std::size_t wheel) const {
  if (wheel >= 2) return {};
  return WheelSensor{impl_->wheel_angle_acc[wheel], dJointGetHingeAngleRate(impl_->hinges[wheel]),
                     impl_->wheel_torque[wheel]};
}

double World::mechanical_power_w() const {
  double p = 0.0;
  for (std::size_t i = 0; i < 2; ++i) p += impl_->wheel_torque[i] * dJointGetHingeAngleRate(impl_->hinges[i]);
  return p;
}

double World::motor_power_w() const {
  const double eta = config_.chair.motor_efficiency;
  double p = 0.0;
  for (std::size_t i = 0; i < 2; ++i) {
    const double mech = impl_->wheel_torque[i] * dJointGetHingeAngleRate(impl_->hinges[i]);
    p += mech >= 0.0 ? mech / eta : mech * eta;
  }
  return p;
}

double World::chair_tilt_rad() const {
  const dReal* r = dBodyGetRotation(impl_->chassis);
  return std::acos(std::clamp(static_cast<double>(r[10]), -1.0, 1.0));
}

std::size_t World::static_box_count() const { return impl_->rects.size(); }

std::array<Point2, 4> World::footprint() const {
  const Pose2 p = pose();
  const ChairParams& c = config_.chair;
  const double cs = std::cos(p.theta_rad);
  const double sn = std::sin(p.theta_rad);
  auto at = [&](double x, double y) { return Point2{p.x_m + cs * x - sn * y, p.y_m + sn * x + cs * y}; };
  const double hw = 0.5 * c.footprint_width_m;
  return {at(c.footprint_front_m, hw), at(-c.footprint_rear_m, hw), at(-c.footprint_rear_m, -hw),
          at(c.footprint_front_m, -hw)};
}

std::size_t World::excuse_me() {
  Impl& m = *impl_;
  if (m.chassis == nullptr) return 0;
  const dReal* cp = dBodyGetPosition(m.chassis);
  const dReal* cr = dBodyGetRotation(m.chassis);
  const double hx = cr[0];
  const double hy = cr[4];
  std::size_t heard = 0;
  for (auto& p : m.people) {
    if (!p.script.yields) continue;
    const double dx = p.position.x_m - cp[0];
    const double dy = p.position.y_m - cp[1];
    // Within earshot and not behind the chair (the speaker faces forward).
    if (std::hypot(dx, dy) > 3.0 || dx * hx + dy * hy < -0.3) continue;
    p.excused = true;
    ++heard;
  }
  excuses_heard_ += static_cast<std::uint32_t>(heard);
  return heard;
}

std::vector<Point2> World::person_positions() const {
  std::vector<Point2> out;
  for (const auto& p : impl_->people) out.push_back(p.position);
  return out;
}

double World::clearance_m() const {
  const Impl& m = *impl_;
  const ChairParams& c = config_.chair;
  const auto fp = footprint();
  const Pose2 p = pose();
  double best = 1e9;
  // Static part: the distance field sampled along the footprint's outline,
  // at most one cell apart (accurate to about half a cell).
  const double step = grid_.resolution_m();
  for (std::size_t e = 0; e < 4; ++e) {
    const Point2 a = fp[e];
    const Point2 b = fp[(e + 1) % 4];
    const double len = std::hypot(b.x_m - a.x_m, b.y_m - a.y_m);
    const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
    for (int k = 0; k < n; ++k) {
      const double f = static_cast<double>(k) / n;
      best = std::min(best, distance_.clearance_m({a.x_m + f * (b.x_m - a.x_m), a.y_m + f * (b.y_m - a.y_m)}));
    }
  }
  best = std::min(best, people_clearance_m());
  const double hw = 0.5 * c.footprint_width_m;
  for (const auto& d : m.doors) {
    if (d.open) continue;
    const Point2 a = d.spec.segment[0];
    const Point2 b = d.spec.segment[1];
    double dist = std::min(point_rect_distance(a, p, -c.footprint_rear_m, c.footprint_front_m, hw),
                           point_rect_distance(b, p, -c.footprint_rear_m, c.footprint_front_m, hw));
    for (std::size_t e = 0; e < 4; ++e) {
      dist = std::min(dist, point_segment_distance(fp[e], a, b));
      if (segments_intersect(fp[e], fp[(e + 1) % 4], a, b)) dist = 0.0;
    }
    best = std::min(best, std::max(0.0, dist - 0.025));
  }
  for (const auto& o : m.obstacles) {
    if (o.present) best = std::min(best, footprint_box_distance(fp, p, c, o.spec.min, o.spec.max));
  }
  return best;
}

double World::people_clearance_m() const {
  const ChairParams& c = config_.chair;
  const Pose2 p = pose();
  const double hw = 0.5 * c.footprint_width_m;
  double best = 1e9;
  for (const auto& person : impl_->people) {
    best = std::min(best, std::max(0.0, point_rect_distance(person.position, p, -c.footprint_rear_m,
                                                            c.footprint_front_m, hw) -
                                            person.script.radius_m));
  }
  return best;
}

void World::update_clearance() { min_clearance_m_ = std::min(min_clearance_m_, clearance_m()); }

double World::cast_ray_dynamic(Point2 from, double angle_rad, double z_m, double max_range_m) const {
  ode_init_for_this_thread();
  const Impl& m = *impl_;
  const double dx = std::cos(angle_rad);
  const double dy = std::sin(angle_rad);
  double best = max_range_m;
  dContactGeom hit;
  auto try_geom = [&](dGeomID g, Point2 centre, double bound_radius) {
    // Cheap 2-D rejection: skip geoms whose bounding circle the ray misses or
    // that lie beyond the best hit so far.
    const double cx = centre.x_m - from.x_m;
    const double cy = centre.y_m - from.y_m;
    const double along = cx * dx + cy * dy;
    const double across = std::fabs(-cx * dy + cy * dx);
    if (across > bound_radius || along + bound_radius < 0.0 || along - bound_radius > best) return;
    dGeomRaySetLength(m.ray, best);
    dGeomRaySet(m.ray, from.x_m, from.y_m, z_m, dx, dy, 0.0);
    if (dCollide(m.ray, g, 1, &hit, sizeof(dContactGeom)) > 0) best = std::min(best, static_cast<double>(hit.depth));
  };
  for (const auto& d : m.doors) {
    if (d.open) continue;
    const Point2 mid{(d.spec.segment[0].x_m + d.spec.segment[1].x_m) * 0.5,
                     (d.spec.segment[0].y_m + d.spec.segment[1].y_m) * 0.5};
    try_geom(d.geom, mid, d.spec.width_m() * 0.5 + 0.05);
  }
  for (const auto& o : m.obstacles) {
    if (!o.present) continue;
    const Point2 centre{(o.spec.min.x_m + o.spec.max.x_m) * 0.5,
                        (o.spec.min.y_m + o.spec.max.y_m) * 0.5};
    try_geom(
        o.geom, centre,
        0.5 * std::hypot(o.spec.max.x_m - o.spec.min.x_m, o.spec.max.y_m - o.spec.min.y_m) + 0.01);
  }
  for (const auto& p : m.people) try_geom(p.geom, p.position, p.script.radius_m + 0.01);
  return best;
}

}  // namespace marca::sim
