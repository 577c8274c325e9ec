// marca-fw end to end over real kernel SocketCAN: runs inside user-mode Linux
// (tests/hal/can/uml/run_uml_tests.sh provides vcan0 classic and vcan1 CAN FD).
// A bridge thread plays the chair: it forwards vcan1 to a VirtualBus holding
// the scripted fake drives, laser, BMS and joystick (tests/hal/canhal) and back.
// marca-fw runs as a child process: bring-up, cycles, recording, shutdown on
// --max-cycles and on SIGTERM, and a bus with nobody on it.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "../support/uml_guest.hpp"
#include "fake_devices.hpp"
#include "marca/hal/can/capture.hpp"
#include "marca/hal/can/socketcan.hpp"

namespace {

using namespace canhal_test;
using marca::hal::can::SocketCanOptions;
using marca::hal::can::SocketCanPort;

std::int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

using marca::test::slurp;
std::string work_dir() {
  return marca::test::uml_work_dir();
}

class ChairBridge {
 public:
  bool open(const std::string& iface, std::string& error) {
    SocketCanOptions o{};
    o.interface = iface;
    o.fd = true;
    return sock_.open(o, error);
  }
  void start() {
    thread_ = std::thread([this] { run(); });
  }
  void stop() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }
  ~ChairBridge() { stop(); }

  Bench bench{DeviceLayout::wheelchair(), true};

 private:
  using DeviceLayout = marca::hal::canhal::DeviceLayout;
  void run() {
    std::int64_t last = mono_ns();
    CanFrame f{};
    while (!stop_.load()) {
      const std::int64_t now = mono_ns();
      for (int i = 0; i < 512 && sock_.receive(f) == RecvResult::kFrame; ++i) {
        f.timestamp_ns = 0;
        (void)bench.port().send(f);
      }
      bench.advance(last, now);
      last = now;
      for (int i = 0; i < 512 && bench.port().receive(f) == RecvResult::kFrame; ++i) {
        f.timestamp_ns = 0;
        for (int t = 0; t < 100 && sock_.send(f) == SendResult::kQueueFull; ++t) {
          std::this_thread::sleep_for(std::chrono::microseconds(100));
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  SocketCanPort sock_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

struct Child {
  pid_t pid{-1};
  std::string log;
};

Child spawn(const std::string& args, const std::string& log) {
  Child c;
  c.log = log;
  c.pid = fork();
  if (c.pid == 0) {
    const std::string cmd =
        std::string("exec ") + MARCA_FW_PATH + " " + args + " > " + log + " 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return c;
}

int wait_exit(const Child& c, int timeout_s) {
  for (int i = 0; i < timeout_s * 100; ++i) {
    int status = 0;
    const pid_t r = waitpid(c.pid, &status, WNOHANG);
    if (r == c.pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(c.pid, SIGKILL);
  int status = 0;
  waitpid(c.pid, &status, 0);
  return -1;
}

bool wait_for_text(const std::string& path, const std::string& text, int timeout_s) {
  for (int i = 0; i < timeout_s * 20; ++i) {
    if (slurp(path).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

bool has(const std::string& hay, const std::string& needle) {
  return hay.find(needle) != std::string::npos;
}

TEST(MarcaFwUml, BringsTheChairUpRunsRecordsAndStopsAfterMaxCycles) {
  ChairBridge bridge;
  std::string error;
  if (!bridge.open("vcan1", error)) GTEST_SKIP() << "no vcan1 (run me inside UML): " << error;
  bridge.start();
  const std::string w = work_dir();
  const Child c = spawn("--iface vcan1 --max-cycles 300 --record-candump " + w +
                            "/fw_bus.log --record-pcap " + w + "/fw_bus.pcap",
                        w + "/fw_run.log");
  const int rc = wait_exit(c, 60);
  bridge.stop();
  const std::string out = slurp(c.log);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_TRUE(has(out, "running at 10000 us")) << out;
  EXPECT_TRUE(has(out, "300 cycles")) << out;
  EXPECT_TRUE(has(out, "quick-stopped and disabled")) << out;
  EXPECT_TRUE(has(out, "wake-up latency") || has(out, "latency")) << out;
  // The fake drives were configured, enabled and left quick-stopped and disabled.
  EXPECT_EQ(bridge.bench.left.od_value(0x1017, 0), 100u);
  EXPECT_GT(bridge.bench.left.rpdo_count, 50u);
  EXPECT_EQ(bridge.bench.left.state, PowerState::kSwitchOnDisabled);
  EXPECT_EQ(bridge.bench.right.state, PowerState::kSwitchOnDisabled);
  EXPECT_EQ(bridge.bench.left.nmt(), co::NmtState::kPreOperational);
  // The recording holds both directions.
  std::ifstream log(w + "/fw_bus.log");
  marca::hal::can::CandumpReader reader(log, "fw_bus.log");
  marca::hal::can::CaptureRecord r;
  std::size_t frames = 0, syncs = 0, tpdos = 0, laser = 0;
  while (reader.next(r)) {
    ++frames;
    syncs += r.frame.id == 0x080 ? 1u : 0u;
    tpdos += r.frame.id == 0x181 ? 1u : 0u;
    laser += r.frame.id == 0x483 && r.frame.is_fd() ? 1u : 0u;
  }
  EXPECT_EQ(reader.malformed(), 0u);
  EXPECT_GT(syncs, 150u);
  EXPECT_GT(tpdos, 100u);
  EXPECT_GT(laser, 20u);
  EXPECT_GT(frames, 500u);
  EXPECT_TRUE(has(out, "0 overflow")) << out;
}

TEST(MarcaFwUml, SigtermQuickStopsDisablesAndExitsZero) {
  ChairBridge bridge;
  std::string error;
  if (!bridge.open("vcan1", error)) GTEST_SKIP() << error;
  bridge.start();
  const std::string w = work_dir();
  const Child c = spawn("--iface vcan1", w + "/fw_sigterm.log");
  ASSERT_TRUE(wait_for_text(c.log, "SIGTERM, SIGINT or SIGHUP stops", 30)) << slurp(c.log);
  // UML runs everything slowly and in bursts (cycles of hundreds of ms), so
  // whether the drives were enabled by now is not asserted: only what SIGTERM does.
  bridge.bench.joystick.state.y = 0.5f;
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const std::uint64_t commanded = bridge.bench.left.rpdo_count;
  kill(c.pid, SIGTERM);
  const int rc = wait_exit(c, 30);
  bridge.stop();
  const std::string out = slurp(c.log);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_GT(commanded, 0u) << out;
  EXPECT_GT(bridge.bench.left.rpdo_count, commanded);  // shutdown went over the bus
  EXPECT_TRUE(has(out, "quick-stopped and disabled")) << out;
  EXPECT_EQ(bridge.bench.left.state, PowerState::kSwitchOnDisabled);
  EXPECT_EQ(bridge.bench.left.last_cw, co::cia402::kCmdQuickStop);
  EXPECT_EQ(bridge.bench.right.nmt(), co::NmtState::kPreOperational);
}

TEST(MarcaFwUml, EmptyBusFailsBringUpWithExitOne) {
  const std::string w = work_dir();
  const Child c = spawn("--iface vcan0 --classic", w + "/fw_empty.log");
  const int rc = wait_exit(c, 60);
  const std::string out = slurp(c.log);
  if (has(out, "cannot open the CAN bus")) GTEST_SKIP() << "no vcan0 (run me inside UML)";
  EXPECT_EQ(rc, 1) << out;
  EXPECT_TRUE(has(out, "did not boot within 2000 ms")) << out;
}

}  // namespace
