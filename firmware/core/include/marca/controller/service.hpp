// marca-fw as a systemd service (docs/deploy.md, firmware/deploy/marca-fw.service):
//
//  * ServiceNotifier: sd_notify(3) through libsystemd: READY=1 once the bus is
//    up and the drives have confirmed, STATUS= lines with the mode and the last
//    safety reason, EXTEND_TIMEOUT_USEC while the bring-up runs, WATCHDOG=1 from
//    the feeder. Without $NOTIFY_SOCKET (not started by systemd) every call is
//    a no-op that says so (enabled() false).
//  * WatchdogFeeder: a thread off the loop that looks at the loop's
//    rt::WatchdogGate every `period` and feeds the sinks (systemd's WATCHDOG=1,
//    and later /dev/watchdog) only when the gate's pet count has advanced: the
//    executive pets the gate only at the end of a cycle whose supervision is
//    OK, so a frozen loop, a hung process or EXPIRED supervision stops the
//    feeding and systemd restarts marca-fw after WatchdogSec.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <thread>

#include "marca/rt/watchdog.hpp"

namespace marca::controller {

class ServiceNotifier {
 public:
  ServiceNotifier() noexcept;
  // True when systemd asked for notifications ($NOTIFY_SOCKET set).
  [[nodiscard]] bool enabled() const noexcept { return enabled_; }
  // The watchdog interval systemd asked for (WatchdogSec=), 0 when none.
  [[nodiscard]] std::uint64_t watchdog_usec() const noexcept { return watchdog_usec_; }
  bool ready(std::string_view status) noexcept;
  bool status(std::string_view text) noexcept;
  bool extend_timeout(std::uint64_t usec, std::string_view status) noexcept;
  bool watchdog() noexcept;
  bool stopping(std::string_view status) noexcept;
  [[nodiscard]] std::uint64_t sent() const noexcept { return sent_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t failed() const noexcept { return failed_.load(std::memory_order_relaxed); }

 private:
  bool send(const std::string& state) noexcept;
  bool enabled_{false};
  std::uint64_t watchdog_usec_{0};
  std::atomic<std::uint64_t> sent_{0};
  std::atomic<std::uint64_t> failed_{0};
};

class WatchdogFeeder {
 public:
  using Feed = std::function<void()>;
  // `feed` runs on the feeder's thread each period the gate advanced.
  WatchdogFeeder(const rt::WatchdogGate& gate, std::chrono::milliseconds period, Feed feed);
  ~WatchdogFeeder();
  WatchdogFeeder(const WatchdogFeeder&) = delete;
  WatchdogFeeder& operator=(const WatchdogFeeder&) = delete;
  void start();
  void stop();
  // One look (what the thread does each period); for tests and the bring-up loop.
  bool look() noexcept;
  [[nodiscard]] std::uint64_t feeds() const noexcept { return feeds_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t withheld() const noexcept { return withheld_.load(std::memory_order_relaxed); }

 private:
  const rt::WatchdogGate& gate_;
  std::chrono::milliseconds period_;
  Feed feed_;
  std::uint64_t last_pets_{0};
  std::atomic<bool> run_{false};
  std::atomic<std::uint64_t> feeds_{0};
  std::atomic<std::uint64_t> withheld_{0};
  std::thread thread_;
};

}  // namespace marca::controller
