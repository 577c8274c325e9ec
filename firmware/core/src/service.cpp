// sd_notify(3) and the feeder thread (see the header).
#include "marca/controller/service.hpp"

#include <systemd/sd-daemon.h>

#include <cstdlib>
#include <utility>

namespace marca::controller {

ServiceNotifier::ServiceNotifier() noexcept {
  const char* sock = std::getenv("NOTIFY_SOCKET");
  enabled_ = sock != nullptr && sock[0] != '\0';
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0) watchdog_usec_ = usec;
}

bool ServiceNotifier::send(const std::string& state) noexcept {
  if (!enabled_) return false;
  const int r = sd_notify(0, state.c_str());
  if (r > 0) {
    sent_.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  failed_.fetch_add(1, std::memory_order_relaxed);
  return false;
}

bool ServiceNotifier::ready(std::string_view status) noexcept {
  return send("READY=1\nSTATUS=" + std::string(status));
}
bool ServiceNotifier::status(std::string_view text) noexcept { return send("STATUS=" + std::string(text)); }
bool ServiceNotifier::extend_timeout(std::uint64_t usec, std::string_view status) noexcept {
  return send("EXTEND_TIMEOUT_USEC=" + std::to_string(usec) + "\nSTATUS=" + std::string(status));
}
bool ServiceNotifier::watchdog() noexcept { return send("WATCHDOG=1"); }
bool ServiceNotifier::stopping(std::string_view status) noexcept {
  return send("STOPPING=1\nSTATUS=" + std::string(status));
}

WatchdogFeeder::WatchdogFeeder(const rt::WatchdogGate& gate, std::chrono::milliseconds period, Feed feed)
    : gate_(gate), period_(period), feed_(std::move(feed)), last_pets_(gate.pets()) {}

WatchdogFeeder::~WatchdogFeeder() { stop(); }

bool WatchdogFeeder::look() noexcept {
  const std::uint64_t now = gate_.pets();
  if (now == last_pets_) {
    withheld_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  last_pets_ = now;
  if (feed_) feed_();
  feeds_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

void WatchdogFeeder::start() {
  if (run_.exchange(true)) return;
  thread_ = std::thread([this] {
    while (run_.load(std::memory_order_acquire)) {
      std::this_thread::sleep_for(period_);
      (void)look();
    }
  });
}

void WatchdogFeeder::stop() {
  run_.store(false, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
}

}  // namespace marca::controller
