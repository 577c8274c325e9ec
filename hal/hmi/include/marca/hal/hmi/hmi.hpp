// The human channel on CAN: how the controller's human skill units talk to the
// person through the user-input module (node 5, which also carries the joystick).
// Passive codec, no heap; docs/hmi.md is the wire reference.
//
// Prompt  (controller -> module, RPDO1 of node 5, 0x205, DLC 8)
//   byte 0-1 seq        uint16 prompt sequence number, +1 per new prompt, wraps
//   byte 2   kind       PromptKind (1..7)
//   byte 3-4 param      uint16 place/door index, route choice count, or the seq a cancel refers to
//   byte 5   timeout_s  uint8  seconds the module waits for the person, 0 = no limit
//   byte 6-7 reserved   0
// Reply   (module -> controller, TPDO2 of node 5, 0x285, DLC 4)
//   byte 0-1 prompt_seq uint16 the prompt this answers
//   byte 2   kind       ReplyKind (1..5)
//   byte 3   choice     kPicked: route 0..N-1; otherwise 0
// Command (module -> controller, TPDO3 of node 5, 0x385, DLC 6)
//   byte 0-1 seq        uint16 command sequence number, +1 per command, wraps
//   byte 2   kind       UserCommandKind (1..4)
//   byte 3-4 place      uint16 kGoTo: place index; otherwise 0xFFFF
//   byte 5   reserved   0
#pragma once

#include <cstdint>

#include "marca/hal/can_frame.hpp"
#include "marca/hal/devices/ids.hpp"
#include "marca/hal/devices/reject.hpp"

namespace marca::hal::hmi {

using devices::Reject;
using devices::RejectCounters;

inline constexpr std::uint8_t kNodeModule = devices::kNodeJoystick;
// Node 5's RPDO1 / TPDO2 / TPDO3: the joystick uses TPDO1 (0x185) only.
[[nodiscard]] constexpr std::uint32_t prompt_id(std::uint8_t node = kNodeModule) noexcept {
  return devices::kCobRpdo1Base + node;
}
[[nodiscard]] constexpr std::uint32_t reply_id(std::uint8_t node = kNodeModule) noexcept {
  return devices::kCobTpdo2Base + node;
}
[[nodiscard]] constexpr std::uint32_t command_id(std::uint8_t node = kNodeModule) noexcept {
  return devices::kCobTpdo3Base + node;
}

inline constexpr std::uint8_t kPromptDlc = 8;
inline constexpr std::uint8_t kReplyDlc = 4;
inline constexpr std::uint8_t kCommandDlc = 6;

// Place and door indices refer to the places file both sides load (its
// `places` list order for places, its `doors` list order for doors).
inline constexpr std::uint16_t kMaxPlaceIndex = 4095;
inline constexpr std::uint16_t kNoPlace = 0xFFFF;
inline constexpr std::uint8_t kMinRouteChoices = 2;
inline constexpr std::uint8_t kMaxRouteChoices = 8;

enum class PromptKind : std::uint8_t {
  kGuide = 1,         // drive with the joystick to place `param`
  kOpenDoor = 2,      // open door `param`
  kCallElevator = 3,  // call the elevator at place `param`
  kConfirmRoute = 4,  // confirm the planned route to place `param` (ack = yes, refused = no)
  kPickRoute = 5,     // pick one of `param` routes (2..8)
  kInfo = 6,          // show/say message `param`; ack when seen
  kCancelPrompt = 7,  // withdraw the prompt whose seq is `param`
};
// kInfo messages the Navigational Agent says (the Agenda's are 1..8, agenda_agent.hpp).
inline constexpr std::uint16_t kInfoExcuseMe = 9;  // "excuse me", to whoever stands in the way

enum class ReplyKind : std::uint8_t {
  kAck = 1,      // accepted / seen / yes
  kDone = 2,     // the requested action is finished
  kRefused = 3,  // the person said no
  kUnable = 4,   // cannot do it (tired, door stuck, timed out)
  kPicked = 5,   // route `choice` picked
};
enum class UserCommandKind : std::uint8_t {
  kGoTo = 1,    // "go to <place>"
  kStop = 2,    // stop now, keep the task
  kCancel = 3,  // abandon the task
  kResume = 4,  // continue after a stop
};

[[nodiscard]] const char* to_string(PromptKind k) noexcept;
[[nodiscard]] const char* to_string(ReplyKind k) noexcept;
[[nodiscard]] const char* to_string(UserCommandKind k) noexcept;

struct Prompt {
  std::uint16_t seq{0};
  PromptKind kind{PromptKind::kInfo};
  std::uint16_t param{0};
  std::uint8_t timeout_s{0};
  friend constexpr bool operator==(const Prompt&, const Prompt&) = default;
};
struct Reply {
  std::uint16_t prompt_seq{0};
  ReplyKind kind{ReplyKind::kAck};
  std::uint8_t choice{0};
  friend constexpr bool operator==(const Reply&, const Reply&) = default;
};
struct UserCommand {
  std::uint16_t seq{0};
  UserCommandKind kind{UserCommandKind::kStop};
  std::uint16_t place{kNoPlace};
  friend constexpr bool operator==(const UserCommand&, const UserCommand&) = default;
};

// Field checks (what the decoders apply; encoders refuse the same values).
// kOutOfRange names the field in `what` when non-null.
[[nodiscard]] Reject check(const Prompt& p, const char** what = nullptr) noexcept;
[[nodiscard]] Reject check(const Reply& r, const char** what = nullptr) noexcept;
[[nodiscard]] Reject check(const UserCommand& c, const char** what = nullptr) noexcept;

// Encoders: false (out untouched) when check() refuses the value.
[[nodiscard]] bool encode(const Prompt& p, CanFrame& out, std::uint8_t node = kNodeModule) noexcept;
[[nodiscard]] bool encode(const Reply& r, CanFrame& out, std::uint8_t node = kNodeModule) noexcept;
[[nodiscard]] bool encode(const UserCommand& c, CanFrame& out,
                          std::uint8_t node = kNodeModule) noexcept;

// Stateless parsers (the sniffer can use them): kNone and out filled, or why not.
[[nodiscard]] Reject parse_prompt(const CanFrame& f, std::uint8_t node, Prompt& out) noexcept;
[[nodiscard]] Reject parse_reply(const CanFrame& f, std::uint8_t node, Reply& out) noexcept;
[[nodiscard]] Reject parse_command(const CanFrame& f, std::uint8_t node, UserCommand& out) noexcept;

// What a frame on the channel is, for the stateful decoders' callers.
enum class Message : std::uint8_t { kNone, kPrompt, kReply, kCommand };

// One line of what was wrong with the last rejected frame, e.g.
// "0x385 command: value out of range (kind 9)". Fixed buffer.
struct RejectText {
  char text[96]{};
  [[nodiscard]] const char* c_str() const noexcept { return text; }
};

// Controller side: replies and commands from the module. A command whose seq
// equals the previous command's is a repeated frame (a stuck or replaying
// sender) and is rejected as kStuckCounter so a "go to" never runs twice.
class ModuleDecoder {
 public:
  explicit ModuleDecoder(std::uint8_t node = kNodeModule) noexcept : node_(node) {}

  // kNone: `kind` says which of reply/command was filled. Any other id is
  // kWrongId (counted: the caller should route only 0x285/0x385 here).
  [[nodiscard]] Reject decode(const CanFrame& f, Message& kind, Reply& reply,
                              UserCommand& command) noexcept;

  [[nodiscard]] const RejectCounters& rejects() const noexcept { return rejects_; }
  [[nodiscard]] const RejectText& last_reject() const noexcept { return last_; }
  [[nodiscard]] std::uint32_t replies() const noexcept { return replies_; }
  [[nodiscard]] std::uint32_t commands() const noexcept { return commands_; }
  // Commands the sequence numbers say were sent but never reached us.
  [[nodiscard]] std::uint32_t commands_lost() const noexcept { return lost_; }

 private:
  std::uint8_t node_;
  bool have_seq_{false};
  std::uint16_t last_seq_{0};
  std::uint32_t replies_{0};
  std::uint32_t commands_{0};
  std::uint32_t lost_{0};
  RejectCounters rejects_{};
  RejectText last_{};
};

// Module side: prompts from the controller. A prompt with the same seq as the
// previous one is a repeat and rejected as kStuckCounter.
class PromptDecoder {
 public:
  explicit PromptDecoder(std::uint8_t node = kNodeModule) noexcept : node_(node) {}

  [[nodiscard]] Reject decode(const CanFrame& f, Prompt& out) noexcept;

  [[nodiscard]] const RejectCounters& rejects() const noexcept { return rejects_; }
  [[nodiscard]] const RejectText& last_reject() const noexcept { return last_; }
  [[nodiscard]] std::uint32_t accepted() const noexcept { return accepted_; }

 private:
  std::uint8_t node_;
  bool have_seq_{false};
  std::uint16_t last_seq_{0};
  std::uint32_t accepted_{0};
  RejectCounters rejects_{};
  RejectText last_{};
};

}  // namespace marca::hal::hmi
