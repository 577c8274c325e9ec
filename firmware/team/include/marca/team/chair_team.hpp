// ChairTeam: the MARCA agents as marca-fw hosts them on the chair. It loads
// and checks the world files the configuration names (before the bus is
// touched), builds the Team for the configured chair, gives the Navigational
// Agent its Smart Selector (the rule, or a learnt table from the state
// directory), sits in the controller's agents slot, and owns the threads that
// serve the loop from outside it:
//
//   thread        priority                  what
//   loop          the executive's (config)  Team: agents, Sentry filter, prompts
//   planner       planner.priority/cpu      Team::step_planner every period_ms
//   log           normal                    the ACL tap -> acl.log, every 20 ms
//   saver         normal                    online learning: the table to disk
//
// None of them is waited for by the loop: the planner talks over the lanes,
// the log drains the tap rings, and the saver gets its table copied by the
// loop into a shadow learner through two flags (see save protocol in
// chair_team.cpp). Set-up allocates; after start_threads() the loop side
// does not.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "marca/agents/learning/slot.hpp"
#include "marca/controller/config_file.hpp"
#include "marca/team/team.hpp"
#include "marca/team/world_files.hpp"

namespace marca::team {

// The chair the agents drive: its wheels and its outline about the axle.
struct ChairShape {
  double wheel_radius_m{0.165};
  double track_m{0.56};
  double front_m{0.60};
  double rear_m{0.50};
  double width_m{0.70};
};
[[nodiscard]] ChairShape chair_shape(const controller::FirmwareConfig& cfg) noexcept;

// The team's configuration for that chair in that world (the Sentry's
// footprint and doors, the odometry, the critical doors of the O factor).
// marca-fw and the simulator host build it here, so they cannot disagree.
// `laser_stale_ms` is the one limit for a stale laser (the Sentry owns the
// check; the configuration's safety.laser_stale_ms).
[[nodiscard]] TeamConfig make_team_config(const ChairShape& chair,
                                          const agents::world::WorldModel& world,
                                          std::uint32_t laser_stale_ms);

// Empty when a map of width x height cells fits world.max_cells, else the numbers:
// "map 2400 x 2400 = 5.76 M cells (120 x 120 m) would need 76 MiB for the planner
// and the localiser; world.max_cells allows 4.19 M cells".
[[nodiscard]] std::string capacity_error(std::uint32_t width, std::uint32_t height,
                                         double resolution_m, std::size_t max_cells, double cell_m);

// Each counter has one writing thread; the saver's two may be read while it runs.
struct ChairTeamCounters {
  std::uint32_t episodes{0};            // loop: missions that ended (done, failed or cancelled)
  std::atomic<std::uint32_t> saves{0};  // saver (and stop_threads)
  std::atomic<std::uint32_t> save_failures{0};
  std::uint64_t acl_lines{0};  // log thread; read after stop_threads()
  std::uint64_t acl_write_errors{0};
};

class ChairTeam final : public controller::MotionPlanner {
 public:
  ChairTeam(const ChairTeam&) = delete;
  ChairTeam& operator=(const ChairTeam&) = delete;
  ~ChairTeam() override;

  // Loads and checks everything: world files (FILE:LINE errors), the map's
  // size against the team, the start place or pose, the learnt table. Null
  // with `error` set when the team cannot start (marca-fw exits 2).
  [[nodiscard]] static std::unique_ptr<ChairTeam> load(const controller::FirmwareConfig& cfg,
                                                       std::int64_t utc_offset_ms,
                                                       std::string& error);

  // After the controller started: the planner, log and saver threads.
  // acl_log empty = no log. False (and error) when a file cannot be opened.
  [[nodiscard]] bool start_threads(const std::string& acl_log, std::int64_t t0_ns,
                                   std::string& error);
  // After the loop stopped: joins them; online learning saves once more.
  void stop_threads();

  // What runs, for the start banner and the timing report (several lines).
  [[nodiscard]] const std::string& banner() const noexcept { return banner_; }
  [[nodiscard]] std::string summary() const;
  [[nodiscard]] Team& team() noexcept { return *team_; }
  // Any thread: save the learnt table soon (learning online). The loop copies
  // it into the shadow at its next cycle; the saver thread writes it.
  void request_save() noexcept { snapshot_wanted_.store(learning_, std::memory_order_release); }
  // The loop has copied a table the saver has not written yet.
  [[nodiscard]] bool save_pending() const noexcept {
    return snapshot_ready_.load(std::memory_order_acquire);
  }
  [[nodiscard]] bool learning_online() const noexcept { return learning_; }
  [[nodiscard]] const ChairTeamCounters& counters() const noexcept { return counters_; }

  // ---- controller::MotionPlanner (the loop thread)
  [[nodiscard]] bool plan(const controller::Pose2d& pose, const hal::SensorSnapshot& s,
                          std::int64_t now_ns, controller::Twist& out) noexcept override;
  [[nodiscard]] controller::FilterVerdict filter(const controller::Twist& wanted,
                                                 const hal::SensorSnapshot& s, std::int64_t now_ns,
                                                 bool stopped) noexcept override {
    return team_->filter(wanted, s, now_ns, stopped);
  }
  void emit(hal::ActuatorCommand& cmd) noexcept override { team_->emit(cmd); }
  [[nodiscard]] bool owns_laser_checks() const noexcept override {
    return team_->owns_laser_checks();
  }

 private:
  ChairTeam() = default;
  void planner_main();
  void log_main();
  void saver_main();
  void save_now();                // saver thread: shadow -> state_dir
  void note_episodes() noexcept;  // loop thread

  controller::FirmwareConfig cfg_{};
  std::unique_ptr<WorldFiles> world_;
  std::unique_ptr<Team> team_;
  // The learner the Navigational Agent uses (learning frozen/online) and its
  // shadow, which only the saver thread writes to disk.
  std::unique_ptr<agents::learning::LearnerSlot> learner_;
  std::unique_ptr<agents::learning::LearnerSlot> shadow_;
  bool learning_{false};
  std::string table_path_;
  std::string pose_path_;  // state_dir/last-pose; empty when the folder is not writable
  void save_pose(std::uint32_t& seen) noexcept;  // log thread
  std::string banner_;

  std::atomic<bool> stop_{false};
  std::atomic<bool> started_{false};
  std::thread planner_thread_;
  std::thread log_thread_;
  std::thread saver_thread_;
  std::FILE* acl_{nullptr};
  std::int64_t t0_ns_{0};

  // Save protocol: the saver sets snapshot_wanted_; the loop copies the
  // learner into the shadow and sets snapshot_ready_; the saver writes the
  // shadow and clears snapshot_ready_. Each side touches the shadow only
  // while the flags give it the shadow.
  std::atomic<bool> snapshot_wanted_{false};
  std::atomic<bool> snapshot_ready_{false};
  std::atomic<bool> episode_ended_{false};
  std::uint32_t episodes_seen_{0};  // loop thread
  ChairTeamCounters counters_{};
};

}  // namespace marca::team
