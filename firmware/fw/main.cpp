// marca-fw: the controller the chair runs. Loads the configuration (with mode
// marca: the world files and the MARCA team, checked before the bus is touched),
// opens SocketCAN, brings the bus up (NMT, SDO configuration, drive enable), runs
// the cyclic executive in real time with the team in its agents slot until
// SIGTERM/SIGINT/SIGHUP, then quick-stops and disables the drives, flushes the
// recordings and prints the timing report and counters.
// Exit codes: 0 clean shutdown, 1 the bus or the chair could not be brought up,
// 2 bad arguments or configuration.
#include <time.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>

#include "marca/version.hpp"
#include "marca/controller/bus_recorder.hpp"
#include "marca/controller/config_file.hpp"
#include "marca/controller/controller.hpp"
#include "marca/controller/service.hpp"
#include "marca/hal/can/socketcan.hpp"
#include "marca/hal/canhal/can_hal.hpp"
#include "marca/rt/clock.hpp"
#include "marca/rt/report.hpp"
#include "marca/rt/rt_setup.hpp"
#include "marca/team/chair_team.hpp"

namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void on_signal(int) {
  g_stop.store(true, std::memory_order_relaxed);
}

constexpr int kExitOk = 0;
constexpr int kExitBringUp = 1;
constexpr int kExitUsage = 2;

int usage_error(const std::string& what) {
  std::fprintf(stderr, "marca-fw: error: %s\n", what.c_str());
  return kExitUsage;
}

void print_config(const marca::controller::FirmwareConfig& c, const std::string& iface, bool fd) {
  const auto& l = c.layout;
  std::printf("interface %s (%s)\n", iface.c_str(), fd ? "CAN FD" : "classic CAN");
  for (std::size_t i = 0; i < marca::hal::kDeviceCount; ++i) {
    const auto& n = l.nodes[i];
    std::printf("  %-12s node %3u  %-12s %s  heartbeat limit %u ms%s\n",
                marca::hal::canhal::device_name(static_cast<marca::hal::Device>(i)),
                static_cast<unsigned>(n.id), n.name.data(), n.present ? "present" : "absent ",
                static_cast<unsigned>(n.heartbeat_timeout_ms),
                i < marca::hal::kWheelCount && l.drive_inverted[i] ? "  inverted" : "");
  }
  std::printf("  controller node %u, SYNC %u us, heartbeat %u ms, RX budget %u frames/cycle\n",
              static_cast<unsigned>(l.controller_id), static_cast<unsigned>(l.sync_period_us),
              static_cast<unsigned>(l.heartbeat_period_ms),
              static_cast<unsigned>(l.rx_budget_frames));
  std::printf("  laser %s, %u beams at %u Hz\n",
              l.laser.profile == marca::hal::devices::LaserProfile::kFd ? "CAN FD" : "classic",
              static_cast<unsigned>(l.laser.beam_count), static_cast<unsigned>(l.laser.rate_hz));
  const auto& k = c.controller;
  std::printf(
      "  period %lld us, wheel radius %.3f m, track %.3f m, max %.2f m/s forward, %.2f m/s "
      "reverse, %.2f rad/s yaw\n",
      static_cast<long long>(k.period_us), k.geometry.wheel_radius_m, k.geometry.track_m,
      k.limits.max_forward_mps, k.limits.max_reverse_mps, k.limits.max_yaw_rate_rad_s);
}

void print_counters(const marca::hal::canhal::CanHal& hal, const marca::controller::Controller& ctl,
                    const marca::controller::BusRecorder& rec, const marca::hal::CanPort& port) {
  const auto& h = hal.counters();
  const auto& m = hal.master().counters();
  const auto& p = port.counters();
  std::printf(
      "CAN port: tx %llu, rx %llu, tx queue full %llu, bus-off %llu, rx overflow %llu, error "
      "frames %llu\n",
      static_cast<unsigned long long>(p.tx), static_cast<unsigned long long>(p.rx),
      static_cast<unsigned long long>(p.tx_full), static_cast<unsigned long long>(p.bus_off_events),
      static_cast<unsigned long long>(p.rx_overflow),
      static_cast<unsigned long long>(p.error_frames));
  std::printf(
      "HAL: rx %llu (budget hits %llu), tx %llu (retried %llu, superseded %llu, backlog overflow "
      "%llu, "
      "errors %llu), trust losses %llu, velocity rejected %llu, laser scans %llu\n",
      static_cast<unsigned long long>(h.rx_frames),
      static_cast<unsigned long long>(h.rx_budget_hits),
      static_cast<unsigned long long>(h.tx_frames), static_cast<unsigned long long>(h.tx_retried),
      static_cast<unsigned long long>(h.tx_superseded),
      static_cast<unsigned long long>(h.tx_backlog_overflow),
      static_cast<unsigned long long>(h.tx_errors), static_cast<unsigned long long>(h.trust_losses),
      static_cast<unsigned long long>(h.velocity_rejected),
      static_cast<unsigned long long>(h.laser_scans));
  std::printf(
      "CANopen: rejected format %u, length %u, value %u, unknown id %u, unexpected node %u, "
      "unexpected %u, EMCY %u, SDO failures %u\n",
      m.rejected_format, m.rejected_length, m.rejected_value, m.rejected_unknown_id,
      m.rejected_unexpected_node, m.rejected_unexpected, m.emcy_rx, m.sdo_failures);
  std::printf("devices: laser rejects %u, BMS rejects %u, joystick rejects %u\n",
              hal.laser().rejects().total, hal.bms().rejects().total,
              hal.joystick().rejects().total);
  const auto& s = ctl.safety().counters();
  std::printf("safety: stops %llu, resets %llu (refused %llu), last reason: %.*s\n",
              static_cast<unsigned long long>(s.stops), static_cast<unsigned long long>(s.resets),
              static_cast<unsigned long long>(s.resets_refused),
              static_cast<int>(ctl.safety().reason().size()), ctl.safety().reason().data());
  const auto r = rec.counters();
  std::printf(
      "recorder: %llu frames written, %llu overflow, %llu write errors, %llu events\n",
      static_cast<unsigned long long>(r.recorded), static_cast<unsigned long long>(r.overflow),
      static_cast<unsigned long long>(r.write_errors), static_cast<unsigned long long>(r.events));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "marca-fw: the MARCA wheelchair controller.\n"
      "With mode: marca in --config it hosts the MARCA agents (World Modeller, Agenda, Planner,\n"
      "Plan Sequencer, Navigational, Manipulation, Sentry) on the world the config names; with\n"
      "mode: joystick (the built-in default) the controller core alone. Opens SocketCAN on\n"
      "--iface, brings the bus up (NMT reset, SDO configuration of the two CiA 402 drives, NMT\n"
      "start, drive enable), then runs the control loop in real time until SIGTERM, SIGINT or\n"
      "SIGHUP. On shutdown the drives are quick-stopped and left disabled (Switch on\n"
      "disabled) and every node is put in NMT pre-operational; recordings are flushed and the\n"
      "timing report and counters are printed. Exit codes: 0 clean shutdown, 1 the bus or the\n"
      "chair could not be brought up, 2 bad arguments or configuration. See docs/deploy.md."};
  app.set_version_flag("--version", "marca-fw " + std::string(marca::version::text()));
  std::string iface;
  std::string config_path;
  std::string candump_path;
  std::string pcap_path;
  long long period_us = 0;
  int priority = 0;
  int cpu = -1;
  bool fd = false;
  bool classic = false;
  bool check_config = false;
  std::uint64_t max_cycles = 0;
  std::string acl_log_path;
  std::string state_dir;

  app.add_option("--iface", iface, "SocketCAN interface of the chair's bus, e.g. can0")->required();
  app.add_option("--config", config_path,
                 "YAML configuration (bus layout, drive scaling, controller limits); the built-in "
                 "defaults are firmware/config/default.yaml");
  app.add_option("--record-candump", candump_path,
                 "record every frame sent and received to this candump log");
  app.add_option("--record-pcap", pcap_path,
                 "record every frame sent and received to this pcap file");
  app.add_option("--period-us", period_us,
                 "control period in microseconds (default 10000 = 100 Hz, from the config)")
      ->check(CLI::Range(100LL, 100000LL));
  app.add_option("--priority", priority,
                 "SCHED_FIFO priority 1..99 for the control thread (0 = normal scheduling)")
      ->check(CLI::Range(0, 99));
  app.add_option("--cpu", cpu, "pin the control thread to this CPU (-1 = not pinned)")
      ->check(CLI::Range(-1, 1023));
  auto* fd_flag = app.add_flag(
      "--fd", fd, "CAN FD bus: FD frames on the port, the laser's FD profile (default)");
  auto* classic_flag =
      app.add_flag("--classic", classic,
                   "classic CAN bus: no FD frames, the laser's classic profile (136 beams)");
  fd_flag->excludes(classic_flag);
  app.add_flag("--check-config", check_config,
               "load and validate the configuration, print it, and exit");
  app.add_option("--max-cycles", max_cycles,
                 "stop after this many control cycles (0 = run until a signal)");
  app.add_option(
      "--acl-log", acl_log_path,
      "mode marca: write every ACL message the agents exchange to this file (acl.log, FIPA string "
      "form with :X-timestamp; marca seqdiag draws it)");
  app.add_option("--state-dir", state_dir,
                 "mode marca: the folder for the learnt table and the last pose (overrides "
                 "learning.state_dir; "
                 "systemd's StateDirectory)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitUsage;
  }

  marca::controller::FirmwareConfig cfg{};
  std::string error;
  if (!config_path.empty() && !marca::controller::load_config_file(config_path, cfg, error)) {
    return usage_error(error);
  }
  if (period_us != 0) cfg.controller.period_us = period_us;
  if (!state_dir.empty()) cfg.learning.state_dir = state_dir;
  if (classic) {
    cfg.layout.laser = marca::hal::devices::LaserConfig::nominal_classic();
  } else if (fd && cfg.layout.laser.profile != marca::hal::devices::LaserProfile::kFd) {
    cfg.layout.laser = marca::hal::devices::LaserConfig::nominal_fd();
  }
  const bool port_fd =
      fd || (!classic && cfg.layout.laser.profile == marca::hal::devices::LaserProfile::kFd);
  if (std::string bad = marca::controller::check_consistency(cfg); !bad.empty()) {
    return usage_error((config_path.empty() ? std::string("configuration") : config_path) + ": " +
                       bad);
  }
  // The agents and their world are loaded and checked before the bus is touched.
  std::unique_ptr<marca::team::ChairTeam> chair_team;
  std::string mode_line;
  if (cfg.mode == marca::controller::FirmwareMode::kMarca) {
    timespec rt_ts{};
    timespec mono_ts{};
    clock_gettime(CLOCK_REALTIME, &rt_ts);
    clock_gettime(CLOCK_MONOTONIC, &mono_ts);
    const std::int64_t utc_offset_ms =
        (static_cast<std::int64_t>(rt_ts.tv_sec) - mono_ts.tv_sec) * 1000 +
        (static_cast<std::int64_t>(rt_ts.tv_nsec) - mono_ts.tv_nsec) / 1'000'000;
    chair_team = marca::team::ChairTeam::load(cfg, utc_offset_ms, error);
    if (chair_team == nullptr) return usage_error(error);
    mode_line = chair_team->banner();
  } else {
    mode_line =
        std::string(
            "mode joystick: the MARCA agents are not running; the joystick drives through the "
            "safety monitor (") +
        (cfg.mode_set ? "chosen by mode: joystick in " + config_path
                      : std::string("the built-in default: no configuration names mode: marca")) +
        ")";
  }
  if (check_config) {
    print_config(cfg, iface, port_fd);
    std::printf("%s\n", mode_line.c_str());
    std::printf("configuration ok\n");
    return kExitOk;
  }

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGHUP, &sa, nullptr);  // a dropped ssh session gets the graceful quick stop too

  // Under systemd (Type=notify): STATUS= lines, READY=1 after the bring-up,
  // WATCHDOG=1 from the feeder thread. Elsewhere every call is a no-op.
  static marca::controller::ServiceNotifier notifier;
  static marca::rt::WatchdogGate gate;  // the loop pets it; the feeder passes it on
  const std::string mode_word = cfg.mode == marca::controller::FirmwareMode::kMarca ? "marca" : "joystick";

  marca::hal::can::SocketCanPort port;
  marca::hal::can::SocketCanOptions opts{};
  opts.interface = iface;
  opts.fd = port_fd;
  if (!port.open(opts, error)) {
    std::fprintf(stderr, "marca-fw: cannot open the CAN bus: %s\n", error.c_str());
    (void)notifier.status("mode " + mode_word + ": cannot open the CAN bus: " + error);
    return kExitBringUp;
  }

  static marca::controller::BusRecorder recorder;  // its ring is large: not on the stack
  if (!recorder.open(candump_path, pcap_path, iface, error)) {
    std::fprintf(stderr, "marca-fw: %s\n", error.c_str());
    return kExitBringUp;
  }

  static marca::rt::MonotonicClock clock;
  static marca::hal::canhal::CanHal hal(port, clock, cfg.layout);
  if (recorder.recording()) hal.set_tap(&recorder);
  static marca::controller::Controller controller(hal, clock, cfg.controller, &gate);
  if (chair_team != nullptr) controller.set_planner(chair_team.get());
  recorder.set_safety_source(&controller);
  recorder.start(&hal);

  marca::rt::RtSetupConfig rt{};
  rt.fifo_priority = priority;
  rt.cpu = cpu;
  const marca::rt::RtSetupResult rt_result = marca::rt::apply_rt_setup(rt);
  std::printf("%s\n", marca::rt::format_rt_setup(rt_result).c_str());
  print_config(cfg, iface, port_fd);
  std::printf("%s\n", mode_line.c_str());
  std::fflush(stdout);

  // The bring-up (NMT, SDO configuration, drive enable) takes up to 10 s: the
  // start timeout is extended for it rather than the watchdog petted from here.
  (void)notifier.extend_timeout(15'000'000, "mode " + mode_word + ": bring-up (NMT, drive configuration)");
  const marca::hal::LifecycleResult started = controller.start();
  if (!started.ok) {
    std::fprintf(stderr, "marca-fw: bring-up failed: %.*s\n",
                 static_cast<int>(started.reason.size()), started.reason.data());
    (void)notifier.status("mode " + mode_word + ": bring-up failed: " + std::string(started.reason));
    (void)hal.deactivate();
    recorder.stop();
    print_counters(hal, controller, recorder, port);
    return kExitBringUp;
  }
  if (chair_team != nullptr && !chair_team->start_threads(acl_log_path, clock.now_ns(), error)) {
    std::fprintf(stderr, "marca-fw: %s\n", error.c_str());
    (void)controller.stop();
    recorder.stop();
    return kExitBringUp;
  }
  std::printf("marca-fw: %.*s; SIGTERM, SIGINT or SIGHUP stops\n",
              static_cast<int>(started.reason.size()), started.reason.data());
  (void)notifier.ready("mode " + mode_word + ": running (" + std::string(started.reason) + ")");
  // WATCHDOG=1 at half of WatchdogSec, only while the loop's supervision is OK
  // and its cycles advance (the gate counts its pets).
  const auto feed_every = std::chrono::milliseconds(
      notifier.watchdog_usec() > 0 ? std::max<std::uint64_t>(notifier.watchdog_usec() / 2000U, 20U) : 500U);
  marca::controller::WatchdogFeeder feeder(gate, feed_every, [] { (void)notifier.watchdog(); });
  if (notifier.enabled() && notifier.watchdog_usec() > 0) {
    feeder.start();
    std::printf("marca-fw: systemd watchdog fed every %lld ms while supervision is OK\n",
                static_cast<long long>(feed_every.count()));
  }
  std::fflush(stdout);

  const std::uint64_t cycles = controller.run(g_stop, max_cycles == 0 ? UINT64_MAX : max_cycles);
  if (chair_team != nullptr)
    chair_team->stop_threads();  // the loop has stopped: join the planner, log, saver

  feeder.stop();
  (void)notifier.stopping("mode " + mode_word + ": stopping (quick stop, drives disabled)");
  const marca::hal::LifecycleResult stopped = controller.stop();
  std::printf("marca-fw: %llu cycles; %.*s\n", static_cast<unsigned long long>(cycles),
              static_cast<int>(stopped.reason.size()), stopped.reason.data());
  recorder.stop();
  std::printf("marca-fw %.*s\n", static_cast<int>(marca::version::text().size()),
              marca::version::text().data());
  std::printf("%s\n", cfg.mode == marca::controller::FirmwareMode::kMarca ? "mode marca"
                                                                          : mode_line.c_str());
  std::printf("%s", marca::rt::format_text(controller.timing_report()).c_str());
  print_counters(hal, controller, recorder, port);
  if (chair_team != nullptr) std::printf("%s\n", chair_team->summary().c_str());
  port.close();
  return kExitOk;
}
