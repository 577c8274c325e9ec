// Controller: the task bodies, the CycleIo adapter and the start/stop sequence.
#include "marca/controller/controller.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace marca::controller {

namespace {
constexpr std::size_t idx(hal::Device d) {
  return static_cast<std::size_t>(d);
}
bool positive(double v) {
  return std::isfinite(v) && v > 0.0;
}
}  // namespace

bool DriveLimits::valid() const noexcept {
  return positive(max_forward_mps) && positive(max_reverse_mps) && positive(max_yaw_rate_rad_s) &&
         positive(max_accel_mps2) && positive(max_decel_mps2) && positive(max_yaw_accel_rad_s2) &&
         positive(max_wheel_rad_s) && std::isfinite(joystick_deadzone) &&
         joystick_deadzone >= 0.0 && joystick_deadzone < 0.5;
}

const char* ControllerConfig::validate() const noexcept {
  if (period_us < 100 || period_us > 100'000) return "period_us must be 100..100000";
  if (!geometry.valid()) return "geometry: wheel_radius_m must be 0.01..1 and track_m 0.1..2";
  if (!limits.valid())
    return "limits: speeds, accelerations and max_wheel_rad_s must be > 0, deadzone 0..0.5";
  if (safety.laser_stale_ms == 0 || safety.joystick_stale_ms == 0)
    return "safety: stale limits must be > 0";
  if (failed_tolerance_cycles == 0) return "failed_tolerance_cycles must be > 0";
  if (budget_scale == 0 || budget_scale > 100) return "budget_scale must be 1..100";
  return nullptr;
}

// ---------------------------------------------------------------------------

rt::IoStatus HalCycleIo::read(const rt::CycleInfo& info) noexcept {
  read_status = hal_.read(info.now_ns, snapshot);
  return read_status == hal::HalStatus::kError ? rt::IoStatus::kError : rt::IoStatus::kOk;
}

rt::IoStatus HalCycleIo::write(const rt::CycleInfo& info) noexcept {
  if (info.safe_stop_requested) {
    const hal::HumanOutbox prompts = command.human;  // the person is told why the chair stopped
    command = hal::ActuatorCommand{};
    command.quick_stop = true;
    command.human = prompts;
    ++safe_stop_writes;
  }
  write_status = hal_.write(info.now_ns, command);
  return write_status == hal::HalStatus::kError ? rt::IoStatus::kError : rt::IoStatus::kOk;
}

// ---------------------------------------------------------------------------

Controller::Controller(hal::Hal& hal, rt::Clock& clock, const ControllerConfig& cfg,
                       rt::Watchdog* watchdog) noexcept
    : hal_(hal),
      clock_(clock),
      cfg_(cfg),
      io_(hal),
      // A wheel cannot turn more than a few times its top speed in one period:
      // anything beyond is a reset encoder, not motion.
      odometry_(cfg.geometry, std::max(0.5, 4.0 * cfg.limits.max_wheel_rad_s *
                                                static_cast<double>(cfg.period_us) * 1e-6)),
      safety_(cfg.safety),
      v_(cfg.limits.max_accel_mps2, cfg.limits.max_decel_mps2),
      omega_(cfg.limits.max_yaw_accel_rad_s2, cfg.limits.max_yaw_accel_rad_s2),
      exec_(make_table(), clock, io_, watchdog != nullptr ? *watchdog : no_watchdog_) {
  const char* bad = cfg_.validate();
  config_ok_ = bad == nullptr;
  std::snprintf(reason_.data(), reason_.size(), "%s", bad == nullptr ? "not started" : bad);
}

rt::TaskTable<Controller::kTaskCount> Controller::make_table() noexcept {
  const std::uint32_t k = cfg_.budget_scale == 0 ? 1 : cfg_.budget_scale;
  return {{
      rt::make_task<&Controller::step_odometry>("odometry", 1, 100 * k, *this),
      rt::make_task<&Controller::step_agents>("agents", 1, 400 * k, *this),
      rt::make_task<&Controller::step_safety>("safety", 1, 100 * k, *this),
      rt::make_task<&Controller::step_drive>("drive", 1, 100 * k, *this),
  }};
}

hal::LifecycleResult Controller::fail(const char* stage, std::string_view why) noexcept {
  std::snprintf(reason_.data(), reason_.size(), "%s: %.*s", stage, static_cast<int>(why.size()),
                why.data());
  return {false, reason()};
}

hal::LifecycleResult Controller::start() {
  if (!config_ok_) return {false, reason()};
  if (hal_.state() == hal::LifecycleState::kUnconfigured) {
    const hal::LifecycleResult i = hal_.init();
    if (!i.ok) return fail("HAL init", i.reason);
    const hal::LifecycleResult c = hal_.configure();
    if (!c.ok) return fail("HAL configure", c.reason);
  }
  if (hal_.state() == hal::LifecycleState::kInactive) {
    const hal::LifecycleResult a = hal_.activate();
    if (!a.ok) return fail("HAL activate", a.reason);
  }
  if (hal_.state() != hal::LifecycleState::kActive) return fail("HAL", "not active after bring-up");
  rt::ExecutiveConfig ec{};
  ec.period_ns = cfg_.period_us * 1000;
  ec.failed_tolerance_cycles = cfg_.failed_tolerance_cycles;
  const rt::ConfigResult cr = exec_.configure(ec);
  if (!cr.ok()) return fail("executive", rt::to_string(cr.error));
  io_.command = hal::ActuatorCommand{};
  v_.reset();
  omega_.reset();
  odometry_.reset();
  safety_.start(clock_.now_ns());
  stops_seen_ = safety_.counters().stops;
  resets_seen_ = safety_.counters().resets;
  if (!exec_.start()) return fail("executive", "start refused");
  std::snprintf(reason_.data(), reason_.size(), "running at %lld us",
                static_cast<long long>(cfg_.period_us));
  return {true, reason()};
}

bool Controller::run_cycle() noexcept {
  return exec_.run_one_cycle();
}

std::uint64_t Controller::run(const std::atomic<bool>& stop, std::uint64_t max_cycles) noexcept {
  return exec_.run_until(stop, max_cycles);
}

hal::LifecycleResult Controller::stop() {
  exec_.stop();
  const hal::LifecycleResult r = hal_.deactivate();
  std::snprintf(reason_.data(), reason_.size(), "stopped: %.*s", static_cast<int>(r.reason.size()),
                r.reason.data());
  return {r.ok, reason()};
}

// ---------------------------------------------------------------------------
// Tasks

void Controller::step_odometry(rt::TaskContext& tc) noexcept {
  odometry_.update(io_.snapshot);
  tc.alive();
}

void Controller::step_agents(rt::TaskContext& tc) noexcept {
  // The MARCA agents replace this body (see the table in controller.hpp).
  planner_active_ = false;
  if (planner_ != nullptr) {
    Twist t{};
    if (planner_->plan(odometry_.pose(), io_.snapshot, tc.now_ns(), t) && std::isfinite(t.v_mps) &&
        std::isfinite(t.omega_rad_s)) {
      planner_twist_ = t;
      planner_active_ = true;
    }
  }
  tc.alive();
}

void Controller::step_safety(rt::TaskContext& tc) noexcept {
  if (reset_flag_.exchange(false, std::memory_order_acq_rel)) safety_.request_reset();
  if (stop_flag_.exchange(false, std::memory_order_acq_rel)) safety_.request_stop();
  SafetyInputs in{};
  in.snapshot = &io_.snapshot;
  in.read_status = io_.read_status;
  in.supervision_expired = exec_.safe_stop_requested();
  in.now_ns = tc.now_ns();
  safety_.step(in);
  note_safety_events(tc.now_ns());
  tc.alive();
}

void Controller::note_safety_events(std::int64_t now_ns) noexcept {
  const SafetyCounters& k = safety_.counters();
  if (k.stops == stops_seen_ && k.resets == resets_seen_) return;
  SafetyEvent e{};
  e.time_ns = now_ns;
  e.latched = k.stops != stops_seen_;
  const std::string_view r = safety_.reason();
  const std::size_t n = std::min(r.size(), e.reason.size() - 1);
  for (std::size_t i = 0; i < n; ++i) e.reason[i] = r[i];
  stops_seen_ = k.stops;
  resets_seen_ = k.resets;
  if (!safety_events_.try_push(e)) safety_events_dropped_.fetch_add(1, std::memory_order_relaxed);
}

void Controller::step_drive(rt::TaskContext& tc) noexcept {
  hal::ActuatorCommand cmd{};
  const double dt = static_cast<double>(cfg_.period_us) * 1e-6;
  const DriveLimits& lim = cfg_.limits;
  if (safety_.stopped()) {
    cmd.quick_stop = true;
    v_.reset();
    omega_.reset();
    ++drive_counters_.stopped_cycles;
    if (planner_ != nullptr) (void)planner_->filter(Twist{}, io_.snapshot, tc.now_ns(), true);
  } else {
    // Enable whenever not stopped: the HAL turns the rising edge into its enable
    // sequence and refuses it while it does not trust the drives.
    cmd.enable = true;
    Twist target{};
    const hal::JoystickState& js = io_.snapshot.joystick;
    const bool js_alive = io_.snapshot.alive[idx(hal::Device::kJoystick)];
    const bool deflected =
        js_alive && (std::fabs(static_cast<double>(js.x)) > lim.joystick_deadzone ||
                     std::fabs(static_cast<double>(js.y)) > lim.joystick_deadzone);
    if (deflected) {
      // The person wins over the planner.
      const double y = std::clamp(static_cast<double>(js.y), -1.0, 1.0);
      const double x = std::clamp(static_cast<double>(js.x), -1.0, 1.0);
      target.v_mps = y >= 0.0 ? y * lim.max_forward_mps : y * lim.max_reverse_mps;
      target.omega_rad_s = x * lim.max_yaw_rate_rad_s;
      ++drive_counters_.joystick_cycles;
    } else if (planner_active_) {
      target = planner_twist_;
      ++drive_counters_.planner_cycles;
    }
    target.v_mps = std::clamp(target.v_mps, -lim.max_reverse_mps, lim.max_forward_mps);
    target.omega_rad_s =
        std::clamp(target.omega_rad_s, -lim.max_yaw_rate_rad_s, lim.max_yaw_rate_rad_s);
    if (safety_.hold() || !io_.snapshot.drives_trusted) {
      target = Twist{};
      if (safety_.hold()) ++drive_counters_.held_cycles;
    }
    // The last word before the limits: the Sentry (reflexes, voluntary caps)
    // sees the joystick's command as well as the plan's.
    bool reflex = false;
    if (planner_ != nullptr) {
      const FilterVerdict f = planner_->filter(target, io_.snapshot, tc.now_ns(), false);
      if (std::isfinite(f.twist.v_mps) && std::isfinite(f.twist.omega_rad_s)) {
        // A filter may only slow down or stop, never speed up or turn harder.
        if (std::fabs(f.twist.v_mps) <= std::fabs(target.v_mps) + 1e-9 &&
            std::fabs(f.twist.omega_rad_s) <= std::fabs(target.omega_rad_s) + 1e-9) {
          target = f.twist;
        }
      } else {
        target = Twist{};
      }
      reflex = f.reflex_stop;
      if (f.quick_stop) {
        // A fault the filter owns: latched like the monitor's own, in this cycle.
        safety_.latch_now(kStopSentry, f.reason);
        note_safety_events(tc.now_ns());
        cmd.enable = false;
        cmd.quick_stop = true;
        reflex = true;
      }
    }
    if (reflex) {
      target = Twist{};
      v_.reset();
      omega_.reset();
      ++drive_counters_.reflex_cycles;
    }
    const Twist t{v_.step(target.v_mps, dt), omega_.step(target.omega_rad_s, dt)};
    const WheelSpeeds w = limit_wheels(to_wheels(cfg_.geometry, t), lim.max_wheel_rad_s);
    cmd.wheels[0].velocity_rad_s = static_cast<float>(w.left_rad_s);
    cmd.wheels[1].velocity_rad_s = static_cast<float>(w.right_rad_s);
  }
  if (planner_ != nullptr) planner_->emit(cmd);
  io_.command = cmd;
  tc.alive();
}

}  // namespace marca::controller
