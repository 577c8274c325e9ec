// BusRecorder: records the controller's own bus without touching the RT loop
// (marca-fw's --record-candump/--record-pcap; a simulator host may use it too).
// The RT thread hands each frame to an SPSC ring (no lock, no allocation, a
// full ring is counted as overflow); a writer thread drains it into candump
// and/or pcap files and also prints the HAL's events (boot, heartbeat lost,
// EMCY, trust lost) to stderr.
#pragma once

#include <atomic>
#include <cstdint>
#include <fstream>
#include <iosfwd>
#include <memory>
#include <string>
#include <thread>

#include "marca/hal/can/capture.hpp"
#include "marca/hal/canhal/can_hal.hpp"
#include "marca/rt/ring.hpp"

namespace marca::controller {

class Controller;

struct RecorderCounters {
  std::uint64_t recorded{0};  // frames written to every open file
  std::uint64_t overflow{0};  // frames the ring could not take (the writer fell behind)
  std::uint64_t write_errors{0};
  std::uint64_t events{0};
};

class BusRecorder final : public hal::canhal::FrameTap {
 public:
  static constexpr std::size_t kRingDepth =
      8192;  // ~80 s of nominal traffic buffered at 100 frames/s

  BusRecorder() = default;
  ~BusRecorder() override;
  BusRecorder(const BusRecorder&) = delete;
  BusRecorder& operator=(const BusRecorder&) = delete;

  // Opens the files (empty path = not recorded). False with error on failure.
  [[nodiscard]] bool open(const std::string& candump_path, const std::string& pcap_path,
                          const std::string& interface, std::string& error);
  // Records into caller-owned streams instead of files (tests, pipes).
  void attach(std::ostream* candump, std::ostream* pcap, const std::string& interface);
  [[nodiscard]] bool recording() const noexcept { return candump_ != nullptr || pcap_ != nullptr; }
  // Starts the writer thread; it also drains hal's events (hal may be null).
  void start(hal::canhal::CanHal* hal);
  // The controller whose latched stops and resets the writer thread also logs
  // (set before start(); null = none).
  void set_safety_source(Controller* c) noexcept { controller_ = c; }
  // Writes what the ring holds now, on the calling thread (no writer thread).
  std::size_t drain();
  // Drains what is left, flushes and closes the files, joins the thread.
  void stop();

  void on_rx(const hal::CanFrame& f) noexcept override { push(f); }
  void on_tx(const hal::CanFrame& f) noexcept override { push(f); }

  [[nodiscard]] RecorderCounters counters() const noexcept;

 private:
  void push(const hal::CanFrame& f) noexcept;
  void run();

  rt::Ring<hal::CanFrame, kRingDepth> ring_{};
  std::atomic<std::uint64_t> overflow_{0};
  std::atomic<std::uint64_t> recorded_{0};
  std::atomic<std::uint64_t> write_errors_{0};
  std::atomic<std::uint64_t> events_{0};
  std::atomic<bool> stop_{false};
  Controller* controller_{nullptr};
  std::string interface_{"can0"};
  std::ofstream candump_file_;
  std::ofstream pcap_file_;
  std::unique_ptr<hal::can::CandumpWriter> candump_;
  std::unique_ptr<hal::can::PcapWriter> pcap_;
  hal::canhal::CanHal* hal_{nullptr};
  std::thread thread_;
};

}  // namespace marca::controller
