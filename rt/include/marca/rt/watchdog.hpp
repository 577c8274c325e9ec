// Watchdog: what the executive pets at the end of every cycle whose global
// supervision state is OK. Backends (sd_notify, /dev/watchdog) implement it;
// the fakes here serve tests and the demo.
#pragma once

#include <atomic>
#include <cstdint>

namespace marca::rt {

class Watchdog {
 public:
  Watchdog() = default;
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;
  virtual ~Watchdog() = default;

  [[nodiscard]] virtual const char* name() const noexcept = 0;
  // Must not block: the executive calls it on the real-time path.
  virtual void pet() noexcept = 0;
};

// Counts pets; tests assert on when the petting stops.
class FakeWatchdog final : public Watchdog {
 public:
  [[nodiscard]] const char* name() const noexcept override { return "fake"; }
  void pet() noexcept override { ++pets_; }
  [[nodiscard]] std::uint64_t pets() const noexcept { return pets_; }

 private:
  std::uint64_t pets_{0};
};

// The loop's side of every real watchdog: pet() only counts (one relaxed
// atomic store, RT-safe). A feeder thread off the loop (controller::
// WatchdogFeeder) passes a pet on to systemd and /dev/watchdog only when the
// count has advanced since its last look, so they are fed only while the
// executive's supervision is OK and its cycles go on.
class WatchdogGate final : public Watchdog {
 public:
  [[nodiscard]] const char* name() const noexcept override { return "gate"; }
  void pet() noexcept override {
    pets_.store(pets_.load(std::memory_order_relaxed) + 1U, std::memory_order_release);
  }
  [[nodiscard]] std::uint64_t pets() const noexcept { return pets_.load(std::memory_order_acquire); }

 private:
  std::atomic<std::uint64_t> pets_{0};
};

}  // namespace marca::rt
