// BusRecorder: the ring, the writer thread and the event printer.
#include "marca/controller/bus_recorder.hpp"

#include <time.h>

#include <chrono>
#include <cstdio>

#include "marca/controller/controller.hpp"

namespace marca::controller {

namespace {
std::int64_t realtime_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
}  // namespace

BusRecorder::~BusRecorder() {
  stop();
}

bool BusRecorder::open(const std::string& candump_path, const std::string& pcap_path,
                       const std::string& interface, std::string& error) {
  interface_ = interface;
  if (!candump_path.empty()) {
    candump_file_.open(candump_path, std::ios::binary | std::ios::trunc);
    if (!candump_file_) {
      error = candump_path + ": cannot create the candump log";
      return false;
    }
    candump_ = std::make_unique<hal::can::CandumpWriter>(candump_file_, interface);
  }
  if (!pcap_path.empty()) {
    pcap_file_.open(pcap_path, std::ios::binary | std::ios::trunc);
    if (!pcap_file_) {
      error = pcap_path + ": cannot create the pcap file";
      return false;
    }
    pcap_ = std::make_unique<hal::can::PcapWriter>(pcap_file_, hal::can::PcapResolution::kNano);
  }
  return true;
}

void BusRecorder::push(const hal::CanFrame& f) noexcept {
  if (!recording()) return;
  hal::CanFrame g = f;
  // Sent frames carry no stamp, and candump/pcap want wall-clock time (SocketCAN
  // receive stamps are CLOCK_REALTIME already). clock_gettime is a vDSO call.
  if (g.timestamp_ns == 0) g.timestamp_ns = realtime_ns();
  if (!ring_.try_push(g)) overflow_.fetch_add(1, std::memory_order_relaxed);
}

void BusRecorder::attach(std::ostream* candump, std::ostream* pcap, const std::string& interface) {
  interface_ = interface;
  if (candump != nullptr) candump_ = std::make_unique<hal::can::CandumpWriter>(*candump, interface);
  if (pcap != nullptr)
    pcap_ = std::make_unique<hal::can::PcapWriter>(*pcap, hal::can::PcapResolution::kNano);
}

void BusRecorder::start(hal::canhal::CanHal* hal) {
  hal_ = hal;
  stop_.store(false, std::memory_order_release);
  thread_ = std::thread([this] { run(); });
}

std::size_t BusRecorder::drain() {
  std::size_t n = 0;
  hal::CanFrame f{};
  while (ring_.try_pop(f)) {
    ++n;
    bool ok = true;
    if (candump_ != nullptr) ok = candump_->write(f) && ok;
    if (pcap_ != nullptr) ok = pcap_->write(f) && ok;
    if (ok) {
      recorded_.fetch_add(1, std::memory_order_relaxed);
    } else {
      write_errors_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  if (hal_ != nullptr) {
    hal::canopen::Event e{};
    while (hal_->poll_event(e)) {
      ++n;
      events_.fetch_add(1, std::memory_order_relaxed);
      std::fprintf(stderr, "marca-fw: [%.3f s] %s\n", static_cast<double>(e.time_ns) * 1e-9,
                   e.text.c_str());
    }
  }
  if (controller_ != nullptr) {
    SafetyEvent e{};
    while (controller_->poll_safety_event(e)) {
      ++n;
      events_.fetch_add(1, std::memory_order_relaxed);
      std::fprintf(stderr, "marca-fw: [%.3f s] safety: %s: %s\n",
                   static_cast<double>(e.time_ns) * 1e-9,
                   e.latched ? "stop latched" : "reset accepted", e.reason.data());
    }
  }
  return n;
}

void BusRecorder::run() {
  while (!stop_.load(std::memory_order_acquire)) {
    if (drain() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  (void)drain();
}

void BusRecorder::stop() {
  if (thread_.joinable()) {
    stop_.store(true, std::memory_order_release);
    thread_.join();
  }
  if (candump_file_.is_open()) {
    candump_file_.flush();
    candump_file_.close();
  }
  if (pcap_file_.is_open()) {
    pcap_file_.flush();
    pcap_file_.close();
  }
}

RecorderCounters BusRecorder::counters() const noexcept {
  return {recorded_.load(), overflow_.load(), write_errors_.load(), events_.load()};
}

}  // namespace marca::controller
