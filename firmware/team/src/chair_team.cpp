// ChairTeam: loading the chair's world, the team's set-up and the threads
// around the loop (see the header for the table of threads).
#include "marca/team/chair_team.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>

#include "marca/acl/codec.hpp"
#include "marca/agents/learning/nav.hpp"
#include "marca/rt/clock.hpp"
#include "marca/rt/rt_setup.hpp"

namespace marca::team {

namespace {

constexpr std::int64_t kMsNs = 1'000'000;

std::string pose_text(double x_m, double y_m, double theta_rad) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.2f, %.2f, %.2f)", x_m, y_m, theta_rad);
  return buf;
}

bool dir_writable(const std::string& dir) {
  struct stat st {};
  return ::stat(dir.c_str(), &st) == 0 && S_ISDIR(st.st_mode) &&
         ::access(dir.c_str(), W_OK | X_OK) == 0;
}

}  // namespace

ChairShape chair_shape(const controller::FirmwareConfig& cfg) noexcept {
  ChairShape c;
  c.wheel_radius_m = cfg.controller.geometry.wheel_radius_m;
  c.track_m = cfg.controller.geometry.track_m;
  c.front_m = cfg.chair.front_m;
  c.rear_m = cfg.chair.rear_m;
  c.width_m = cfg.chair.width_m;
  return c;
}

TeamConfig make_team_config(const ChairShape& chair, const agents::world::WorldModel& world,
                            std::uint32_t laser_stale_ms) {
  TeamConfig tc;
  tc.sentry.laser_stale_ns = static_cast<std::int64_t>(laser_stale_ms) * kMsNs;
  tc.nav.wheel_radius_m = chair.wheel_radius_m;
  tc.sentry.wheel_radius_m = chair.wheel_radius_m;
  tc.sentry.track_m = chair.track_m;
  tc.sentry.map = &world.grid;  // the rear swing of a turn is checked against the map
  // The Sentry guards the chair that is there, not the Footprint defaults
  // (0.80 / 0.30, a rear-wheel-drive chair).
  tc.sentry.footprint.front_m = chair.front_m;
  tc.planner.costmap.cell_m = controller::PlannerThreadConfig{}.cell_m;  // marca-fw: planner.cell_m
  tc.planner.costmap.footprint.front_m = chair.front_m;
  tc.planner.costmap.footprint.rear_m = chair.rear_m;
  tc.planner.costmap.footprint.half_width_m = chair.width_m / 2.0;
  tc.sentry.footprint.rear_m = chair.rear_m;
  tc.sentry.footprint.half_width_m = chair.width_m / 2.0;
  tc.world_modeller.odometry.wheel_radius_m = chair.wheel_radius_m;
  tc.world_modeller.odometry.track_m = chair.track_m;
  const agents::world::DoorTable& doors = world.doors;
  for (std::size_t d = 0; d < doors.size(); ++d) {
    const agents::world::Door* door = doors.get(static_cast<std::uint8_t>(d));
    if (tc.sentry.door_count < tc.sentry.doors.size()) {
      tc.sentry.doors[tc.sentry.door_count++] = {door->x0_m, door->y0_m, door->x1_m, door->y1_m};
    }
    if (door->critical && tc.factors.critical_door_count < tc.factors.critical_doors.size()) {
      tc.factors.critical_doors[tc.factors.critical_door_count++] = {{door->x0_m, door->y0_m},
                                                                     {door->x1_m, door->y1_m}};
    }
  }
  return tc;
}

std::string capacity_error(std::uint32_t width, std::uint32_t height, double resolution_m,
                           std::size_t max_cells, double cell_m) {
  const MapMemory m = map_memory(width, height, resolution_m, cell_m);
  if (m.map_cells <= max_cells) return {};
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "map %u x %u = %.2f M cells (%.0f x %.0f m) would need %.0f MiB for the planner "
                "and the localiser; world.max_cells allows %.2f M cells",
                width, height, static_cast<double>(m.map_cells) / 1e6, width * resolution_m,
                height * resolution_m, static_cast<double>(m.bytes) / (1024.0 * 1024.0),
                static_cast<double>(max_cells) / 1e6);
  return buf;
}

ChairTeam::~ChairTeam() {
  stop_threads();
}

std::unique_ptr<ChairTeam> ChairTeam::load(const controller::FirmwareConfig& cfg,
                                           std::int64_t utc_offset_ms, std::string& error) {
  std::unique_ptr<ChairTeam> ct(new ChairTeam());
  ct->cfg_ = cfg;
  const controller::WorldConfig& wc = cfg.world;
  ct->world_ = load_world_files(wc.map_path, wc.places_path, error);
  if (ct->world_ == nullptr) return nullptr;
  agents::world::WorldModel& w = ct->world_->model;
  if (std::string e = capacity_error(w.grid.width, w.grid.height, w.grid.resolution_m, wc.max_cells,
                                     cfg.planner.cell_m);
      !e.empty()) {
    error = wc.map_path + ": " + e;
    return nullptr;
  }
  // The start: a place of the places file, or a pose in the map frame.
  agents::world_modeller::Pose2 start{wc.start_x_m, wc.start_y_m, wc.start_theta_rad};
  std::string start_text;
  if (!wc.start_is_pose) {
    const agents::world::Place* p = nullptr;
    for (std::size_t i = 0; i < w.places.size() && p == nullptr; ++i) {
      const agents::world::Place* q = w.places.get(static_cast<std::uint8_t>(i));
      if (q != nullptr && q->name.view() == wc.start_place) p = q;
    }
    if (p == nullptr) {
      error = wc.where + ": world.start: no place \"" + wc.start_place + "\" in " + wc.places_path;
      return nullptr;
    }
    start = {p->x_m, p->y_m, p->theta_rad};
    start_text = "\"" + wc.start_place + "\" ";
  }
  start_text += pose_text(start.x_m, start.y_m, start.theta_rad);
  // A restart soon after the last saved pose starts there (a watchdog restart
  // mid-corridor), a cold start at world.start.
  const std::string state_dir = cfg.learning.state_dir;
  if (dir_writable(state_dir)) ct->pose_path_ = state_dir + "/last-pose";
  std::string resume_note;
  if (wc.resume_within_s > 0) {
    const std::string lp = state_dir + "/last-pose";
    struct stat st {};
    if (::stat(lp.c_str(), &st) == 0) {
      const double age_s = std::difftime(std::time(nullptr), st.st_mtime);
      double x = 0.0, y = 0.0, th = 0.0;
      std::ifstream in(lp);
      std::uint32_t c0 = 0, r0 = 0;
      if (age_s > static_cast<double>(wc.resume_within_s)) {
        resume_note = "  (" + lp + " is " + std::to_string(static_cast<long long>(age_s)) +
                      " s old, beyond world.resume_within_s: a cold start)\n";
      } else if (!(in >> x >> y >> th) || !std::isfinite(x) || !std::isfinite(y) ||
                 !std::isfinite(th) || !w.grid.to_cell(x, y, c0, r0) || w.grid.occupied(c0, r0)) {
        resume_note = "  (" + lp + " ignored: not a free pose on this map)\n";
      } else {
        start = {x, y, th};
        start_text = "the last pose " + pose_text(x, y, th) + ", saved " +
                     std::to_string(static_cast<long long>(age_s)) + " s ago in " + lp +
                     " (world.start is for a cold start)";
      }
    }
  }
  std::uint32_t col = 0;
  std::uint32_t row = 0;
  if (!w.grid.to_cell(start.x_m, start.y_m, col, row) || w.grid.occupied(col, row)) {
    error = wc.where + ": world.start " + start_text + " is inside a wall or off the map " +
            wc.map_path;
    return nullptr;
  }
  TeamConfig tc = make_team_config(chair_shape(cfg), w, cfg.controller.safety.laser_stale_ms);
  tc.utc_offset_ms = utc_offset_ms;
  tc.max_map_cells = wc.max_cells;
  tc.planner.costmap.cell_m = cfg.planner.cell_m;
  ct->team_ = Team::make(w, tc);
  if (const char* why = ct->team_->configure(start)) {
    error = std::string("the agents could not be set up: ") + why;
    return nullptr;
  }

  // The Smart Selector: the rule, or a table from the state directory.
  const controller::LearningConfig& lc = cfg.learning;
  std::string learn_text = "the intuitive rule (learning: rule)";
  if (lc.mode != controller::LearningMode::kRule) {
    ct->table_path_ = lc.state_dir + "/nav-q-learning";
    if (lc.mode == controller::LearningMode::kOnline && !dir_writable(lc.state_dir)) {
      error = "learning.state_dir " + lc.state_dir +
              " is not a writable directory (learning: online saves there)";
      return nullptr;
    }
    ct->learner_ = std::make_unique<agents::learning::LearnerSlot>();
    ct->shadow_ = std::make_unique<agents::learning::LearnerSlot>();
    agents::learning::TabularLearner& l = ct->learner_->learner();
    const agents::learning::PersistResult r = l.load(ct->table_path_);
    const bool online = lc.mode == controller::LearningMode::kOnline;
    if (!r.ok && !online) {
      // Frozen with no usable table: the rule drives, and we say so.
      learn_text = "the intuitive rule: learning frozen, but no valid table (" + r.message + ")";
      ct->learner_.reset();
      ct->shadow_.reset();
    } else {
      l.set_frozen(!online);
      ct->learning_ = online;
      ct->team_->navigational().set_selector(ct->learner_->selector());
      if (r.ok) {
        learn_text = std::string("Q-learning, ") + (online ? "online" : "frozen") + ", table " +
                     r.file + " (seq " + std::to_string(r.seq) + ")";
      } else {
        learn_text =
            "Q-learning, online, from the rule's prior (no valid table yet: " + r.message + ")";
      }
    }
  }
  const controller::PlannerThreadConfig& pt = cfg.planner;
  ct->banner_ =
      "mode marca: World Modeller, Agenda, Planner, Plan Sequencer, Navigational, Manipulation, "
      "Sentry\n";
  char grid[96];
  std::snprintf(grid, sizeof grid, " (%u x %u cells at %.3f m)", w.grid.width, w.grid.height,
                w.grid.resolution_m);
  ct->banner_ += "  map " + wc.map_path + grid + "\n";
  {
    const MapMemory mm =
        map_memory(w.grid.width, w.grid.height, w.grid.resolution_m, cfg.planner.cell_m);
    const agents::planner::PlanGridSize pg = ct->team_->planner().grid().plan_grid();
    char mem[200];
    std::snprintf(mem, sizeof mem,
                  "  costmap %u x %u cells at %.2f m; planner and localiser memory %.0f MiB "
                  "(world.max_cells %.2f M)\n",
                  pg.width, pg.height, w.grid.resolution_m * pg.factor,
                  static_cast<double>(mm.bytes) / (1024.0 * 1024.0),
                  static_cast<double>(wc.max_cells) / 1e6);
    ct->banner_ += mem;
  }
  ct->banner_ += "  places " + wc.places_path + " (" + std::to_string(w.places.size()) +
                 " places, " + std::to_string(w.doors.size()) + " doors)\n";
  ct->banner_ += "  start " + start_text + "\n" + resume_note;
  if (ct->pose_path_.empty())
    ct->banner_ += "  the last pose is not kept: " + state_dir + " is not a writable folder\n";
  ct->banner_ += "  planner thread: " +
                 (pt.fifo_priority > 0 ? "SCHED_FIFO " + std::to_string(pt.fifo_priority)
                                       : std::string("normal")) +
                 (pt.cpu >= 0 ? ", CPU " + std::to_string(pt.cpu) : std::string()) + ", every " +
                 std::to_string(pt.period_ms) + " ms\n";
  ct->banner_ += "  Navigational Smart Selector: " + learn_text + "\n";
  ct->banner_ +=
      "  laser freshness and contents: the Sentry (the safety monitor keeps device liveness)";
  return ct;
}

bool ChairTeam::start_threads(const std::string& acl_log, std::int64_t t0_ns, std::string& error) {
  t0_ns_ = t0_ns;
  if (!acl_log.empty()) {
    acl_ = std::fopen(acl_log.c_str(), "w");
    if (acl_ == nullptr) {
      error = acl_log + ": cannot write the ACL log: " + std::strerror(errno);
      return false;
    }
  }
  stop_.store(false, std::memory_order_release);
  planner_thread_ = std::thread([this] { planner_main(); });
  log_thread_ = std::thread([this] { log_main(); });
  if (learning_) saver_thread_ = std::thread([this] { saver_main(); });
  started_.store(true, std::memory_order_release);
  return true;
}

void ChairTeam::stop_threads() {
  if (!started_.exchange(false)) return;
  stop_.store(true, std::memory_order_release);
  if (planner_thread_.joinable()) planner_thread_.join();
  if (saver_thread_.joinable()) saver_thread_.join();
  if (log_thread_.joinable()) log_thread_.join();
  if (learning_) {
    // The loop has stopped: the learner is this thread's now.
    if (shadow_->learner().copy_persisted_from(learner_->learner())) save_now();
  }
  if (acl_ != nullptr) {
    std::fclose(acl_);
    acl_ = nullptr;
  }
}

void ChairTeam::planner_main() {
  rt::RtSetupConfig rc;
  rc.fifo_priority = cfg_.planner.fifo_priority;
  rc.cpu = cfg_.planner.cpu;
  rc.lock_memory = false;       // the loop's thread locked the process's memory already
  rc.zero_dma_latency = false;  // the loop's setup holds it for the process
  const rt::RtSetupResult r = rt::apply_rt_setup(rc);
  std::printf("planner thread: %s\n", rt::format_rt_setup(r).c_str());
  std::fflush(stdout);
  rt::MonotonicClock clock;
  const std::int64_t period = static_cast<std::int64_t>(cfg_.planner.period_ms) * kMsNs;
  std::int64_t next = clock.now_ns();
  while (!stop_.load(std::memory_order_acquire)) {
    next += period;
    (void)clock.sleep_until(next);
    team_->step_planner(clock.now_ns());
  }
}

void ChairTeam::log_main() {
  rt::MonotonicClock clock;
  acl::AclMessage m{};
  TeamBus& bus = team_->bus();
  bool last = false;
  std::uint32_t pose_seen = 0;
  std::int64_t next_pose_ns = clock.now_ns();
  while (true) {
    if (clock.now_ns() >= next_pose_ns) {
      next_pose_ns += 1000 * kMsNs;
      save_pose(pose_seen);
    }
    const bool stopping = stop_.load(std::memory_order_acquire);
    const double t_s = static_cast<double>(clock.now_ns() - t0_ns_) * 1e-9;
    for (acl::Lane lane = 0; lane < TeamBus::kLanes; ++lane) {
      while (bus.drain_tap(lane, m)) {
        if (acl_ == nullptr) continue;
        const std::string text = acl::to_string(m, bus.directory());
        if (std::fprintf(acl_, "%.3f %s\n", t_s, text.c_str()) < 0) {
          ++counters_.acl_write_errors;
        } else {
          ++counters_.acl_lines;
        }
      }
    }
    if (acl_ != nullptr) std::fflush(acl_);
    if (last) break;
    if (stopping) last = true;  // one more pass for what the loop sent last
    (void)clock.sleep_until(clock.now_ns() + 20 * kMsNs);
  }
}

void ChairTeam::save_pose(std::uint32_t& seen) noexcept {
  if (pose_path_.empty()) return;
  double x = 0.0, y = 0.0, th = 0.0;
  std::uint32_t seq = 0;
  if (!team_->status().pose.read(x, y, th, seq) || seq == seen) return;
  seen = seq;
  // tmp + rename: a crash mid-write leaves the previous pose, never half of one.
  const std::string tmp = pose_path_ + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (f == nullptr) return;
  const bool ok = std::fprintf(f, "%.4f %.4f %.5f\n", x, y, th) > 0;
  if (std::fclose(f) == 0 && ok) (void)std::rename(tmp.c_str(), pose_path_.c_str());
}

void ChairTeam::saver_main() {
  rt::MonotonicClock clock;
  const std::int64_t every =
      static_cast<std::int64_t>(cfg_.learning.save_every_min) * 60'000 * kMsNs;
  std::int64_t next_periodic = clock.now_ns() + every;
  while (!stop_.load(std::memory_order_acquire)) {
    (void)clock.sleep_until(clock.now_ns() + 100 * kMsNs);
    const std::int64_t now = clock.now_ns();
    if (snapshot_ready_.load(std::memory_order_acquire)) {
      save_now();
      snapshot_ready_.store(false, std::memory_order_release);
      continue;
    }
    if (episode_ended_.exchange(false, std::memory_order_acq_rel) || now >= next_periodic) {
      next_periodic = now + every;
      snapshot_wanted_.store(true, std::memory_order_release);
    }
  }
}

void ChairTeam::save_now() {
  const agents::learning::PersistResult r = shadow_->learner().save(table_path_);
  if (r.ok) {
    ++counters_.saves;
  } else {
    ++counters_.save_failures;
    std::fprintf(stderr, "marca-fw: learning: cannot save the table: %s\n", r.message.c_str());
  }
}

void ChairTeam::note_episodes() noexcept {
  const TeamStatus& st = team_->status();
  const std::uint32_t n = st.done.load(std::memory_order_relaxed) +
                          st.failed.load(std::memory_order_relaxed) +
                          st.cancelled.load(std::memory_order_relaxed);
  if (n != episodes_seen_) {
    episodes_seen_ = n;
    ++counters_.episodes;
    if (learning_) {
      learner_->learner().end_episode(0.0);
      episode_ended_.store(true, std::memory_order_release);
    }
  }
  if (learning_ && snapshot_wanted_.load(std::memory_order_acquire) &&
      !snapshot_ready_.load(std::memory_order_acquire)) {
    // A fixed-size copy (tables and a few scalars): no allocation, bounded.
    if (shadow_->learner().copy_persisted_from(learner_->learner())) {
      snapshot_wanted_.store(false, std::memory_order_relaxed);
      snapshot_ready_.store(true, std::memory_order_release);
    }
  }
}

bool ChairTeam::plan(const controller::Pose2d& pose, const hal::SensorSnapshot& s,
                     std::int64_t now_ns, controller::Twist& out) noexcept {
  const bool drive = team_->plan(pose, s, now_ns, out);
  note_episodes();
  return drive;
}

std::string ChairTeam::summary() const {
  const TeamCounters& c = team_->counters();
  char buf[512];
  std::snprintf(
      buf, sizeof buf,
      "team: %u user commands (%u refused), %u prompts, %u replies, %u plans' legs received, %u "
      "plans "
      "refused, %u steps without a leg, %u paths set, %u blocked cycles, %u Sentry reflex cycles\n"
      "ChairTeam: %u missions ended, %u table saves (%u failed), %llu acl.log lines (%llu write "
      "errors), "
      "%llu tap messages dropped",
      c.user_commands, c.user_commands_refused, c.prompts, c.replies, c.legs_received,
      c.plans_refused, c.steps_without_leg, c.paths_set, c.blocked_cycles, c.sentry_reflex_cycles,
      counters_.episodes, counters_.saves.load(), counters_.save_failures.load(),
      static_cast<unsigned long long>(counters_.acl_lines),
      static_cast<unsigned long long>(counters_.acl_write_errors),
      static_cast<unsigned long long>(team_->bus().tap_dropped()));
  return buf;
}

}  // namespace marca::team
