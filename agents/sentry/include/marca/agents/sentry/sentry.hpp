// Sentry core: the reflex and voluntary actions of the paper's Sentry Agent as a
// plain, loop-free class (PX4 AttitudeControl style). Once per cycle it sees the
// SensorSnapshot, the pose and the (v, omega) the agents want, and returns the
// command that may reach the HAL: stopped (reflex), capped (voluntary) or as is.
// Inhibition of the obstacle-stop reflex is decided only by inhibition_allowed().
// docs/sentry.md holds the geometry and every threshold.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "marca/agents/world/world.hpp"
#include "marca/hal/sensor_snapshot.hpp"

namespace marca::agents::sentry {

inline constexpr std::size_t kMaxDoors = 16;
inline constexpr std::size_t kAlertQueue = 8;
inline constexpr std::size_t kInhibitLog = 16;
// Returns the Sentry remembers after they left the laser's view (ObstacleMemory).
inline constexpr std::size_t kMemoryPoints = 128;

// Chair frame: x forward, y left, origin at the axle midpoint.
struct Footprint {
  double front_m{0.80};       // axle to the front edge (footrests)
  double rear_m{0.30};        // axle to the rear edge; length 1.10 m
  double half_width_m{0.35};  // width 0.70 m
  double laser_x_m{0.45};     // laser origin ahead of the axle, on the centre line
};

struct Segment {
  double x0_m{0.0}, y0_m{0.0}, x1_m{0.0}, y1_m{0.0};  // world frame
};

struct SentryConfig {
  Footprint footprint{};
  double brake_decel_mps2{1.0};    // a_brake a quick stop achieves at worst
  double reaction_s{0.10};         // cycle + drive latency before braking starts
  double stop_margin_m{0.10};      // d_stop's constant term
  double side_margin_m{0.05};      // corridor widened by this on each side
  double contact_margin_m{0.02};   // a return this close to the footprint is a collision
  double min_range_m{0.03};        // shorter returns are sensor noise, ignored
  double horizon_m{3.0};           // obstacles farther along the path are not considered
  std::int64_t laser_stale_ns{250'000'000};
  std::uint32_t stuck_scans{10};   // identical new scans while moving = stuck laser
  double moving_mps{0.05};         // measured speed above which the chair "moves"
  double wheel_radius_m{0.165};
  double track_m{0.56};
  // Voluntary slowdown: cap = v_max below... see speed_cap_for_distance().
  double v_max_mps{1.5};
  double slow_near_m{0.4};         // at or below: creep speed
  double slow_far_m{2.0};          // at or beyond: no cap
  double creep_mps{0.10};
  double door_vicinity_m{1.0};     // axle within this of a door segment: door cap
  double door_cap_mps{0.30};
  std::array<Segment, kMaxDoors> doors{};
  std::size_t door_count{0};
  // The static map at the localised pose, for what the laser cannot see: a
  // turn swings the chair's rear half (behind the laser's field of view)
  // through cells the map knows are walls or door frames. Null: not checked.
  const world::GridView* map{nullptr};
  double rear_swing_horizon_s{0.4};  // the turn checked ahead: reaction plus braking, with margin
  // The rear swing is judged at the localised pose against the map, so its
  // margin covers the localisation's error as well as contact: 0.08 m (a
  // `good` estimate has sigma_xy < 0.10 m; 5 cm errors are normal in the
  // simulated missions, and 0.02 m let a turn out of a doorway hit the jamb).
  double rear_swing_margin_m{0.08};
  // Short-term memory of what the laser saw beside the chair and can no
  // longer see (a person who stopped beside it, now behind the field of
  // view): returns within memory_radius_m of the axle, near the edges of the
  // field of view (|bearing| >= memory_edge_rad from the laser), are kept in
  // the pose's frame when they leave the view, until they are in view again,
  // farther than memory_radius_m, older than memory_s, or inside the
  // footprint (stale: nothing stands inside the chair). A turn or a reverse
  // that would sweep the footprint over one is stopped (reflex).
  bool remember_returns{true};
  double memory_radius_m{1.0};
  double memory_edge_rad{1.40};
  double memory_s{30.0};
  // Inhibition.
  double inhibit_cap_mps{0.15};
  double inhibit_max_s{10.0};
};

// Why the command was stopped (reflex) or capped (voluntary). Bits.
enum Reflex : std::uint32_t {
  kReflexNone = 0,
  kReflexObstacle = 1u << 0,      // obstacle inside the stopping distance
  kReflexCollision = 1u << 1,     // a return at/inside the footprint
  kReflexLaserStale = 1u << 2,    // no new scan for laser_stale_ns, or laser not alive
  kReflexLaserStuck = 1u << 3,    // identical scans while moving
  kReflexDriveFault = 1u << 4,    // fault flags, drive state Fault, drives not trusted
  kReflexBattery = 1u << 5,       // BMS critical alarm
  kReflexPersonStop = 1u << 6,    // the person pressed stop
};
inline constexpr std::size_t kReflexCount = 7;
[[nodiscard]] std::string_view alert_name(Reflex r) noexcept;  // "collision", "laser-stale", ...

enum class Voluntary : std::uint8_t { kNone, kObstacle, kDoor, kInhibited };
[[nodiscard]] std::string_view to_string(Voluntary v) noexcept;

struct Twist {
  double v_mps{0.0};
  double omega_rad_s{0.0};
};
struct Pose {
  double x_m{0.0};
  double y_m{0.0};
  double theta_rad{0.0};
};

// What the obstacle geometry says about one commanded (v, omega).
struct SweepResult {
  double contact_m{1e9};   // axle travel until the footprint meets the nearest return
  double stop_dist_m{0.0}; // d_stop for |v|
  bool collision{false};   // a return at the footprint already
};

struct SentryVerdict {
  Twist command{};               // what may reach the drive
  std::uint32_t reflexes{0};     // Reflex bits active this cycle (after inhibition)
  bool stop{false};
  bool quick_stop{false};        // latch quick stop (faults; not for a plain obstacle stop)
  Voluntary cap_reason{Voluntary::kNone};
  double cap_mps{0.0};           // the speed cap applied (v_max when none)
  SweepResult sweep{};
};

// ---- inhibition: the ad-hoc function of the paper, explicit and pure ----
struct PersonPreferences {
  bool allow_inhibition{true};   // the person may forbid it altogether
  double max_inhibit_s{10.0};    // the person's own ceiling (the config's is absolute)
};
enum class ApproachKind : std::uint8_t { kNone, kDock, kApproach };
struct CurrentAction {
  ApproachKind kind{ApproachKind::kNone};  // what the inhibition serves
  bool target_obstacle_stop{true};         // false: asked to inhibit another reflex
  double requested_s{0.0};
};
struct RobotState {
  bool laser_fresh{false};       // neither stale nor stuck
  bool drives_ok{false};
  bool battery_ok{false};
  bool person_stop{false};
  bool collision{false};
  double speed_mps{0.0};         // measured
};
struct InhibitDecision {
  bool allowed{false};
  std::string_view reason{};     // static text
};
[[nodiscard]] InhibitDecision inhibition_allowed(const PersonPreferences& person,
                                                 const CurrentAction& action,
                                                 const RobotState& robot,
                                                 double config_max_s) noexcept;

enum class InhibitEvent : std::uint8_t { kGranted, kRefused, kExpired, kCancelled, kRevoked };
[[nodiscard]] std::string_view to_string(InhibitEvent e) noexcept;
struct InhibitLogEntry {
  std::int64_t time_ns{0};
  InhibitEvent event{InhibitEvent::kRefused};
  std::string_view reason{};
};
class InhibitLog {
 public:
  void record(const InhibitLogEntry& e) noexcept;
  [[nodiscard]] std::size_t size() const noexcept { return count_; }
  [[nodiscard]] const InhibitLogEntry& at(std::size_t i) const noexcept {
    return entries_[(head_ + i) % kInhibitLog];
  }
  [[nodiscard]] const InhibitLogEntry& latest() const noexcept { return at(count_ - 1U); }
  [[nodiscard]] std::uint32_t overwritten() const noexcept { return overwritten_; }

 private:
  std::array<InhibitLogEntry, kInhibitLog> entries_{};
  std::size_t head_{0};
  std::size_t count_{0};
  std::uint32_t overwritten_{0};
};

struct SentryCounters {
  std::uint64_t cycles{0};
  std::array<std::uint32_t, kReflexCount> reflex_episodes{};  // rising edges per reflex
  std::uint32_t alerts_queued{0};
  std::uint32_t alerts_dropped{0};   // alert queue full (the stop still happened)
  std::uint32_t person_alerts{0};    // stop/horn button presses (HE factor)
  std::uint32_t capped_cycles{0};
  std::uint32_t inhibited_cycles{0};
  std::uint32_t rear_swing_stops{0};  // cycles a turn was stopped for the rear swinging into the map
  std::uint32_t memory_stops{0};      // cycles a motion was stopped for a remembered return
};

// A laser return the Sentry remembers, in the frame of the pose it is given.
struct RememberedReturn {
  double x_m{0.0};
  double y_m{0.0};
  std::int64_t seen_ns{0};
};

// What left the laser's view beside the chair (SentryConfig::remember_returns).
// Fixed capacity; update() runs once per new scan, bounded by the beams and
// kMemoryPoints.
class ObstacleMemory {
 public:
  // A new scan taken at `pose`. Returns kept from the previous scan that are
  // now out of view join the memory; remembered ones that are back in view,
  // too far, too old or inside the footprint leave it.
  void update(const SentryConfig& c, const hal::LaserScan& scan, const Pose& pose,
              std::int64_t now_ns) noexcept;
  void clear() noexcept { count_ = 0; edge_count_ = 0; }
  [[nodiscard]] std::size_t size() const noexcept { return count_; }
  [[nodiscard]] const RememberedReturn& at(std::size_t i) const noexcept { return points_[i]; }
  [[nodiscard]] std::uint32_t overwritten() const noexcept { return overwritten_; }

 private:
  std::array<RememberedReturn, kMemoryPoints> points_{};
  std::size_t count_{0};
  // The previous scan's returns near the edges of the view, in the pose's frame.
  std::array<RememberedReturn, kMemoryPoints> edge_{};
  std::size_t edge_count_{0};
  std::uint32_t overwritten_{0};
};

// Whether a world point (the pose's frame) is in the laser's view from `pose`:
// inside its field of view and range, and not behind the return of its beam.
[[nodiscard]] bool in_laser_view(const SentryConfig& c, const hal::LaserScan& scan, const Pose& pose,
                                 double x_m, double y_m) noexcept;
// A motion of `cmd` from `pose` that is not straight ahead (a turn, or a
// reverse) would sweep the footprint over a remembered return within
// rear_swing_horizon_s.
[[nodiscard]] bool memory_swing_blocked(const SentryConfig& c, const ObstacleMemory& m,
                                        const Pose& pose, const Twist& cmd) noexcept;

// Geometry, free functions so the tests (and the docs) can check them alone.
[[nodiscard]] double stopping_distance_m(const SentryConfig& c, double speed_mps) noexcept;
// Nearest contact along the swept corridor of (v, omega) among the scan's returns.
// A turn of `cmd` from `pose` would sweep the rear half of the footprint
// (x <= 0 of the axle, which the front laser cannot see) into an occupied
// map cell within `rear_swing_horizon_s`. False without a map or when going straight.
[[nodiscard]] bool rear_swing_blocked(const SentryConfig& c, const Pose& pose, const Twist& cmd) noexcept;
[[nodiscard]] SweepResult sweep(const SentryConfig& c, const hal::LaserScan& scan,
                                const Twist& cmd) noexcept;
// Voluntary cap from the nearest contact distance in the direction of travel.
[[nodiscard]] double speed_cap_for_distance(const SentryConfig& c, double distance_m) noexcept;
[[nodiscard]] double distance_to_segment_m(const Segment& s, double x_m, double y_m) noexcept;

class Sentry {
 public:
  explicit Sentry(const SentryConfig& cfg = {}) noexcept : cfg_(cfg) {}
  void configure(const SentryConfig& cfg) noexcept { cfg_ = cfg; }
  [[nodiscard]] const SentryConfig& config() const noexcept { return cfg_; }

  // One cycle, before the command reaches the HAL. `now_ns` on the loop clock.
  [[nodiscard]] SentryVerdict check(const hal::SensorSnapshot& s, const Pose& pose,
                                    const Twist& wanted, std::int64_t now_ns) noexcept;
  // Writes a verdict's stop into an ActuatorCommand the drive task produced: a
  // reflex zeroes both wheels (and latches quick stop for faults); a cap scales
  // both wheels by the same factor (curvature kept). `wanted_v` is the forward
  // speed the command was computed for.
  static void override_command(const SentryVerdict& v, double wanted_v_mps,
                               hal::ActuatorCommand& cmd) noexcept;

  // Inhibition of the obstacle-stop reflex (the agent's request handler calls it).
  [[nodiscard]] InhibitDecision request_inhibition(const PersonPreferences& person,
                                                   const CurrentAction& action,
                                                   std::int64_t now_ns) noexcept;
  void cancel_inhibition(std::int64_t now_ns) noexcept;
  [[nodiscard]] bool inhibited() const noexcept { return inhibit_until_ns_ != 0; }
  [[nodiscard]] const InhibitLog& inhibit_log() const noexcept { return log_; }
  [[nodiscard]] RobotState robot_state() const noexcept { return robot_; }

  // Alerts for the Plan Sequencer, oldest first: a reflex's rising edge, and
  // (`*cleared` true) its falling edge, sent as (alert-cleared <name>).
  [[nodiscard]] bool pop_alert(Reflex& out, bool* cleared = nullptr) noexcept;
  [[nodiscard]] std::size_t pending_alerts() const noexcept { return alert_count_; }

  [[nodiscard]] const SentryCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const ObstacleMemory& memory() const noexcept { return memory_; }
  [[nodiscard]] std::uint32_t person_alerts() const noexcept { return counters_.person_alerts; }

 private:
  // True when the snapshot holds a new scan.
  bool update_laser_health(const hal::SensorSnapshot& s, double measured_v_mps, std::int64_t now_ns) noexcept;
  void push_alert(Reflex r, bool cleared) noexcept;
  void end_inhibition(InhibitEvent why, std::string_view reason, std::int64_t now_ns) noexcept;

  SentryConfig cfg_;
  // Laser health.
  bool have_scan_{false};
  std::uint32_t last_seq_{0};
  std::int64_t last_new_scan_ns_{0};
  std::uint32_t last_hash_{0};
  std::uint32_t identical_{0};
  bool stuck_{false};
  // Person buttons (edge detection).
  std::uint16_t last_buttons_{0};
  // Inhibition.
  std::int64_t inhibit_until_ns_{0};
  RobotState robot_{};
  InhibitLog log_{};
  // Reflexes active in the previous cycle (alerts on rising edges only).
  std::uint32_t prev_reflexes_{0};
  struct AlertEvent {
    Reflex reflex{kReflexNone};
    bool cleared{false};
  };
  std::array<AlertEvent, kAlertQueue> alerts_{};
  std::size_t alert_head_{0};
  std::size_t alert_count_{0};
  SentryCounters counters_{};
  ObstacleMemory memory_{};
};

}  // namespace marca::agents::sentry
