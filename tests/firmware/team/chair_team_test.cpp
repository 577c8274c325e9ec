// The MARCA team as marca-fw hosts it (team::ChairTeam) on the lab world:
// the learnt table on the chair (frozen, online, missing, corrupt, an
// unwritable state folder), the save protocol without allocation on the loop,
// and the plan's grid legs reaching the Navigational Agent.
#include "marca/team/chair_team.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>
#include <utime.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "../../support/alloc_counter.hpp"
#include "marca/maps/map.hpp"

namespace {

namespace fs = std::filesystem;
using marca::controller::FirmwareConfig;
using marca::controller::LearningMode;

FirmwareConfig lab_config() {
  FirmwareConfig c;
  c.mode = marca::controller::FirmwareMode::kMarca;
  c.world.map_path = std::string(MARCA_SOURCE_DIR) + "/sim/worlds/lab/lab.yaml";
  c.world.places_path = std::string(MARCA_SOURCE_DIR) + "/sim/worlds/lab/places.yaml";
  c.world.start_place = "lab";
  c.world.where = "test.yaml:1:1";
  return c;
}

FirmwareConfig learning_config(LearningMode mode, const std::string& state_dir) {
  FirmwareConfig c = lab_config();
  c.learning.mode = mode;
  c.learning.state_dir = state_dir;
  return c;
}

class StateDir {
 public:
  StateDir() {
    const auto* t = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("marca_chair_team_" + std::string(t->name()) + "_" + std::to_string(getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~StateDir() { fs::remove_all(path_); }
  [[nodiscard]] std::string str() const { return path_.string(); }

 private:
  fs::path path_;
};

TEST(ChairTeam, RuleModeUsesTheIntuitiveRuleAndSaysSo) {
  std::string error;
  auto ct = marca::team::ChairTeam::load(lab_config(), 0, error);
  ASSERT_NE(ct, nullptr) << error;
  EXPECT_NE(ct->banner().find("Navigational Smart Selector: the intuitive rule (learning: rule)"),
            std::string::npos)
      << ct->banner();
  EXPECT_FALSE(ct->learning_online());
}

TEST(ChairTeam, FrozenWithNoTableIsReportedAndTheRuleDrives) {
  StateDir dir;
  FirmwareConfig c = learning_config(LearningMode::kFrozen, dir.str());
  std::string error;
  auto ct = marca::team::ChairTeam::load(c, 0, error);
  ASSERT_NE(ct, nullptr) << error;
  EXPECT_NE(ct->banner().find("the intuitive rule: learning frozen, but no valid table"),
            std::string::npos)
      << ct->banner();
  EXPECT_NE(ct->banner().find(dir.str() + "/nav-q-learning"), std::string::npos) << ct->banner();
}

TEST(ChairTeam, ACorruptTableIsReportedNeverLoaded) {
  StateDir dir;
  std::ofstream(dir.str() + "/nav-q-learning.a", std::ios::binary) << "MARCA? not a table";
  FirmwareConfig c = learning_config(LearningMode::kFrozen, dir.str());
  std::string error;
  auto ct = marca::team::ChairTeam::load(c, 0, error);
  ASSERT_NE(ct, nullptr) << error;
  EXPECT_NE(ct->banner().find("no valid table"), std::string::npos) << ct->banner();
}

TEST(ChairTeam, OnlineNeedsAWritableStateFolder) {
  FirmwareConfig c = learning_config(LearningMode::kOnline, "/nonexistent/marca-state");
  std::string error;
  EXPECT_EQ(marca::team::ChairTeam::load(c, 0, error), nullptr);
  EXPECT_NE(error.find("learning.state_dir /nonexistent/marca-state is not a writable directory"),
            std::string::npos)
      << error;
}

TEST(ChairTeam, OnlineLearningSavesThroughTheShadowWithoutAllocatingOnTheLoop) {
  StateDir dir;
  FirmwareConfig c = learning_config(LearningMode::kOnline, dir.str());
  std::string error;
  auto ct = marca::team::ChairTeam::load(c, 0, error);
  ASSERT_NE(ct, nullptr) << error;
  ASSERT_TRUE(ct->learning_online());
  EXPECT_NE(ct->banner().find("Q-learning, online, from the rule's prior"), std::string::npos)
      << ct->banner();
  marca::hal::SensorSnapshot s{};
  marca::controller::Twist out{};
  std::int64_t now = 0;
  for (int i = 0; i < 10; ++i, now += 10'000'000) (void)ct->plan({}, s, now, out);
  // The loop's side of a save: one fixed-size copy into the shadow, no heap.
  ct->request_save();
  const alloc_count::Counts before = alloc_count::snapshot();
  for (int i = 0; i < 100; ++i, now += 10'000'000) (void)ct->plan({}, s, now, out);
  const alloc_count::Counts d = alloc_count::snapshot() - before;
  EXPECT_EQ(d.allocs, 0U);
  EXPECT_EQ(d.news, 0U);
  EXPECT_TRUE(ct->save_pending());
  // The saver thread writes it.
  ASSERT_TRUE(ct->start_threads("", 0, error)) << error;
  for (int i = 0; i < 100 && ct->counters().saves.load() == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(ct->counters().saves.load(), 1U);
  ct->stop_threads();  // and once more at shutdown
  EXPECT_EQ(ct->counters().saves.load(), 2U);
  EXPECT_TRUE(fs::exists(dir.str() + "/nav-q-learning.a"));
  EXPECT_TRUE(fs::exists(dir.str() + "/nav-q-learning.b"));
  // The next start finds the table and keeps learning from it.
  auto again = marca::team::ChairTeam::load(c, 0, error);
  ASSERT_NE(again, nullptr) << error;
  EXPECT_NE(again->banner().find("Q-learning, online, table " + dir.str() + "/nav-q-learning."),
            std::string::npos)
      << again->banner();
  // And a frozen chair reads the same table.
  c.learning.mode = LearningMode::kFrozen;
  auto frozen = marca::team::ChairTeam::load(c, 0, error);
  ASSERT_NE(frozen, nullptr) << error;
  EXPECT_NE(frozen->banner().find("Q-learning, frozen, table"), std::string::npos)
      << frozen->banner();
  EXPECT_FALSE(frozen->learning_online());
}

// What a standing chair at the lab's start sees: a scan cast on the map from
// the laser (0.45 m ahead of the axle), drives enabled, every device alive.
marca::hal::SensorSnapshot standing_at_the_start(std::uint32_t seq, std::int64_t now_ns) {
  static const auto map =
      marca::maps::load_map(std::string(MARCA_SOURCE_DIR) + "/sim/worlds/lab/lab.yaml");
  marca::hal::SensorSnapshot s{};
  s.bus_ok = true;
  s.drives_trusted = true;
  s.alive.fill(true);
  for (auto& w : s.wheels) w.state = marca::hal::DriveState::kOperationEnabled;
  marca::hal::LaserScan& l = s.laser;
  l.seq = seq;
  l.stamp_ns = now_ns;
  l.beam_count = 136;
  l.angle_min_rad = static_cast<float>(-135.0 * M_PI / 180.0);
  l.angle_increment_rad = static_cast<float>(2.0 * M_PI / 180.0);
  l.range_max_m = 20.0f;
  for (std::size_t i = 0; i < l.beam_count; ++i) {
    const double a = static_cast<double>(l.angle_min_rad) +
                     static_cast<double>(i) * static_cast<double>(l.angle_increment_rad);
    l.ranges_m[i] = static_cast<float>(marca::maps::cast_ray_grid(map->grid, {8.45, 8.0}, a, 20.0));
  }
  s.battery.state_of_charge_pct = 85.0f;
  s.battery.voltage_v = 25.0f;
  return s;
}

TEST(ChairTeam, EveryGoToStepOfThePlanGetsItsGridLeg) {
  std::string error;
  auto ct = marca::team::ChairTeam::load(lab_config(), 0, error);
  ASSERT_NE(ct, nullptr) << error;
  marca::team::Team& tm = ct->team();
  marca::controller::Twist out{};
  std::int64_t now = 0;
  // A second of standing first: the World Modeller localises on the scans.
  for (int i = 0; i < 100; ++i, now += 10'000'000) {
    (void)ct->plan(
        {}, standing_at_the_start(static_cast<std::uint32_t>(i / 10 + 1), now - now % 100'000'000),
        now, out);
    tm.step_planner(now);
  }
  ASSERT_EQ(tm.user_go_to("Ana's office"), marca::agents::agenda::CommandResult::kAccepted);
  // The planner lane steps between cycles here; its legs go out before its
  // request to the Plan Sequencer, whatever the interleaving.
  for (int i = 0; i < 300 && tm.counters().paths_set == 0; ++i, now += 10'000'000) {
    (void)ct->plan(
        {}, standing_at_the_start(static_cast<std::uint32_t>(i / 10 + 11), now - now % 100'000'000),
        now, out);
    tm.step_planner(now);
  }
  EXPECT_GE(tm.counters().legs_received, 1U)
      << "planner stage " << static_cast<int>(tm.planner().stage()) << ", plans "
      << tm.planner().planner_counters().plans_made << ", failures "
      << tm.planner().planner_counters().failures << " (" << tm.planner().last_failure()
      << "), agenda busy " << tm.agenda().busy() << ", user commands "
      << tm.counters().user_commands;
  EXPECT_EQ(tm.counters().paths_set, 1U);
  EXPECT_EQ(tm.counters().steps_without_leg, 0U);
  EXPECT_EQ(tm.counters().plans_refused, 0U);
}

TEST(ChairTeam, ARestartSoonAfterTheLastSavedPoseStartsThereAndAColdStartAtWorldStart) {
  StateDir dir;
  FirmwareConfig c = lab_config();
  c.learning.state_dir = dir.str();
  const std::string lp = dir.str() + "/last-pose";
  std::string error;
  {
    std::ofstream(lp) << "14.0000 11.0000 1.57080\n";  // corridor-1
    auto ct = marca::team::ChairTeam::load(c, 0, error);
    ASSERT_NE(ct, nullptr) << error;
    EXPECT_NE(ct->banner().find("start the last pose (14.00, 11.00, 1.57)"), std::string::npos)
        << ct->banner();
  }
  {
    utimbuf old{};
    old.actime = old.modtime =
        ::time(nullptr) - 3600;  // an hour ago: the chair may have been moved since
    ASSERT_EQ(::utime(lp.c_str(), &old), 0);
    auto ct = marca::team::ChairTeam::load(c, 0, error);
    ASSERT_NE(ct, nullptr) << error;
    EXPECT_NE(ct->banner().find("start \"lab\" (8.00, 8.00, 0.00)"), std::string::npos)
        << ct->banner();
    EXPECT_NE(ct->banner().find("beyond world.resume_within_s: a cold start"), std::string::npos)
        << ct->banner();
  }
  {
    std::ofstream(lp) << "0.05 0.05 0\n";  // in the outer wall
    auto ct = marca::team::ChairTeam::load(c, 0, error);
    ASSERT_NE(ct, nullptr) << error;
    EXPECT_NE(ct->banner().find("ignored: not a free pose on this map"), std::string::npos)
        << ct->banner();
  }
  {
    std::ofstream(lp) << "14.0 11.0 0\n";
    c.world.resume_within_s = 0;  // never resume
    auto ct = marca::team::ChairTeam::load(c, 0, error);
    ASSERT_NE(ct, nullptr) << error;
    EXPECT_NE(ct->banner().find("start \"lab\""), std::string::npos) << ct->banner();
  }
}

TEST(ChairTeam, TheLogThreadKeepsTheLocalisedPoseInTheStateFolder) {
  StateDir dir;
  FirmwareConfig c = lab_config();
  c.learning.state_dir = dir.str();
  std::string error;
  auto ct = marca::team::ChairTeam::load(c, 0, error);
  ASSERT_NE(ct, nullptr) << error;
  ASSERT_TRUE(ct->start_threads("", 0, error)) << error;
  marca::controller::Twist out{};
  std::int64_t now = 0;
  const std::string lp = dir.str() + "/last-pose";
  for (int i = 0; i < 400 && !fs::exists(lp); ++i, now += 10'000'000) {
    (void)ct->plan(
        {}, standing_at_the_start(static_cast<std::uint32_t>(i / 10 + 1), now - now % 100'000'000),
        now, out);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ct->stop_threads();
  ASSERT_TRUE(fs::exists(lp));
  double x = 0.0, y = 0.0, th = 0.0;
  std::ifstream(lp) >> x >> y >> th;
  EXPECT_NEAR(x, 8.0, 0.3);
  EXPECT_NEAR(y, 8.0, 0.3);
}

// The Sentry owns the laser checks in mode marca: before the first scan the
// chair is held (a reflex stop) but nothing latches until 2 s pass without
// one; once scans came, a stale laser latches after the configured limit.
TEST(ChairTeam, TheSentrysLaserLatchWaitsForTheFirstScanAndThenTheStaleLimit) {
  std::string error;
  auto ct = marca::team::ChairTeam::load(lab_config(), 0, error);
  ASSERT_NE(ct, nullptr) << error;
  EXPECT_TRUE(ct->owns_laser_checks());
  marca::hal::SensorSnapshot none = standing_at_the_start(0, 0);
  none.laser.stamp_ns = 0;  // no scan yet
  none.laser.seq = 0;
  const marca::controller::Twist ahead{0.5, 0.0};
  std::int64_t now = 0;
  for (; now < 1'900'000'000; now += 10'000'000) {
    const marca::controller::FilterVerdict v = ct->filter(ahead, none, now, false);
    ASSERT_TRUE(v.reflex_stop) << "moving without a scan at " << now;
    ASSERT_FALSE(v.quick_stop) << "latched before the first-scan limit, at " << now;
  }
  bool latched = false;
  for (; now < 2'200'000'000 && !latched; now += 10'000'000)
    latched = ct->filter(ahead, none, now, false).quick_stop;
  EXPECT_TRUE(latched) << "a laser that never scans must latch after 2 s";
  // A fresh team: scans arrive, then stop.
  auto ct2 = marca::team::ChairTeam::load(lab_config(), 0, error);
  ASSERT_NE(ct2, nullptr) << error;
  now = 0;
  for (int i = 0; i < 50; ++i, now += 10'000'000) {
    (void)ct2->filter(
        ahead,
        standing_at_the_start(static_cast<std::uint32_t>(i / 10 + 1), now - now % 100'000'000), now,
        false);
  }
  const marca::hal::SensorSnapshot last = standing_at_the_start(5, now - now % 100'000'000);
  const std::int64_t last_scan_ns = 400'000'000;  // when scan 5, the last new one, came (cycle 40)
  std::int64_t latched_at = -1;
  for (; now < last_scan_ns + 600'000'000 && latched_at < 0; now += 10'000'000) {
    if (ct2->filter(ahead, last, now, false).quick_stop) latched_at = now;
  }
  ASSERT_GE(latched_at, 0) << "a laser that stopped scanning must latch";
  EXPECT_GE(latched_at - last_scan_ns, 300'000'000);  // safety.laser_stale_ms
  EXPECT_LE(latched_at - last_scan_ns, 400'000'000);
}
}  // namespace
