// SafetyMonitor: decides, once per cycle, whether the chair may move. Fault
// causes latch a quick stop until an explicit reset is accepted (every cause
// gone, joystick centred); releasing the deadman is the person's normal stop
// and only holds the chair (zero speed, drives stay enabled), without a latch.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "marca/hal/hal.hpp"
#include "marca/hal/sensor_snapshot.hpp"

namespace marca::controller {

enum StopCause : std::uint32_t {
  kStopDrivesUntrusted = 1u << 0,  // HAL lost trust in a drive (heartbeat, stale PDO, fault, bus-off)
  kStopLaserStale = 1u << 1,       // no laser scan within laser_stale_ms
  kStopBmsCritical = 1u << 2,      // a critical battery alarm
  kStopJoystickDead = 1u << 3,     // no joystick data within joystick_stale_ms
  kStopSupervision = 1u << 4,      // executive supervision EXPIRED (safe-stop latched)
  kStopHalError = 1u << 5,         // the HAL says its snapshot cannot be trusted
  kStopButton = 1u << 6,           // the joystick's stop button
  kStopExternal = 1u << 7,         // request_stop() (operator, host, simulator)
  kStopLaserStuck = 1u << 8,       // new scans keep identical ranges while the chair moves
  kStopSentry = 1u << 9,           // the agents' filter latched a fault it owns (laser stale/stuck)
};
inline constexpr std::size_t kStopCauseCount = 10;
[[nodiscard]] const char* stop_cause_name(std::uint32_t single_cause) noexcept;

// Every alarm but "low SoC" stops the chair.
inline constexpr std::uint32_t kDefaultBmsCriticalMask =
    hal::kBatteryAlarmCriticalSoc | hal::kBatteryAlarmOverTemperature |
    hal::kBatteryAlarmOverCurrent | hal::kBatteryAlarmUnderVoltage | hal::kBatteryAlarmCellFault;

struct SafetyConfig {
  std::uint32_t laser_stale_ms{300};
  std::uint32_t joystick_stale_ms{300};
  // A frozen measurement buffer still sends valid scans (new seq, good CRC) with the
  // same ranges. Real scans of a moving chair always differ in some beam, so this
  // many consecutive identical scans while a wheel turns is a stuck laser.
  std::uint32_t laser_stuck_scans{10};
  float laser_stuck_min_wheel_rad_s{0.2f};  // "moving": either wheel faster than this
  std::uint32_t bms_critical_mask{kDefaultBmsCriticalMask};
  bool require_laser{true};
  bool require_joystick{true};
  bool require_deadman{true};
  float reset_centre_tolerance{0.1f};  // joystick must be this close to centre for a reset
};

struct SafetyInputs {
  const hal::SensorSnapshot* snapshot{nullptr};
  hal::HalStatus read_status{hal::HalStatus::kOk};
  bool supervision_expired{false};
  std::int64_t now_ns{0};
};

struct SafetyCounters {
  std::uint64_t stops{0};            // transitions into a latched stop
  std::uint64_t resets{0};           // accepted resets
  std::uint64_t resets_refused{0};   // resets asked while a cause was present
  std::array<std::uint64_t, kStopCauseCount> by_cause{};  // latches per cause
};

class SafetyMonitor {
 public:
  explicit SafetyMonitor(const SafetyConfig& cfg = {}) noexcept : cfg_(cfg) {}

  // Start of operation: staleness is measured from here until the first data.
  void start(std::int64_t now_ns) noexcept;
  void step(const SafetyInputs& in) noexcept;

  // Applied at the next step(); refused (counted, reason kept) while a cause is present.
  void request_reset() noexcept { reset_requested_ = true; }
  // Latches `cause` now, with `why` as the reason when it is the first cause
  // (the drive task calls it for the filter's quick stop).
  void latch_now(std::uint32_t cause, const char* why) noexcept;
  // Whether this monitor judges the laser (staleness, stuck scans). Off when
  // the agents' filter owns those checks (controller::MotionPlanner).
  void set_judge_laser(bool on) noexcept { judge_laser_ = on; }
  [[nodiscard]] bool judges_laser() const noexcept { return judge_laser_; }
  void request_stop() noexcept { stop_requested_ = true; }

  [[nodiscard]] bool stopped() const noexcept { return latched_ != 0; }
  // Deadman released (not latched): speed to zero, drives stay enabled.
  [[nodiscard]] bool hold() const noexcept { return hold_; }
  [[nodiscard]] std::uint32_t latched() const noexcept { return latched_; }
  [[nodiscard]] std::uint32_t active() const noexcept { return active_; }
  [[nodiscard]] std::string_view reason() const noexcept { return {reason_.data()}; }
  [[nodiscard]] const SafetyCounters& counters() const noexcept { return counters_; }

 private:
  void describe(std::uint32_t cause, std::int64_t now_ns) noexcept;

  SafetyConfig cfg_;
  bool judge_laser_{true};
  std::int64_t start_ns_{0};
  std::int64_t last_joystick_ns_{0};
  std::uint32_t latched_{0};
  std::uint32_t active_{0};
  bool hold_{true};
  bool reset_requested_{false};
  bool stop_requested_{false};
  bool last_confirm_{false};
  // Steps after a reset in which "drives not trusted" is not judged: the HAL
  // re-establishes trust on the enable edge of the reset cycle and reports it in
  // the next read. Motion stays gated by the HAL's own trust meanwhile.
  static constexpr std::uint32_t kTrustGraceSteps = 3;
  std::uint32_t trust_grace_steps_{0};
  // Laser-stuck detection: the last scan seen and a signature of its ranges.
  void watch_laser(const hal::SensorSnapshot& s) noexcept;
  std::uint32_t last_scan_seq_{0};
  std::uint64_t last_scan_signature_{0};
  bool have_scan_{false};
  std::uint32_t identical_scans_{0};
  const hal::SensorSnapshot* last_{nullptr};
  std::array<char, 160> reason_{};
  SafetyCounters counters_{};
};

}  // namespace marca::controller
