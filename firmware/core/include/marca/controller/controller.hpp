// Controller: the composition the chair runs (marca-fw) and the simulator hosts
// in lockstep: a Hal, the cyclic executive, the CycleIo adapter between them and
// the control tasks, all allocated inside this object (no heap after start()).
//
// The task table, in the order the tasks step each cycle (divider 1 = every cycle):
//
//   #  name        divider  budget   what
//   0  odometry    1        100 us   wheel angles -> pose (World Modeller later)
//   1  agents      1        400 us   HOOK: the MARCA agents' task(s) plug in here;
//                                    today it runs the injected MotionPlanner
//   2  safety      1        100 us   stop causes, latch, reset
//   3  drive       1        100 us   joystick/planner -> limits -> wheel rad/s
//
// Safety runs after the agents and before drive, so no agent output reaches the
// wheels in a cycle in which safety decided to stop. The cycle reads as
//   hal.read -> odometry -> agents -> safety -> drive -> hal.write.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "marca/controller/kinematics.hpp"
#include "marca/controller/safety.hpp"
#include "marca/hal/hal.hpp"
#include "marca/rt/clock.hpp"
#include "marca/rt/cycle_io.hpp"
#include "marca/rt/executive.hpp"
#include "marca/rt/report.hpp"
#include "marca/rt/ring.hpp"
#include "marca/rt/watchdog.hpp"

namespace marca::controller {

struct DriveLimits {
  double max_forward_mps{1.2};
  double max_reverse_mps{0.4};
  double max_yaw_rate_rad_s{1.0};
  double max_accel_mps2{0.6};
  double max_decel_mps2{1.2};
  double max_yaw_accel_rad_s2{2.0};
  double max_wheel_rad_s{10.0};  // below the HAL's drive limit (20 rad/s default)
  double joystick_deadzone{0.05};
  [[nodiscard]] bool valid() const noexcept;
};

struct ControllerConfig {
  std::int64_t period_us{10'000};
  DiffDriveGeometry geometry{};
  DriveLimits limits{};
  SafetyConfig safety{};
  std::uint32_t failed_tolerance_cycles{3};
  // Multiplies every task's execution-time budget (deadline supervision).
  // 1 on the chair. A virtual machine whose kernel runs processes under
  // ptrace (user-mode Linux, the SITL tests) needs more: its timing report
  // still shows the real times against the scaled budgets.
  std::uint32_t budget_scale{1};
  // Null when valid, else what is wrong.
  [[nodiscard]] const char* validate() const noexcept;
};

// The executive's I/O: hal.read() fills the snapshot, hal.write() sends the
// command; a safe-stop request from supervision overrides the command here, at
// the last step before the bus, whatever the tasks computed.
class HalCycleIo final : public rt::CycleIo {
 public:
  explicit HalCycleIo(hal::Hal& hal) noexcept : hal_(hal) {}
  [[nodiscard]] rt::IoStatus read(const rt::CycleInfo& info) noexcept override;
  [[nodiscard]] rt::IoStatus write(const rt::CycleInfo& info) noexcept override;

  hal::SensorSnapshot snapshot{};
  hal::ActuatorCommand command{};
  hal::HalStatus read_status{hal::HalStatus::kError};
  hal::HalStatus write_status{hal::HalStatus::kOk};
  std::uint64_t safe_stop_writes{0};

 private:
  hal::Hal& hal_;
};

// A latched stop or an accepted reset, for a thread off the loop to log
// (Controller::poll_safety_event); the loop never waits for it.
struct SafetyEvent {
  std::int64_t time_ns{0};
  bool latched{true};              // false: a reset was accepted
  std::array<char, 160> reason{};  // the SafetyMonitor's reason at the time
};

struct DriveCounters {
  std::uint64_t planner_cycles{0};  // cycles the planner commanded
  std::uint64_t joystick_cycles{
      0};                           // cycles the joystick commanded (deflected beyond the deadzone)
  std::uint64_t held_cycles{0};     // deadman released: held at zero
  std::uint64_t stopped_cycles{0};  // quick stop commanded
  std::uint64_t reflex_cycles{0};   // the agents' filter (the Sentry) zeroed the command at once
};

class Controller {
 public:
  static constexpr std::size_t kTaskCount = 4;
  static constexpr std::size_t kTaskOdometry = 0;
  static constexpr std::size_t kTaskAgents = 1;  // the agents' hook
  static constexpr std::size_t kTaskSafety = 2;
  static constexpr std::size_t kTaskDrive = 3;
  using Exec = rt::Executive<kTaskCount>;

  // watchdog: nullptr = none (the sd_notify and /dev/watchdog backends come later).
  Controller(hal::Hal& hal, rt::Clock& clock, const ControllerConfig& cfg = {},
             rt::Watchdog* watchdog = nullptr) noexcept;
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  // Brings the HAL up (init -> configure -> activate, skipping what is done) and
  // starts the executive. Off the real-time path.
  hal::LifecycleResult start();
  // One cycle (sleeps on the Clock until its planned start): for lockstep hosts.
  bool run_cycle() noexcept;
  // Real time until stop is set (a signal handler's flag) or max_cycles ran.
  std::uint64_t run(const std::atomic<bool>& stop, std::uint64_t max_cycles = UINT64_MAX) noexcept;
  // Stops the executive and deactivates the HAL (drives quick-stopped and disabled).
  hal::LifecycleResult stop();

  // The agents slot: nullptr removes it. Lockstep hosts call it between cycles;
  // a planner's output still passes safety and the drive limits.
  // The laser checks go with it when it owns them (one owner per check).
  void set_planner(MotionPlanner* planner) noexcept {
    planner_ = planner;
    safety_.set_judge_laser(planner == nullptr || !planner->owns_laser_checks());
  }
  // Thread-safe requests, applied at the next safety step.
  void request_reset() noexcept { reset_flag_.store(true, std::memory_order_release); }
  void request_stop() noexcept { stop_flag_.store(true, std::memory_order_release); }

  [[nodiscard]] rt::TimingReport timing_report() const noexcept { return rt::make_report(exec_); }
  [[nodiscard]] const Exec& executive() const noexcept { return exec_; }
  [[nodiscard]] const hal::SensorSnapshot& snapshot() const noexcept { return io_.snapshot; }
  [[nodiscard]] const hal::ActuatorCommand& command() const noexcept { return io_.command; }
  [[nodiscard]] const HalCycleIo& io() const noexcept { return io_; }
  [[nodiscard]] const SafetyMonitor& safety() const noexcept { return safety_; }
  [[nodiscard]] const Odometry& odometry() const noexcept { return odometry_; }
  [[nodiscard]] const Pose2d& pose() const noexcept { return odometry_.pose(); }
  [[nodiscard]] Twist commanded_twist() const noexcept { return {v_.value(), omega_.value()}; }
  [[nodiscard]] const DriveCounters& drive_counters() const noexcept { return drive_counters_; }
  [[nodiscard]] const ControllerConfig& config() const noexcept { return cfg_; }
  [[nodiscard]] std::string_view reason() const noexcept { return {reason_.data()}; }
  // One consumer thread: the next latch or reset since the last call. A full
  // ring drops the newest and counts it (safety_events_dropped()).
  [[nodiscard]] bool poll_safety_event(SafetyEvent& out) noexcept {
    return safety_events_.try_pop(out);
  }
  [[nodiscard]] std::uint64_t safety_events_dropped() const noexcept {
    return safety_events_dropped_.load(std::memory_order_relaxed);
  }

 private:
  class NoWatchdog final : public rt::Watchdog {
   public:
    [[nodiscard]] const char* name() const noexcept override { return "none"; }
    void pet() noexcept override {}
  };

  void step_odometry(rt::TaskContext& tc) noexcept;
  void step_agents(rt::TaskContext& tc) noexcept;
  void step_safety(rt::TaskContext& tc) noexcept;
  void step_drive(rt::TaskContext& tc) noexcept;
  [[nodiscard]] rt::TaskTable<kTaskCount> make_table() noexcept;
  hal::LifecycleResult fail(const char* stage, std::string_view why) noexcept;

  hal::Hal& hal_;
  rt::Clock& clock_;
  ControllerConfig cfg_;
  bool config_ok_{false};
  NoWatchdog no_watchdog_{};
  HalCycleIo io_;
  Odometry odometry_;
  SafetyMonitor safety_;
  SlewLimiter v_;
  SlewLimiter omega_;
  MotionPlanner* planner_{nullptr};
  bool planner_active_{false};
  Twist planner_twist_{};
  DriveCounters drive_counters_{};
  std::atomic<bool> reset_flag_{false};
  std::atomic<bool> stop_flag_{false};
  std::array<char, 256> reason_{};
  void note_safety_events(std::int64_t now_ns) noexcept;
  std::uint64_t stops_seen_{0};
  std::uint64_t resets_seen_{0};
  rt::Ring<SafetyEvent, 16> safety_events_{};
  std::atomic<std::uint64_t> safety_events_dropped_{0};
  Exec exec_;  // last: its table points at the members above
};

}  // namespace marca::controller
