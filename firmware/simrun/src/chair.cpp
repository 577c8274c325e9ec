// `marca chair`: the simulator side on a real CAN interface (chair.hpp).
#include "marca/simrun/chair.hpp"

#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string_view>

#include "marca/hal/can/socketcan.hpp"
#include "marca/hal/canopen/protocol.hpp"
#include "marca/rt/clock.hpp"
#include "marca/simrun/gateway.hpp"
#include "marca/simrun/outputs.hpp"
#include "marca/simrun/sim_side.hpp"

namespace marca::simrun {

namespace fs = std::filesystem;

namespace {

constexpr std::int64_t kSlipNs = 100 * kMsNs;  // further behind than this: give the time up
constexpr const char* kWheelsHeader =
    "t_s,mono_s,left_rad_s,right_rad_s,left_state,right_state,controller_heartbeat_lost\n";
constexpr std::int64_t kFlushNs =
    100 * kMsNs;                        // the CSVs reach the disk this often (tests tail them)
constexpr double kStandingRadS = 0.05;  // with |v| < kStandstillMps: the chair stands

double clean(double v, double quantum) {
  return std::fabs(v) < quantum / 2.0 ? 0.0 : v;
}

class Chair {
 public:
  explicit Chair(const ChairOptions& o) : o_(o), progress_(!o.quiet && o.progress, "chair") {}

  ChairResult run() {
    ChairResult res;
    // The interface first: a missing or down bus is the usual mistake.
    InterfaceCheck ic;
    if (o_.port == nullptr) {
      ic = check_can_interface(o_.iface);
      if (!ic.ok) return fail(res, 1, "cannot open the CAN bus: " + o_.iface + ": " + ic.reason);
    } else {
      ic.ok = true;
      ic.fd = o_.port->fd_enabled();
      ic.mtu = ic.fd ? 72 : 16;
    }
    std::string err;
    if (!load(err)) return fail(res, 2, err);
    hal::can::SocketCanPort socket;
    hal::CanPort* port = o_.port;
    if (port == nullptr) {
      hal::can::SocketCanOptions so;
      so.interface = o_.iface;
      so.fd = ic.fd;
      if (!socket.open(so, err)) return fail(res, 1, "cannot open the CAN bus: " + err);
      ic.mtu = socket.mtu();
      port = &socket;
    }
    if (!open_outputs(res, err)) return fail(res, 1, err);
    const auto wall0 = std::chrono::steady_clock::now();
    loop(*port, ic);
    summary_.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    finish(res, ic, *port);
    return res;
  }

 private:
  static ChairResult& fail(ChairResult& res, int code, std::string why) {
    res.exit_code = code;
    res.error = std::move(why);
    return res;
  }

  bool load(std::string& err) {
    MissionOptions mo;
    mo.scenario_path = o_.scenario_path;
    mo.map_path = o_.map_path;
    mo.places_path = o_.places_path;
    mo.start = o_.start;
    mo.goal = o_.goal;
    mo.seed = o_.seed;
    mo.duration_s = o_.duration_s;
    if (!load_inputs(mo, in_, err)) return false;
    for (const sim::FaultInjection& f : in_.scenario.faults) {
      if (f.kind == sim::FaultKind::kControllerFreeze) {
        err =
            in_.scenario.file + ":" + std::to_string(f.line) +
            ": a controller_freeze fault cannot be injected by marca chair: the controller is "
            "another "
            "process here (freeze it from the test: kill -STOP <pid of marca-fw>, then kill -CONT)";
        return false;
      }
    }
    if (!(o_.linger_s >= 0.0) || o_.linger_s > 86400.0) {
      err = "--linger must be in [0, 86400] s";
      return false;
    }
    return true;
  }

  bool open_outputs(ChairResult& res, std::string& err) {
    const sim::Scenario& sc = in_.scenario;
    res.out_dir = o_.out_dir.empty() ? "out/chair-" + sc.name : o_.out_dir;
    std::error_code ec;
    fs::create_directories(res.out_dir, ec);
    if (ec) {
      err = "cannot create " + res.out_dir + ": " + ec.message();
      return false;
    }
    traj_.open(res.out_dir + "/trajectory.csv");
    wheels_.open(res.out_dir + "/wheels.csv");
    if (!traj_ || !wheels_) {
      err = "cannot write into " + res.out_dir;
      return false;
    }
    traj_ << kTrajectoryHeader;
    wheels_ << kWheelsHeader;
    if (!capture_.open(o_.pcap_path, o_.candump_path, err, o_.iface.empty() ? "vcan0" : o_.iface))
      return false;
    FaultBook::add_records(sc.faults, summary_.faults);
    summary_.scenario = sc.name;
    summary_.goal = sc.goal;
    summary_.seed = sc.seed;
    summary_.mode = "chair";
    return true;
  }

  // The scripted command that names the goal: arrival counts once the person said it.
  void find_goal_command() {
    goal_command_ = -1;
    const auto goal = sim::human::place_index(in_.places, in_.scenario.goal);
    if (!goal) return;
    const auto& cmds = sim_->person.config().commands;
    for (std::size_t i = 0; i < cmds.size(); ++i) {
      if (cmds[i].kind == hal::hmi::UserCommandKind::kGoTo && cmds[i].place == *goal) {
        goal_command_ = static_cast<long>(i);
      }
    }
  }

  // The person's newest spoken command is a stop or a cancel.
  [[nodiscard]] const char* person_halted() const {
    const auto& cmds = sim_->person.config().commands;
    const std::uint32_t said = sim_->person.counters().commands_sent;
    if (said == 0 || said > cmds.size()) return nullptr;
    switch (cmds[said - 1].kind) {
      case hal::hmi::UserCommandKind::kStop:
        return "stopped by the person";
      case hal::hmi::UserCommandKind::kCancel:
        return "cancelled by the person";
      default:
        return nullptr;
    }
  }

  const char* skill_now(bool drives_stopped) const {
    const hal::JoystickState& js = sim_->devices.user_input().joystick();
    const sim::Twist tw = sim_->world.twist();
    if (drives_stopped) return "stopped";
    if (std::hypot(static_cast<double>(js.x), static_cast<double>(js.y)) > 0.05) return "joystick";
    if (std::fabs(tw.vx_mps) >= kStandstillMps || std::fabs(tw.wz_rad_s) >= kStandingRadS)
      return "driving";
    return "idle";
  }

  void write_row(std::string_view skill) {
    char b[256];
    const std::size_t n = format_trajectory_row(
        sim_->row(to_s(sim_->now_ns), skill, sim_->last_scan_min_range_m()), b, sizeof b);
    traj_.write(b, static_cast<std::streamsize>(n));
  }

  // mono_ns: CLOCK_MONOTONIC of this step (a test stamps its signals with the same clock).
  void write_wheels(bool heartbeat_lost, std::int64_t mono_ns) {
    namespace cia = hal::canopen::cia402;
    char b[192];
    const int n = std::snprintf(
        b, sizeof b, "%.3f,%.6f,%.4f,%.4f,%s,%s,%d\n", to_s(sim_->now_ns), to_s(mono_ns),
        clean(sim_->world.wheel_state(0).velocity_rad_s, 1e-4),
        clean(sim_->world.wheel_state(1).velocity_rad_s, 1e-4),
        cia::power_state_name(sim_->devices.left().power_state()),
        cia::power_state_name(sim_->devices.right().power_state()), heartbeat_lost ? 1 : 0);
    if (n > 0)
      wheels_.write(b, std::min<std::streamsize>(n, static_cast<std::streamsize>(sizeof b - 1)));
  }

  [[nodiscard]] bool stop_requested() const {
    return o_.stop != nullptr && o_.stop->load(std::memory_order_relaxed);
  }

  // A line on stderr (not with --quiet), below the progress line.
  void say(const char* text) {
    if (o_.quiet) return;
    progress_.break_line();
    std::fprintf(stderr, "marca chair: %s\n", text);
  }

  void loop(hal::CanPort& port, const InterfaceCheck& ic) {
    SimSideOptions so;
    so.classic_laser = !ic.fd;
    sim_ = std::make_unique<SimSide>(in_, in_.scenario.seed, so);
    sim_->person_active = false;  // the person starts with the mission (start_person)
    find_goal_command();
    CanGateway gw(port, *sim_->controller_node);
    stats_ = std::make_unique<BusStats>(o_.controller_id, to_ns(o_.heartbeat_timeout_s));
    FrameRecorder* rec = capture_.active() ? &capture_ : nullptr;
    if (!o_.quiet) {
      std::fprintf(
          stderr,
          "marca chair: %s (%s, MTU %d): the chair is on the bus; waiting for the controller "
          "(marca-fw --iface %s%s)\n",
          o_.iface.c_str(), ic.fd ? "CAN FD" : "classic CAN", ic.mtu, o_.iface.c_str(),
          ic.fd ? "" : " --classic");
      if (!ic.fd)
        std::fprintf(stderr,
                     "marca chair: classic CAN: the laser uses its classic profile (136 beams)\n");
    }
    const double duration_s = in_.scenario.duration_s;
    std::int64_t end_ns = to_ns(duration_s);  // until the mission starts: from the chair's start
    const std::int64_t row_ns = std::max<std::int64_t>(kMsNs, to_ns(o_.trajectory_period_s));
    const std::int64_t wheels_ns = std::max<std::int64_t>(kMsNs, to_ns(o_.wheels_period_s));
    std::int64_t next_row_ns = row_ns;
    std::int64_t next_wheels_ns = wheels_ns;
    rt::MonotonicClock clock;
    std::int64_t next = clock.now_ns();
    write_row("stopped");
    write_wheels(false, next);
    traj_.flush();
    wheels_.flush();
    std::int64_t next_flush_ns = kFlushNs;
    char line[256];
    bool fd_warned = false;
    bool hb_was_lost = false;
    std::int64_t arrived_since = 0;
    std::int64_t halted_since = 0;
    std::int64_t linger_end = -1;
    std::int64_t mono = next;
    while (true) {
      next += kMsNs;
      if (clock.now_ns() < next) (void)clock.sleep_until(next);
      mono = clock.now_ns();
      const std::int64_t late = mono - next;
      if (late > kMsNs) {
        ++late_steps_;
        max_late_ns_ = std::max(max_late_ns_, late);
        if (late > kSlipNs) {
          ++slips_;
          next += late;  // the world cannot catch up: it runs on from now
        }
      }
      // The faults this step applies find the drives as they were before it.
      if (t0_ns_ >= 0)
        book_.arm(to_s(sim_->now_ns + kMsNs - t0_ns_), CtlView{}, *sim_, summary_.faults);
      sim_->step_ms();
      (void)gw.pump(sim_->now_ns, rec, stats_.get());
      const std::int64_t now = sim_->now_ns;
      if (!fd_warned && gw.counters().fd_dropped > 0) {
        fd_warned = true;
        std::snprintf(line, sizeof line,
                      "warning at %.3f s: %s is classic CAN: the devices' CAN FD frames are "
                      "dropped (counted in "
                      "bus.json)",
                      to_s(now), o_.iface.c_str());
        say(line);
      }
      if (stats_->heartbeat_lost() != hb_was_lost) {
        hb_was_lost = stats_->heartbeat_lost();
        if (hb_was_lost) {
          std::snprintf(line, sizeof line, "the controller's heartbeat (0x%03X) was lost at %.3f s",
                        static_cast<unsigned>(stats_->heartbeat_id()), to_s(now));
          say(line);
        }
      }
      const bool drives_stopped = drive_stopped_itself(sim_->devices);
      if (t0_ns_ < 0 && !drives_stopped) {
        // The controller brought the chair up: the mission starts.
        t0_ns_ = now;
        sim_->start_person(t0_ns_);
        sim_->schedule_faults(in_.scenario.faults, t0_ns_);
        end_ns = t0_ns_ + to_ns(duration_s);
        std::snprintf(line, sizeof line,
                      "mission start at %.3f s: both drives are in Operation enabled", to_s(now));
        say(line);
      }
      if (t0_ns_ >= 0) book_.observe(to_s(now - t0_ns_), CtlView{}, *sim_, summary_.faults);
      const char* skill = skill_now(drives_stopped);
      add_skill_time(summary_, skill, 0.001);
      if (now >= next_row_ns) {
        write_row(skill);
        next_row_ns += row_ns;
      }
      if (now >= next_wheels_ns) {
        write_wheels(stats_->heartbeat_lost(), mono);
        next_wheels_ns += wheels_ns;
      }
      if (now >= next_flush_ns) {
        traj_.flush();
        wheels_.flush();
        next_flush_ns += kFlushNs;
      }
      if (progress_.due(to_s(now))) {
        char extra[160];
        std::snprintf(
            extra, sizeof extra, " drives=%s controller=%s frames/s=%llu",
            drives_stopped ? "stopped" : "enabled",
            stats_->heartbeat_lost() ? "lost" : (stats_->heartbeat_seen() ? "seen" : "absent"),
            static_cast<unsigned long long>(stats_->last_second_frames()));
        progress_.update(to_s(now), to_s(end_ns), *sim_, extra);
      }
      // ---- the end
      if (stop_requested()) {
        if (summary_.stop_reason.empty()) summary_.stop_reason = "interrupted (SIGINT or SIGTERM)";
        break;
      }
      if (linger_end >= 0) {
        if (now >= linger_end) break;
        continue;
      }
      const sim::Twist tw = sim_->world.twist();
      const bool still =
          std::fabs(tw.vx_mps) < kStandstillMps && std::fabs(tw.wz_rad_s) < kStandingRadS;
      const bool goal_said =
          goal_command_ >= 0 &&
          static_cast<long>(sim_->person.counters().commands_sent) > goal_command_;
      if (t0_ns_ >= 0 && goal_said) {
        double d = 0.0;
        double tol = 0.0;
        goal_distance(in_, sim_->world.pose(), d, tol);
        if (d <= tol && still) {
          if (arrived_since == 0) arrived_since = now;
          if (now - arrived_since >= to_ns(o_.settle_s)) {
            summary_.arrived = true;
            summary_.stop_reason = "arrived";
            if (!end_or_linger(now, linger_end)) break;
            continue;
          }
        } else {
          arrived_since = 0;
        }
      }
      if (const char* why = t0_ns_ >= 0 ? person_halted() : nullptr; why != nullptr && still) {
        if (halted_since == 0) halted_since = now;
        if (now - halted_since >= to_ns(o_.halted_end_s)) {
          summary_.stop_reason = why;
          if (!end_or_linger(now, linger_end)) break;
          continue;
        }
      } else {
        halted_since = 0;
      }
      if (now >= end_ns) {
        summary_.stop_reason =
            t0_ns_ >= 0 ? "duration" : "no controller: the drives were never enabled";
        break;
      }
    }
    progress_.end();
    write_row("end");
    write_wheels(stats_->heartbeat_lost(), clock.now_ns());
    gateway_ = gw.counters();
    node_overflow_ = sim_->controller_node->counters().rx_overflow;
  }

  // After arrival or the person's halt: linger (true: go on) or end.
  bool end_or_linger(std::int64_t now, std::int64_t& linger_end) {
    if (o_.linger_s <= 0.0) return false;
    linger_end = now + to_ns(o_.linger_s);
    char line[192];
    std::snprintf(line, sizeof line, "%s at %.3f s; the world runs on for %.1f s (--linger)",
                  summary_.stop_reason.c_str(), to_s(now), o_.linger_s);
    say(line);
    return true;
  }

  void finish(ChairResult& res, const InterfaceCheck& ic, hal::CanPort& port) {
    const std::int64_t end_ns = sim_->now_ns;
    book_.finish(summary_.faults);
    fill_world_summary(*sim_, 0, end_ns, summary_);
    if (summary_.stop_reason.empty()) summary_.stop_reason = "duration";
    if (!summary_.arrived && !in_.scenario.goal.empty()) {
      const sim::DistanceField field(in_.map.grid);
      summary_.remaining_route_m = route_left(in_, field, {summary_.final_x_m, summary_.final_y_m});
    }
    BusReport br;
    br.interface = o_.iface;
    br.fd = ic.fd;
    br.mtu = ic.mtu;
    br.duration_s = to_s(end_ns);
    br.mission_start_s = t0_ns_ >= 0 ? to_s(t0_ns_) : -1.0;
    br.gateway = gateway_;
    br.interface_counters = port.counters();
    br.node_overflow = node_overflow_;
    br.late_steps = late_steps_;
    br.max_late_ms = static_cast<double>(max_late_ns_) * 1e-6;
    br.slips = slips_;
    {
      nlohmann::ordered_json c;
      c["interface"] = o_.iface;
      c["fd"] = ic.fd;
      c["mission_start_s"] = t0_ns_ >= 0
                                 ? nlohmann::ordered_json(std::round(to_s(t0_ns_) * 1e3) / 1e3)
                                 : nlohmann::ordered_json();
      c["linger_s"] = o_.linger_s;
      c["controller_heartbeat"] = {{"seen", stats_->heartbeats()},
                                   {"losses", stats_->heartbeat_losses()},
                                   {"lost_at_end", stats_->heartbeat_lost()}};
      c["frames"] = stats_->frames();
      c["dropped"] = gateway_.dropped() + node_overflow_;
      summary_.chair_json = c.dump();
    }
    traj_.close();
    wheels_.close();
    {
      std::ofstream js(res.out_dir + "/summary.json");
      js << format_summary_json(summary_);
    }
    {
      std::ofstream bj(res.out_dir + "/bus.json");
      bj << format_bus_json(br, *stats_);
    }
    if (o_.plot) render_trajectory(in_, summary_, res.out_dir, o_.quiet, "marca chair");
    res.bus_text = format_bus_text(br, *stats_);
    res.summary = summary_;
  }

  const ChairOptions& o_;
  Inputs in_;
  std::unique_ptr<SimSide> sim_;
  std::unique_ptr<BusStats> stats_;
  MissionSummary summary_;
  FaultBook book_;
  Progress progress_;
  CaptureSink capture_;
  std::ofstream traj_;
  std::ofstream wheels_;
  std::int64_t t0_ns_{-1};
  long goal_command_{-1};
  GatewayCounters gateway_{};
  std::uint64_t node_overflow_{0};
  std::uint64_t late_steps_{0};
  std::int64_t max_late_ns_{0};
  std::uint64_t slips_{0};
};

}  // namespace

InterfaceCheck check_can_interface(const std::string& name) {
  InterfaceCheck c;
  if (name.empty() || name.size() >= IFNAMSIZ) {
    c.reason = "not a valid interface name (1.." + std::to_string(IFNAMSIZ - 1) + " characters)";
    return c;
  }
  if (if_nametoindex(name.c_str()) == 0) {
    c.reason = "no such interface (a virtual bus: ip link add dev " + name +
               " type vcan && ip link set " + name + " up)";
    return c;
  }
  int s = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (s < 0) s = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (s < 0) {
    c.reason = std::string("cannot query the interface: ") + std::strerror(errno);
    return c;
  }
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, name.c_str(), name.size() + 1);
  if (::ioctl(s, SIOCGIFFLAGS, &ifr) < 0) {
    c.reason = std::string("cannot read the interface's flags: ") + std::strerror(errno);
    ::close(s);
    return c;
  }
  if ((ifr.ifr_flags & IFF_UP) == 0) {
    c.reason = "the interface is down (ip link set " + name + " up)";
    ::close(s);
    return c;
  }
  if (::ioctl(s, SIOCGIFMTU, &ifr) < 0) {
    c.reason = std::string("cannot read the interface's MTU: ") + std::strerror(errno);
    ::close(s);
    return c;
  }
  ::close(s);
  c.mtu = ifr.ifr_mtu;
  c.fd = c.mtu >= 72;  // CANFD_MTU
  c.ok = true;
  return c;
}

ChairResult run_chair(const ChairOptions& options) {
  try {
    Chair c(options);
    return c.run();
  } catch (const std::exception& e) {
    ChairResult res;
    res.exit_code = 1;
    res.error = std::string("the chair failed: ") + e.what();
    return res;
  }
}

bool parse_pose(const std::string& text, sim::Pose2& out, std::string& why) {
  double v[3] = {0.0, 0.0, 0.0};
  const char* p = text.c_str();
  for (int i = 0; i < 3; ++i) {
    char* end = nullptr;
    v[i] = std::strtod(p, &end);
    if (end == p) {
      why = "--start \"" + text + "\": expected X,Y,THETA (metres, metres, radians)";
      return false;
    }
    p = end;
    if (i < 2) {
      if (*p != ',') {
        why = "--start \"" + text + "\": expected X,Y,THETA (metres, metres, radians)";
        return false;
      }
      ++p;
    }
  }
  if (*p != '\0') {
    why = "--start \"" + text + "\": trailing characters after THETA";
    return false;
  }
  out = {v[0], v[1], v[2]};
  return true;
}

}  // namespace marca::simrun
