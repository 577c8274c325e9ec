// SensorSnapshot and ActuatorCommand: the two structures that cross the HAL
// boundary once per control cycle (read -> agents -> write). Plain data, fixed
// size, units in every name. Sentinels are written down next to each field.
#pragma once

#include <array>
#include <cstdint>

#include "marca/hal/hmi/hmi.hpp"

namespace marca::hal {

// CiA 402 power states as the HAL reports them (decoded from the statusword).
enum class DriveState : std::uint8_t {
  kUnknown = 0,  // no statusword received yet
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
};

enum class Device : std::uint8_t { kLeftDrive = 0, kRightDrive, kLaser, kBms, kJoystick, kCount };
inline constexpr std::size_t kDeviceCount = static_cast<std::size_t>(Device::kCount);
inline constexpr std::size_t kWheelCount = 2;  // index 0 left, 1 right

struct WheelState {
  float velocity_rad_s{0.0f};    // wheel angular velocity, + drives the chair forward
  double position_rad{0.0};      // accumulated wheel angle since boot
  DriveState state{DriveState::kUnknown};
  std::uint16_t statusword{0};
  std::uint16_t last_emcy_code{0};  // 0 = none since the last fault reset
  std::uint32_t fault_flags{0};     // DriveFault bits
};

enum DriveFault : std::uint32_t {
  kDriveFaultState = 1u << 0,      // drive reports Fault / Fault reaction active
  kDriveFaultEmcy = 1u << 1,       // an EMCY was received and not yet reset
  kDriveFaultHeartbeat = 1u << 2,  // heartbeat lost or never booted
  kDriveFaultStalePdo = 1u << 3,   // TPDOs stopped arriving
  kDriveFaultConfig = 1u << 4,     // SDO configuration failed
  kDriveFaultEnable = 1u << 5,     // enable sequence timed out
};

struct LaserScan {
  // 270 degrees at 0.5 degree resolution, plus the end beam.
  static constexpr std::size_t kMaxBeams = 541;
  std::uint32_t seq{0};          // scan sequence number from the device
  std::int64_t stamp_ns{0};      // acquisition time (device clock mapped to ours); 0 = no scan yet
  float angle_min_rad{0.0f};     // angle of beam 0 in the chair frame (x forward, CCW +)
  float angle_increment_rad{0.0f};
  float range_max_m{0.0f};
  std::uint16_t beam_count{0};
  std::array<float, kMaxBeams> ranges_m{};  // range_max_m or more means "no return"
};

enum BatteryAlarm : std::uint32_t {
  kBatteryAlarmLowSoc = 1u << 0,
  kBatteryAlarmCriticalSoc = 1u << 1,
  kBatteryAlarmOverTemperature = 1u << 2,
  kBatteryAlarmOverCurrent = 1u << 3,
  kBatteryAlarmUnderVoltage = 1u << 4,
  kBatteryAlarmCellFault = 1u << 5,
};

struct BatteryStatus {
  float voltage_v{0.0f};
  float current_a{0.0f};          // + discharging
  float state_of_charge_pct{0.0f};  // 0..100
  float temperature_c{0.0f};
  std::uint32_t alarms{0};        // BatteryAlarm bits
};

struct JoystickState {
  float x{0.0f};  // -1 (full right) .. +1 (full left): turn
  float y{0.0f};  // -1 (full back) .. +1 (full forward): drive
  std::uint16_t buttons{0};  // JoystickButton bits
  bool deadman{false};       // true while the person holds the enable switch
};

enum JoystickButton : std::uint16_t {
  kButtonStop = 1u << 0,
  kButtonConfirm = 1u << 1,
  kButtonCancel = 1u << 2,
  kButtonHorn = 1u << 3,
  kButtonMode = 1u << 4,
};

// The human channel (hal/hmi, node 5's 0x285 replies and 0x385 commands) as
// decoded this cycle. Bounded: what does not fit stays in the HAL's queue for
// the next cycle (counted in `deferred`), it is never dropped silently.
inline constexpr std::size_t kHumanPerCycle = 4;
struct HumanInbox {
  std::array<hmi::Reply, kHumanPerCycle> replies{};
  std::uint8_t reply_count{0};
  std::array<hmi::UserCommand, kHumanPerCycle> commands{};
  std::uint8_t command_count{0};
  std::uint32_t deferred{0};  // messages left for a later cycle (running total)
  std::uint32_t rejected{0};  // malformed / repeated frames refused by the decoder (running total)
  // Accepted messages the HAL lost (its queue full behind a babbling module, or
  // left over from before activate()): running total. Nonzero means a reply or
  // command may be missing; the HAL's last_reject() says which.
  std::uint32_t dropped{0};
};

// Prompts for the person this cycle (encoded onto 0x205 by the HAL). The
// agents number them; the HAL sends them in order, safety frames first.
struct HumanOutbox {
  std::array<hmi::Prompt, kHumanPerCycle> prompts{};
  std::uint8_t prompt_count{0};
  [[nodiscard]] bool push(const hmi::Prompt& p) noexcept {
    if (prompt_count >= prompts.size()) return false;
    prompts[prompt_count++] = p;
    return true;
  }
};

struct SensorSnapshot {
  std::int64_t stamp_ns{0};  // time of this read(), on the loop's clock
  std::array<WheelState, kWheelCount> wheels{};
  LaserScan laser{};
  BatteryStatus battery{};
  JoystickState joystick{};
  std::array<bool, kDeviceCount> alive{};  // device heartbeat/data seen within its timeout
  bool bus_ok{false};                      // transport error-active or warning (not passive/off)
  bool drives_trusted{false};              // the HAL still trusts its view of both drives
  HumanInbox human{};                      // the person's replies and commands this cycle
};

struct WheelCommand {
  float velocity_rad_s{0.0f};
};

struct ActuatorCommand {
  std::array<WheelCommand, kWheelCount> wheels{};
  bool enable{false};      // drives in Operation enabled (false: disable sequence)
  bool quick_stop{false};  // latch quick stop on both drives (wins over enable)
  HumanOutbox human{};     // prompts for the person (sent even while stopped)
};

}  // namespace marca::hal
