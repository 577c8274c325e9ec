// `marca chair` (the virtual chair on a CAN interface): the gateway between
// the VirtualBus and a CanPort (both ways, in order, bounded, a full node or
// interface, FD frames on a classic interface), the bus statistics (CANopen
// services, the controller's heartbeat), the command line's exit codes (a
// missing interface is 1 and named, bad arguments are 2), and the whole chair
// on an in-process port with the unchanged controller (CanHal + Controller in
// a thread, as marca-fw would run on vcan): the drives come up through the
// gateway, the mission starts, and when the controller dies (no stop(), as
// kill -9) its heartbeat is lost and the drives stop. This kernel has no CAN,
// so the real vcan runs are in the SITL tests under user-mode Linux.
#include "marca/simrun/chair.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "marca/controller/controller.hpp"
#include "marca/hal/can/virtual_bus.hpp"
#include "marca/hal/canhal/can_hal.hpp"
#include "marca/rt/clock.hpp"
#include "marca/rt/ring.hpp"
#include "marca/simrun/gateway.hpp"

namespace {

namespace fs = std::filesystem;
using marca::hal::BusState;
using marca::hal::CanCounters;
using marca::hal::CanFilterSet;
using marca::hal::CanFrame;
using marca::hal::CanPort;
using marca::hal::RecvResult;
using marca::hal::SendResult;
using marca::hal::can::VirtualBus;
using marca::simrun::BusStats;
using marca::simrun::CanGateway;
using marca::simrun::CanService;
using marca::simrun::ChairOptions;
using marca::simrun::ChairResult;
using marca::simrun::Direction;
using marca::simrun::GatewayConfig;
using marca::simrun::run_chair;

CanFrame frame(std::uint32_t id, std::uint8_t b0, std::uint8_t len = 1) {
  CanFrame f{};
  f.id = id;
  f.len = len;
  f.data[0] = b0;
  return f;
}

CanFrame fd_frame(std::uint32_t id) {
  CanFrame f = frame(id, 0xFD, 64);
  f.flags = CanFrame::kFd;
  return f;
}

// A CanPort whose receive() hands out `rx` and whose send() appends to `tx`;
// the next `refuse` sends answer `refuse_with`.
class FakePort final : public CanPort {
 public:
  explicit FakePort(bool fd = true) : fd_(fd) {}
  SendResult send(const CanFrame& f) noexcept override {
    ++sends;
    if (refuse > 0) {
      --refuse;
      return refuse_with;
    }
    tx.push_back(f);
    return SendResult::kOk;
  }
  RecvResult receive(CanFrame& out) noexcept override {
    if (rx.empty()) return RecvResult::kEmpty;
    out = rx.front();
    rx.pop_front();
    return RecvResult::kFrame;
  }
  BusState bus_state() const noexcept override { return BusState::kErrorActive; }
  const CanCounters& counters() const noexcept override { return counters_; }
  bool set_filters(const CanFilterSet&) noexcept override { return true; }
  bool fd_enabled() const noexcept override { return fd_; }

  std::deque<CanFrame> rx;
  std::vector<CanFrame> tx;
  int refuse{0};
  SendResult refuse_with{SendResult::kQueueFull};
  int sends{0};

 private:
  bool fd_;
  CanCounters counters_{};
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string out_dir(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("marca_chair_test_" + std::to_string(getpid())) / name;
  fs::remove_all(p);
  return p.string();
}

std::string test_scenario(const std::string& name) {
  return std::string(SIMRUN_TEST_DIR) + "/scenarios/" + name + ".yaml";
}

// ---- the gateway

TEST(ChairGateway, MovesFramesBothWaysInOrderThroughTheVirtualBus) {
  VirtualBus bus;
  VirtualBus::Node* gw_node = bus.attach();
  VirtualBus::Node* device = bus.attach();
  FakePort iface;
  CanGateway gw(iface, *gw_node);
  // The controller's frames, from the interface to the devices.
  for (std::uint8_t i = 0; i < 5; ++i) iface.rx.push_back(frame(0x201, i));
  EXPECT_EQ(gw.pump(1'000'000), 5u);
  bus.step(2'000'000);
  for (std::uint8_t i = 0; i < 5; ++i) {
    CanFrame f{};
    ASSERT_EQ(device->receive(f), RecvResult::kFrame);
    EXPECT_EQ(f.id, 0x201u);
    EXPECT_EQ(f.data[0], i);
  }
  // The devices' answers, from the bus to the interface.
  ASSERT_EQ(device->send(frame(0x181, 7)), SendResult::kOk);
  ASSERT_EQ(device->send(frame(0x701, 5)), SendResult::kOk);
  bus.step(3'000'000);
  EXPECT_EQ(gw.pump(3'000'000), 2u);
  ASSERT_EQ(iface.tx.size(), 2u);
  EXPECT_EQ(iface.tx[0].id, 0x181u);
  EXPECT_EQ(iface.tx[1].id, 0x701u);
  EXPECT_EQ(gw.counters().to_chair, 5u);
  EXPECT_EQ(gw.counters().from_chair, 2u);
  EXPECT_EQ(gw.counters().dropped(), 0u);
}

TEST(ChairGateway, AFullNodeHoldsTheFrameAndKeepsTheOrder) {
  FakePort iface;
  FakePort node;
  CanGateway gw(iface, node);
  for (std::uint8_t i = 0; i < 4; ++i) iface.rx.push_back(frame(0x200 + i, i));
  node.refuse = 1;  // the node's TX queue is full once
  EXPECT_EQ(gw.pump(1), 0u);
  EXPECT_EQ(gw.counters().node_full, 1u);
  EXPECT_EQ(iface.rx.size(), 3u);  // the rest waits in the interface
  EXPECT_EQ(gw.pump(2), 4u);
  ASSERT_EQ(node.tx.size(), 4u);
  for (std::uint8_t i = 0; i < 4; ++i) EXPECT_EQ(node.tx[i].id, 0x200u + i);
  EXPECT_EQ(gw.counters().dropped(), 0u);
}

TEST(ChairGateway, AFullInterfaceIsRetriedABoundedNumberOfTimesThenDropped) {
  FakePort iface;
  FakePort node;
  GatewayConfig cfg;
  cfg.tx_retries = 3;
  CanGateway gw(iface, node, cfg);
  node.rx.push_back(frame(0x181, 1));
  node.rx.push_back(frame(0x182, 2));
  // Full twice, then room: the frame goes out, late but in order.
  iface.refuse = 2;
  (void)gw.pump(1);
  (void)gw.pump(2);
  EXPECT_TRUE(iface.tx.empty());
  (void)gw.pump(3);
  ASSERT_EQ(iface.tx.size(), 2u);
  EXPECT_EQ(iface.tx[0].id, 0x181u);
  EXPECT_EQ(iface.tx[1].id, 0x182u);
  EXPECT_EQ(gw.counters().interface_full, 2u);
  EXPECT_EQ(gw.counters().dropped_from_chair, 0u);
  // Full for good: 1 try + 3 retries, then dropped; the next frame is tried.
  iface.tx.clear();
  iface.refuse = 1000;
  node.rx.push_back(frame(0x183, 3));
  for (int i = 0; i < 3; ++i) (void)gw.pump(10 + i);
  EXPECT_EQ(gw.counters().dropped_from_chair, 0u);
  (void)gw.pump(20);
  EXPECT_EQ(gw.counters().dropped_from_chair, 1u);
  EXPECT_EQ(iface.sends, 4 + 4);
  EXPECT_TRUE(iface.tx.empty());
  iface.refuse = 0;
  node.rx.push_back(frame(0x184, 4));
  (void)gw.pump(21);
  ASSERT_EQ(iface.tx.size(), 1u);
  EXPECT_EQ(iface.tx[0].id, 0x184u);
}

TEST(ChairGateway, FdFramesOnAClassicInterfaceAreDroppedAndCounted) {
  FakePort iface(/*fd=*/false);
  FakePort node;
  CanGateway gw(iface, node);
  node.rx.push_back(fd_frame(0x483));
  node.rx.push_back(frame(0x184, 1));
  node.rx.push_back(fd_frame(0x483));
  EXPECT_EQ(gw.pump(1), 1u);
  ASSERT_EQ(iface.tx.size(), 1u);
  EXPECT_EQ(iface.tx[0].id, 0x184u);
  EXPECT_EQ(gw.counters().fd_dropped, 2u);
  EXPECT_EQ(gw.counters().dropped(), 2u);
  // On an FD interface they pass.
  FakePort fd_iface(/*fd=*/true);
  CanGateway fd_gw(fd_iface, node);
  node.rx.push_back(fd_frame(0x483));
  EXPECT_EQ(fd_gw.pump(1), 1u);
  EXPECT_TRUE(fd_iface.tx.at(0).is_fd());
}

TEST(ChairGateway, EachPumpMovesAtMostItsBudgetEachWay) {
  FakePort iface;
  FakePort node;
  GatewayConfig cfg;
  cfg.max_frames_per_step = 16;
  CanGateway gw(iface, node, cfg);
  for (int i = 0; i < 40; ++i) iface.rx.push_back(frame(0x080, static_cast<std::uint8_t>(i)));
  for (int i = 0; i < 20; ++i) node.rx.push_back(frame(0x181, static_cast<std::uint8_t>(i)));
  EXPECT_EQ(gw.pump(1), 32u);
  EXPECT_EQ(gw.counters().budget_hits, 2u);
  EXPECT_EQ(gw.pump(2), 20u);
  EXPECT_EQ(gw.pump(3), 8u);
  EXPECT_EQ(node.tx.size(), 40u);
  EXPECT_EQ(iface.tx.size(), 20u);
  for (std::size_t i = 0; i < node.tx.size(); ++i) EXPECT_EQ(node.tx[i].data[0], i);
}

TEST(ChairGateway, CountsWhatCrossedByServiceAndWatchesTheControllersHeartbeat) {
  FakePort iface;
  FakePort node;
  CanGateway gw(iface, node);
  BusStats stats(127, 300'000'000);
  const std::int64_t ms = 1'000'000;
  iface.rx.push_back(frame(0x000, 0x81, 2));  // NMT reset
  iface.rx.push_back(frame(0x080, 0, 0));     // SYNC
  iface.rx.push_back(frame(0x601, 0x2B, 8));  // SDO to node 1
  iface.rx.push_back(frame(0x201, 0x0F, 8));  // RPDO1 to the left drive
  iface.rx.push_back(frame(0x205, 1, 8));     // an HMI prompt (node 5's RPDO1)
  iface.rx.push_back(frame(0x77F, 0x05));     // the controller's heartbeat
  node.rx.push_back(frame(0x581, 0x60, 8));   // SDO answer
  node.rx.push_back(frame(0x181, 0x37, 8));   // TPDO1 of the left drive
  node.rx.push_back(frame(0x081, 0x10, 8));   // EMCY
  node.rx.push_back(frame(0x385, 1, 6));      // an HMI command
  node.rx.push_back(frame(0x701, 0x05));      // a drive's heartbeat
  (void)gw.pump(1 * ms, nullptr, &stats);
  EXPECT_EQ(stats.frames(), 11u);
  EXPECT_EQ(stats.frames(Direction::kToChair), 6u);
  EXPECT_EQ(stats.service(CanService::kNmt, Direction::kToChair), 1u);
  EXPECT_EQ(stats.service(CanService::kSync, Direction::kToChair), 1u);
  EXPECT_EQ(stats.service(CanService::kSdoRx, Direction::kToChair), 1u);
  EXPECT_EQ(stats.service(CanService::kRpdo1, Direction::kToChair), 1u);
  EXPECT_EQ(stats.service(CanService::kHuman, Direction::kToChair), 1u);
  EXPECT_EQ(stats.service(CanService::kHeartbeat, Direction::kToChair), 1u);
  EXPECT_EQ(stats.service(CanService::kSdoTx, Direction::kFromChair), 1u);
  EXPECT_EQ(stats.service(CanService::kTpdo1, Direction::kFromChair), 1u);
  EXPECT_EQ(stats.service(CanService::kEmcy, Direction::kFromChair), 1u);
  EXPECT_EQ(stats.service(CanService::kHuman, Direction::kFromChair), 1u);
  EXPECT_EQ(stats.service(CanService::kHeartbeat, Direction::kFromChair), 1u);
  EXPECT_EQ(stats.by_id(0x77F), 1u);
  EXPECT_EQ(stats.by_id(0x181), 1u);
  EXPECT_EQ(marca::simrun::classify(frame(0x100, 0)), CanService::kTime);
  EXPECT_EQ(marca::simrun::classify(frame(0x483, 0)), CanService::kTpdo4);
  EXPECT_EQ(marca::simrun::classify(frame(0x500 + 3, 0)), CanService::kRpdo4);
  EXPECT_EQ(marca::simrun::classify(frame(0x780, 0)), CanService::kOther);
  // The heartbeat: seen; lost after 300 ms without one; back when it returns.
  EXPECT_TRUE(stats.heartbeat_seen());
  EXPECT_FALSE(stats.heartbeat_lost());
  (void)gw.pump(200 * ms, nullptr, &stats);
  EXPECT_FALSE(stats.heartbeat_lost());
  (void)gw.pump(302 * ms, nullptr, &stats);
  EXPECT_TRUE(stats.heartbeat_lost());
  EXPECT_EQ(stats.heartbeat_losses(), 1u);
  iface.rx.push_back(frame(0x77F, 0x05));
  (void)gw.pump(400 * ms, nullptr, &stats);
  EXPECT_FALSE(stats.heartbeat_lost());
  EXPECT_EQ(stats.heartbeats(), 2u);
  marca::simrun::BusReport br;
  br.interface = "vcan0";
  br.duration_s = 0.4;
  const nlohmann::json j = nlohmann::json::parse(marca::simrun::format_bus_json(br, stats));
  EXPECT_EQ(j["frames"], 12);
  EXPECT_EQ(j["services"]["SYNC"]["to_chair"], 1);
  EXPECT_EQ(j["cob_ids"]["0x77F"], 2);
  EXPECT_EQ(j["controller_heartbeat"]["losses"], 1);
  EXPECT_NE(
      marca::simrun::format_bus_text(br, stats).find("controller heartbeat 0x77F: seen 2 times"),
      std::string::npos);
}

// ---- the command line

struct CliRun {
  int code;
  std::string out;
};

CliRun marca_chair(const std::string& args) {
  const std::string cmd = std::string(MARCA_PATH) + " chair --quiet --no-plot " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[512];
  while (p != nullptr && std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  const int st = p != nullptr ? pclose(p) : -1;
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

TEST(ChairCli, AMissingInterfaceIsExit1AndNamed) {
  const CliRun r = marca_chair("--iface marcanope0 --out " + out_dir("cli_missing"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("marca chair: cannot open the CAN bus: marcanope0: no such interface"),
            std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(out_dir("cli_missing") + "/summary.json"));
}

TEST(ChairCli, AnInterfaceThatIsNotCanIsExit1) {
  // lo is up; on a kernel without CAN the socket fails, with CAN it is not a CAN interface.
  const CliRun r = marca_chair("--iface lo --out " + out_dir("cli_lo"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("cannot open the CAN bus: lo: "), std::string::npos) << r.out;
}

TEST(ChairCli, BadArgumentsAreExit2WithTheReason) {
  const struct {
    const char* args;
    const char* says;
  } cases[] = {
      {"", "--iface IF is required"},
      {"--iface", "--iface IF is required"},
      {"--iface vcan0 --start 1,2", "X,Y,THETA"},
      {"--iface vcan0 --scenario a.yaml --map b.yaml", "exclusive"},
      {"--iface vcan0 --duration soon", "--duration \"soon\""},
      {"--iface vcan0 --linger -1", "--linger \"-1\""},
      {"--iface vcan0 --seed x", "--seed \"x\""},
      {"--iface vcan0 --out", "--out needs a value"},
      {"--iface vcan0 --bogus", "unexpected argument \"--bogus\""},
  };
  for (const auto& c : cases) {
    const CliRun r = marca_chair(c.args);
    EXPECT_EQ(r.code, 2) << c.args << ": " << r.out;
    EXPECT_NE(r.out.find(c.says), std::string::npos) << c.args << ": " << r.out;
  }
}

TEST(ChairCli, HelpExplainsTheCommand) {
  const CliRun r = marca_chair("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* s :
       {"--iface IF", "--linger S", "marca-fw --iface", "wheels.csv", "bus.json", "Exit codes"}) {
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
  }
}

// ---- the chair itself, on an in-process port

ChairOptions chair_options(const std::string& out, CanPort& port) {
  ChairOptions o;
  o.iface = "vcan9";
  o.out_dir = out;
  o.quiet = true;
  o.progress = false;
  o.plot = false;
  o.port = &port;
  return o;
}

TEST(Chair, BadInputFilesAreExit2WithFileAndLine) {
  FakePort port;
  ChairOptions o = chair_options(out_dir("bad_input"), port);
  o.scenario_path = test_scenario("malformed");
  ChairResult r = run_chair(o);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.error.find("malformed.yaml:"), std::string::npos) << r.error;
  // The controller is another process: its freeze is the test's (kill -STOP).
  o.scenario_path = test_scenario("controller_freeze");
  r = run_chair(o);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.error.find("controller_freeze.yaml:"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("kill -STOP"), std::string::npos) << r.error;
}

TEST(Chair, WithoutAControllerTheDrivesStayDisabledAndTheRunEndsAtItsDuration) {
  FakePort port(/*fd=*/false);  // classic: the laser's classic profile
  const std::string dir = out_dir("no_controller");
  ChairOptions o = chair_options(dir, port);
  o.duration_s = 0.3;
  o.plot = true;  // the same gnuplot renderer as marca sim (skipped, not fatal, without gnuplot)
  const ChairResult r = run_chair(o);
  ASSERT_EQ(r.exit_code, 0) << r.error;
  EXPECT_EQ(r.summary.mode, "chair");
  EXPECT_EQ(r.summary.stop_reason, "no controller: the drives were never enabled");
  EXPECT_FALSE(r.summary.arrived);
  // The devices booted and said so: boot-up and heartbeats went out.
  bool heartbeat = false;
  for (const CanFrame& f : port.tx) heartbeat = heartbeat || (f.id >= 0x701 && f.id <= 0x705);
  EXPECT_TRUE(heartbeat);
  const nlohmann::json bus = nlohmann::json::parse(slurp(dir + "/bus.json"));
  EXPECT_FALSE(bus["fd"].get<bool>());
  EXPECT_TRUE(bus["mission_start_s"].is_null());
  EXPECT_EQ(bus["controller_heartbeat"]["seen"], 0);
  EXPECT_GT(bus["services"]["heartbeat"]["from_chair"].get<int>(), 0);
  const std::string wheels = slurp(dir + "/wheels.csv");
  EXPECT_EQ(
      wheels.rfind(
          "t_s,mono_s,left_rad_s,right_rad_s,left_state,right_state,controller_heartbeat_lost\n",
          0),
      0u);
  EXPECT_EQ(wheels.find("Operation enabled"), std::string::npos);
  EXPECT_EQ(slurp(dir + "/trajectory.csv")
                .rfind("t_s,x_m,y_m,theta_rad,v_mps,w_rad_s,skill,min_range_m\n", 0),
            0u);
  const nlohmann::json s = nlohmann::json::parse(slurp(dir + "/summary.json"));
  EXPECT_EQ(s["mode"], "chair");
  EXPECT_EQ(s["chair"]["interface"], "vcan9");
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
    EXPECT_TRUE(fs::exists(dir + "/trajectory.png"));
  }
}

TEST(Chair, AStopRequestEndsTheRun) {
  FakePort port;
  ChairOptions o = chair_options(out_dir("stop_flag"), port);
  std::atomic<bool> stop{true};
  o.stop = &stop;
  const ChairResult r = run_chair(o);
  ASSERT_EQ(r.exit_code, 0) << r.error;
  EXPECT_EQ(r.summary.stop_reason, "interrupted (SIGINT or SIGTERM)");
  EXPECT_LT(r.summary.sim_time_s, 0.01);
}

// One end of an in-process "CAN interface" between two threads: two SPSC rings.
using FrameRing = marca::rt::Ring<CanFrame, 1024>;
class PipeEnd final : public CanPort {
 public:
  PipeEnd(FrameRing& in, FrameRing& out) : in_(in), out_(out) {}
  SendResult send(const CanFrame& f) noexcept override {
    if (!out_.try_push(f)) return SendResult::kQueueFull;
    ++counters_.tx;
    return SendResult::kOk;
  }
  RecvResult receive(CanFrame& f) noexcept override {
    if (!in_.try_pop(f)) return RecvResult::kEmpty;
    ++counters_.rx;
    return RecvResult::kFrame;
  }
  BusState bus_state() const noexcept override { return BusState::kErrorActive; }
  const CanCounters& counters() const noexcept override { return counters_; }
  bool set_filters(const CanFilterSet&) noexcept override { return true; }
  bool fd_enabled() const noexcept override { return true; }

 private:
  FrameRing& in_;
  FrameRing& out_;
  CanCounters counters_{};
};

std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::istringstream l(line);
    std::string c;
    while (std::getline(l, c, ',')) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

// The chair with the unchanged controller (CanHal + Controller, the marca-fw
// composition) in another thread on a pipe: bring-up through the gateway, the
// mission's fault and the person's "stop" counted from the mission start,
// --linger, and the controller's death (it returns without stop(), as after
// kill -9): its heartbeat is lost and the drives stop on their own.
TEST(Chair, TheControllerBringsTheChairUpThroughTheGatewayAndItsDeathStopsTheDrives) {
  auto to_chair = std::make_unique<FrameRing>();
  auto to_controller = std::make_unique<FrameRing>();
  PipeEnd chair_end(*to_chair, *to_controller);
  PipeEnd controller_end(*to_controller, *to_chair);
  const std::string dir = out_dir("sitl");
  ChairOptions o = chair_options(dir, chair_end);
  o.scenario_path = test_scenario("chair_stop");
  o.linger_s = 1.0;
  std::atomic<int> started{0};
  std::string start_error;
  std::thread controller([&] {
    marca::rt::MonotonicClock clock;
    marca::hal::canhal::CanHal hal(controller_end, clock);
    marca::controller::Controller ctl(hal, clock);
    const marca::hal::LifecycleResult r = ctl.start();
    if (!r.ok) {
      start_error = std::string(r.reason);
      started.store(2);
      return;
    }
    started.store(1);
    std::atomic<bool> never{false};
    (void)ctl.run(never, 100);  // 1 s, then it is gone without a word (no stop())
  });
  const ChairResult r = run_chair(o);
  controller.join();
  ASSERT_EQ(started.load(), 1) << start_error;
  ASSERT_EQ(r.exit_code, 0) << r.error;
  const nlohmann::json s = nlohmann::json::parse(slurp(dir + "/summary.json"));
  const nlohmann::json bus = nlohmann::json::parse(slurp(dir + "/bus.json"));
  // The mission started when the drives were enabled; the person's "stop" at
  // 0.3 s from then left the chair standing 2 s; then 1 s of --linger.
  ASSERT_TRUE(bus["mission_start_s"].is_number()) << bus.dump(2);
  const double t0 = bus["mission_start_s"].get<double>();
  EXPECT_EQ(s["stop_reason"], "stopped by the person") << s.dump(2);
  EXPECT_NEAR(s["sim_time_s"].get<double>(), t0 + 0.3 + 2.0 + 1.0, 0.2) << s.dump(2);
  // The fault at 0.5 s from the mission start: the left drive's EMCY went out.
  ASSERT_EQ(s["faults"].size(), 1u);
  EXPECT_TRUE(s["faults"][0]["stopped"].get<bool>()) << s.dump(2);
  EXPECT_LT(s["faults"][0]["reaction_s"].get<double>(), 0.1) << s.dump(2);
  EXPECT_GT(bus["services"]["EMCY"]["from_chair"].get<int>(), 0) << bus.dump(2);
  // What the controller said and what the devices answered crossed the gateway.
  for (const char* svc : {"NMT", "SYNC", "SDO rx", "RPDO1", "heartbeat"}) {
    EXPECT_GT(bus["services"][svc]["to_chair"].get<int>(), 0) << svc;
  }
  for (const char* svc : {"SDO tx", "TPDO1", "heartbeat", "TPDO3", "TPDO4"}) {
    EXPECT_GT(bus["services"][svc]["from_chair"].get<int>(), 0) << svc;
  }
  EXPECT_EQ(bus["dropped"]["total"], 0);
  // The controller's heartbeat: seen for about a second, then lost for good.
  EXPECT_GT(bus["controller_heartbeat"]["seen"].get<int>(), 5);
  EXPECT_EQ(bus["controller_heartbeat"]["losses"], 1);
  EXPECT_TRUE(bus["controller_heartbeat"]["lost_at_end"].get<bool>());
  // wheels.csv: 100 Hz; the drives enabled at the mission start; at the end
  // the heartbeat is lost and neither drive is in Operation enabled.
  const auto rows = csv_rows(slurp(dir + "/wheels.csv"));
  ASSERT_GT(rows.size(), 250u);
  bool enabled = false;
  for (const auto& row : rows) {
    ASSERT_EQ(row.size(), 7u);
    enabled = enabled || (row[4] == "Operation enabled" && row[5] == "Operation enabled");
  }
  EXPECT_TRUE(enabled);
  const auto& last = rows.back();
  EXPECT_EQ(last[6], "1");
  EXPECT_EQ(last[4], "Fault");  // the injected fault
  EXPECT_NE(last[5], "Operation enabled");
  EXPECT_LT(std::fabs(std::stod(last[2])), 0.01);
  EXPECT_LT(std::fabs(std::stod(last[3])), 0.01);
  // mono_s is CLOCK_MONOTONIC: it advances with t_s, 10 ms a row.
  const double mono_span = std::stod(last[1]) - std::stod(rows.front()[1]);
  const double t_span = std::stod(last[0]) - std::stod(rows.front()[0]);
  EXPECT_NEAR(mono_span, t_span, 0.3);
  // trajectory.csv: the last row is "end", "stopped" time was counted.
  const std::string traj = slurp(dir + "/trajectory.csv");
  EXPECT_NE(traj.find(",end,"), std::string::npos);
  EXPECT_GT(s["skill_time_s"]["stopped"].get<double>(), 0.5);
}

}  // namespace
