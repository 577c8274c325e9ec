// The mission runner end to end: the default mission in lockstep, determinism
// by seed, one scenario per injected fault (the chair stops, the reaction is in
// summary.json), the real-time mode's controller freeze, and `marca sim`'s
// errors for bad input (exit 2 with the reason). No timed assertions: times
// are simulated.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <string>

#include "marca/agents/cas/selector.hpp"
#include "marca/agents/learning/nav_reward.hpp"
#include "marca/simrun/mission.hpp"

namespace {

namespace fs = std::filesystem;
using marca::simrun::MissionOptions;
using marca::simrun::MissionResult;
using marca::simrun::run_mission;
using marca::simrun::MissionSummary;
namespace learning = marca::agents::learning;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string out_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("marca_simrun_test_" + std::to_string(getpid())) / name;
  fs::remove_all(p);
  return p.string();
}

MissionOptions options(const std::string& scenario, const std::string& out) {
  MissionOptions o;
  o.scenario_path = scenario;
  o.out_dir = out;
  o.quiet = true;
  o.progress = false;
  o.plot = false;
  return o;
}

std::string test_scenario(const std::string& name) {
  return std::string(SIMRUN_TEST_DIR) + "/scenarios/" + name + ".yaml";
}

nlohmann::json summary(const std::string& dir) { return nlohmann::json::parse(slurp(dir + "/summary.json")); }

TEST(SimRunner, DefaultMissionArrivesWithoutCollisions) {
  const std::string dir = out_dir("default");
  const MissionResult r = run_mission(options(std::string(MARCA_SOURCE_DIR) + "/sim/scenarios/default.yaml", dir));
  ASSERT_EQ(r.exit_code, 0) << r.error;
  const nlohmann::json s = summary(dir);
  EXPECT_TRUE(s["arrived"].get<bool>()) << s.dump(2);
  EXPECT_EQ(s["stop_reason"], "arrived");
  EXPECT_EQ(s["remaining_route_m"], 0.0);
  EXPECT_EQ(s["collisions"], 0) << s["collision_events"].dump();
  EXPECT_GT(s["distance_m"].get<double>(), 25.0);
  // The agents drove: the Navigational Agent's deliberative unit most of the way.
  EXPECT_GT(s["skill_time_s"]["deliberative"].get<double>(), 20.0) << s["skill_time_s"].dump();
  EXPECT_GT(s["decisions"].get<int>(), 0);
  EXPECT_TRUE(s["agents"]["healthy"].get<bool>());
  EXPECT_EQ(s["agents"]["task_facts_left"], 0) << s["agents"].dump();
  EXPECT_TRUE(s.contains("human_interventions"));
  EXPECT_TRUE(s.contains("min_clearance_m"));
  // Which build made it: the project's version and the tree's git description.
  EXPECT_EQ(s["version"].get<std::string>().rfind("0.1.0 (", 0), 0U) << s["version"];
  const std::string csv = slurp(dir + "/trajectory.csv");
  EXPECT_EQ(csv.rfind("t_s,x_m,y_m,theta_rad,v_mps,w_rad_s,skill,min_range_m\n", 0), 0u);
  EXPECT_NE(csv.find(",deliberative,"), std::string::npos);
  // acl.log: the paper's conversation, Agenda -> Planner -> Plan Sequencer ->
  // Navigational, with the World Modeller asked on the way, all timestamped.
  const std::string acl = slurp(dir + "/acl.log");
  EXPECT_NE(acl.find("(request :sender (agent-identifier :name agenda) :receiver (set (agent-identifier :name planner)) "
                     ":content (plan (go-to \"Ana's office\"))"),
            std::string::npos);
  EXPECT_NE(acl.find("(query-ref :sender (agent-identifier :name planner) :receiver (set (agent-identifier :name "
                     "world-modeller))"),
            std::string::npos);
  EXPECT_NE(acl.find("(request :sender (agent-identifier :name planner) :receiver (set (agent-identifier :name "
                     "plan-sequencer)) :content (execute-plan"),
            std::string::npos);
  EXPECT_NE(acl.find("(request :sender (agent-identifier :name plan-sequencer) :receiver (set (agent-identifier "
                     ":name navigational)) :content (go-to"),
            std::string::npos);
  EXPECT_NE(acl.find("(inform :sender (agent-identifier :name planner) :receiver (set (agent-identifier :name "
                     "agenda)) :content (done (plan (go-to \"Ana's office\")))"),
            std::string::npos);
  EXPECT_NE(acl.find(":X-timestamp 2026"), std::string::npos);
}

// The World Modeller's particle filter against the simulator's true pose:
// every localised cycle of the mission (10 ms), within the localiser's
// accuracy on the default world.
TEST(SimRunner, TheSummaryReportsTheLocalisationError) {
  const std::string dir = out_dir("localisation");
  const MissionResult r =
      run_mission(options(std::string(MARCA_SOURCE_DIR) + "/sim/scenarios/default.yaml", dir));
  ASSERT_EQ(r.exit_code, 0) << r.error;
  const nlohmann::json s = summary(dir);
  ASSERT_TRUE(s.contains("localisation")) << s.dump(2);
  const nlohmann::json& l = s["localisation"];
  for (const char* key : {"max_error_m", "rms_error_m", "max_heading_error_rad", "samples"}) {
    EXPECT_TRUE(l.contains(key)) << key << " missing in " << l.dump();
  }
  const double rms = l["rms_error_m"].get<double>();
  const double max = l["max_error_m"].get<double>();
  EXPECT_GT(l["samples"].get<std::uint64_t>(), 1000u) << l.dump();
  EXPECT_GT(rms, 0.0) << l.dump();
  EXPECT_LE(rms, max) << l.dump();
  EXPECT_LT(max, 0.15) << l.dump();
  EXPECT_GT(l["max_heading_error_rad"].get<double>(), 0.0) << l.dump();
  EXPECT_LT(l["max_heading_error_rad"].get<double>(), 0.2) << l.dump();
  // At most one sample per controller cycle.
  EXPECT_LE(l["samples"].get<std::uint64_t>(), s["cycles"].get<std::uint64_t>());
  // The returned summary is the file's.
  EXPECT_EQ(r.summary.localisation.samples, l["samples"].get<std::uint64_t>());
}

// The default mission with a box the map does not have in corridor-1, against
// its south wall where the chair would drive: the laser sees it, the agents
// drive around it, and it counts in the clearance (0.23 m without it).
std::string obstacle_scenario(const std::string& dir, const std::string& obstacles) {
  fs::create_directories(dir);
  const std::string lab = std::string(MARCA_SOURCE_DIR) + "/sim/worlds/lab/";
  const std::string path = dir + "/obstacle.yaml";
  std::ofstream(path)
      << "name: obstacle\nmap: " << lab << "lab.yaml\nplaces: " << lab
      << "places.yaml\nstart: [8.0, 8.0, 0.0]\ngoal: \"Ana's office\"\nseed: 42\nduration_s: "
         "240\nobstacles:\n"
      << obstacles;
  return path;
}

TEST(SimRunnerScenario, AnObstacleTheMapDoesNotHaveIsDrivenAroundAndCountsInTheClearance) {
  const std::string dir = out_dir("obstacle");
  const std::string scen =
      obstacle_scenario(dir + "-in", "  - { name: box, box: [18.0, 10.1, 18.5, 10.7] }\n");
  const MissionResult r = run_mission(options(scen, dir));
  ASSERT_EQ(r.exit_code, 0) << r.error;
  const nlohmann::json s = summary(dir);
  EXPECT_TRUE(s["arrived"].get<bool>()) << s.dump(2);
  EXPECT_EQ(s["collisions"], 0) << s["collision_events"].dump();
  EXPECT_GT(s["min_clearance_m"].get<double>(), 0.0);
  EXPECT_LT(s["min_clearance_m"].get<double>(), 0.15) << "the box is not in the clearance";
}

TEST(SimRunner, AStartMovedOntoAnObstacleIsBadInputExit2) {
  const std::string dir = out_dir("obstacle_start");
  const std::string scen =
      obstacle_scenario(dir + "-in", "  - { name: cart, box: [12.0, 10.5, 12.5, 11.0] }\n");
  MissionOptions o = options(scen, dir);
  o.start = marca::sim::Pose2{12.0, 11.0, 0.0};
  const MissionResult r = run_mission(o);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.error.find("obstacle.yaml:9: obstacle 'cart' overlaps the chair's footprint at the "
                         "start (12, 11, 0)"),
            std::string::npos)
      << r.error;
}

// The paper's Figure 8: "stop" during the second elementary action. The
// cancel chains Agenda -> Planner -> Plan Sequencer -> Navigational, the chair
// stops and nothing of the task remains in any SKB.
TEST(SimRunner, AbortCancelsTheChainAndNothingRemains) {
  const std::string dir = out_dir("abort");
  const MissionResult r = run_mission(options(std::string(MARCA_SOURCE_DIR) + "/sim/scenarios/abort.yaml", dir));
  ASSERT_EQ(r.exit_code, 0) << r.error;
  const nlohmann::json s = summary(dir);
  EXPECT_FALSE(s["arrived"].get<bool>());
  EXPECT_EQ(s["collisions"], 0);
  EXPECT_LT(std::fabs(s["final_speed_mps"].get<double>()), 0.02);
  EXPECT_EQ(s["agents"]["task_facts_left"], 0) << s["agents"].dump();
  EXPECT_EQ(s["agents"]["active_units_left"], 0);
  EXPECT_EQ(s["agents"]["open_conversations_left"], 0);
  EXPECT_TRUE(s["agents"]["healthy"].get<bool>());
  const std::string acl = slurp(dir + "/acl.log");
  const auto cancel = [&](const char* from, const char* to) {
    return acl.find(std::string("(cancel :sender (agent-identifier :name ") + from +
                    ") :receiver (set (agent-identifier :name " + to + "))");
  };
  const std::size_t a = cancel("agenda", "planner");
  const std::size_t b = cancel("planner", "plan-sequencer");
  const std::size_t c = cancel("plan-sequencer", "navigational");
  ASSERT_NE(a, std::string::npos) << "no cancel agenda -> planner";
  ASSERT_NE(b, std::string::npos) << "no cancel planner -> plan-sequencer";
  ASSERT_NE(c, std::string::npos) << "no cancel plan-sequencer -> navigational";
  EXPECT_LT(a, b);
  EXPECT_LT(b, c);
  // The stop came during the second elementary action: the first was done.
  EXPECT_NE(acl.find("(inform :sender (agent-identifier :name navigational) :receiver (set (agent-identifier :name "
                     "plan-sequencer)) :content (done (go-to \"corridor-1\"))"),
            std::string::npos);
}

// Runs the mission; the run must succeed; its summary.json.
nlohmann::json run_and_summarise(const MissionOptions& o) {
  const MissionResult r = run_mission(o);
  EXPECT_EQ(r.exit_code, 0) << r.error;
  return summary(o.out_dir);
}

std::string shipped(const std::string& name) {
  return std::string(MARCA_SOURCE_DIR) + "/sim/scenarios/" + name + ".yaml";
}

// The shipped scenarios of the agents issue, as a person would run them.
nlohmann::json run_shipped(const std::string& name) {
  return run_and_summarise(options(shipped(name), out_dir("shipped_" + name)));
}

TEST(SimRunnerScenario, LocalMinimumTrapIsPlannedAroundAndReached) {
  const nlohmann::json s = run_shipped("local_minimum");
  EXPECT_TRUE(s["arrived"].get<bool>()) << s.dump(2);
  EXPECT_EQ(s["collisions"], 0) << s["collision_events"].dump();
}

// Rooms whose route first leads away from them: the lab's door is east, the
// seminar room and Juan's office are west. The corridor is passed, not
// visited (the Planner ends that leg abreast of the next door, where the
// chair turns once, instead of at the corridor's pose 2 m the wrong way), and
// leaving the lab counts as progress along the route, not as a local minimum.
TEST(SimRunnerScenario, RoomsBehindTheStartAreReachedThroughTheCorridor) {
  for (const char* goal : {"seminar room", "Juan's office"}) {
    const std::string dir = out_dir(std::string("behind_") + (goal[0] == 's' ? "seminar" : "juan"));
    MissionOptions o = options(shipped("default"), dir);
    o.goal = goal;  // replaces the scenario's commands with "go to <goal>"
    const nlohmann::json s = run_and_summarise(o);
    EXPECT_TRUE(s["arrived"].get<bool>()) << goal << ": " << s.dump(2);
    EXPECT_EQ(s["collisions"], 0) << goal;
    // Every decision is in decisions.csv, with the state it was taken in.
    const std::string dec = slurp(dir + "/decisions.csv");
    EXPECT_EQ(dec.rfind("t_s,O,LM,CO,RE,HE,unit,reason,reward\n", 0), 0U);
    EXPECT_NE(dec.find(",deliberative,"), std::string::npos);
  }
}

// Picks the named unit whenever it is eligible (else the first eligible one).
class AlwaysUnit final : public marca::agents::cas::SmartSelector {
 public:
  explicit AlwaysUnit(std::string_view name) : name_(name) {}
  marca::agents::cas::UnitChoice select(const marca::agents::cas::SelectorState&, marca::agents::cas::ActionKind,
                                 const std::array<marca::agents::cas::SkillUnit*, marca::agents::cas::kSkillUnits>& units,
                                 const std::array<bool, marca::agents::cas::kSkillUnits>& eligible) noexcept override {
    std::uint8_t first = 0xFF;
    for (std::uint8_t k = 0; k < units.size(); ++k) {
      if (!eligible[k] || units[k] == nullptr) continue;
      if (units[k]->name() == name_) return {k, "test: always"};
      if (first == 0xFF) first = k;
    }
    return {first, "test: first eligible"};
  }
  void reward(const marca::agents::cas::SelectorState&, std::uint8_t, double,
              const marca::agents::cas::SelectorState&) noexcept override {}

 private:
  std::string_view name_;
};

// The HUMAN skill unit alone: the simulated person guides the chair with the
// joystick along the leg the Planner found for each step (turning on the spot
// before driving on, as a person steering a long chair through doors does).
TEST(SimRunnerScenario, ThePersonGuidesTheChairWhenTheHumanUnitIsChosen) {
  const std::string dir = out_dir("human_only");
  AlwaysUnit human("human");
  MissionOptions o = options(shipped("default"), dir);
  o.goal = "meeting room";
  o.nav_selector = &human;
  const nlohmann::json s = run_and_summarise(o);
  EXPECT_TRUE(s["arrived"].get<bool>()) << s.dump(2);
  EXPECT_EQ(s["collisions"], 0);
  EXPECT_GE(s["human_interventions"].get<int>(), 1);
}

// Learning never overrides safety: whichever unit a selector keeps choosing,
// at a closed critical door and among walkers the Sentry keeps the chair off
// every obstacle.
TEST(SimRunnerScenario, NoUnitAloneEverHitsAnything) {
  for (const char* unit : {"reactive", "deliberative", "human"}) {
    for (const char* scenario : {"critical_door", "person_crossing"}) {
      const std::string dir = out_dir(std::string("only_") + unit + "_" + scenario);
      AlwaysUnit only(unit);
      MissionOptions o = options(shipped(scenario), dir);
      o.nav_selector = &only;
      o.duration_s = 90.0;
      const nlohmann::json s = run_and_summarise(o);
      EXPECT_EQ(s["collisions"], 0) << unit << " in " << scenario << ": " << s["collision_events"].dump();
    }
  }
}

TEST(SimRunnerScenario, PersonCrossingIsNeverHitAndArrives) {
  // The walkers keep their scripts (they wait for the chair rather than walk
  // through it); the chair must never touch them or a wall meanwhile. The
  // oncoming walker meets the chair in corridor-1, too narrow to pass: they
  // walk back to the next doorway and step into it, and the chair goes by.
  // Before people stepped aside both waited until the go-to gave up.
  const nlohmann::json s = run_shipped("person_crossing");
  EXPECT_EQ(s["collisions"], 0) << s["collision_events"].dump();
  EXPECT_TRUE(s["agents"]["healthy"].get<bool>());
  EXPECT_TRUE(s["arrived"].get<bool>()) << s["stop_reason"];
}

// The occupant watches the walkers: closing in on one, they sound the horn
// (a person alert for the HE factor), and the chair goes on; a tired person
// alerts sooner, so more often. Before, nothing fed the simulated person the
// chair's clearance and HE never saw an alert in a simulated mission.
TEST(SimRunnerScenario, ATiredOccupantWarnsWalkersWithTheHornAndTheChairGoesOn) {
  std::array<int, 2> alerts{};
  for (int tired = 0; tired < 2; ++tired) {
    MissionOptions o = options(shipped("person_crossing"), out_dir(tired == 1 ? "occupant_tired" : "occupant_rested"));
    o.tweak = [tired](marca::sim::ScenarioWorld& w) { w.scenario.occupant_fatigue = tired == 1 ? 0.8 : 0.0; };
    const nlohmann::json s = run_and_summarise(o);
    EXPECT_TRUE(s["arrived"].get<bool>()) << s["stop_reason"];  // a horn is no stop
    EXPECT_EQ(s["collisions"], 0);
    // No doors or guiding in this scenario: every intervention is an alert.
    alerts[static_cast<std::size_t>(tired)] = s["human_interventions"].get<int>();
  }
  EXPECT_GE(alerts[0], 1);
  EXPECT_GT(alerts[1], alerts[0]);
}

TEST(SimRunnerScenario, CriticalBatteryMidMissionStopsAndBlocks) {
  const nlohmann::json s = run_shipped("battery_critical");
  EXPECT_FALSE(s["arrived"].get<bool>());
  EXPECT_NE(s["stop_reason"].get<std::string>().find("battery"), std::string::npos) << s["stop_reason"];
  EXPECT_LT(std::fabs(s["final_speed_mps"].get<double>()), 0.02);
  EXPECT_EQ(s["collisions"], 0);
}

TEST(SimRunnerScenario, DriveFaultMidMissionStopsAndStaysBlocked) {
  const nlohmann::json s = run_shipped("drive_fault");
  EXPECT_FALSE(s["arrived"].get<bool>());
  EXPECT_LT(std::fabs(s["final_speed_mps"].get<double>()), 0.02);
  EXPECT_EQ(s["collisions"], 0);
  // The Plan Sequencer holds the chair after the fault (the person never said resume).
  EXPECT_GT(s["skill_time_s"]["blocked"].get<double>(), 5.0) << s["skill_time_s"].dump();
}

TEST(SimRunnerScenario, ClosedCriticalDoorIsOpenedByThePersonAndReached) {
  const std::string dir = out_dir("shipped_critical_door");
  const MissionResult r =
      run_mission(options(std::string(MARCA_SOURCE_DIR) + "/sim/scenarios/critical_door.yaml", dir));
  ASSERT_EQ(r.exit_code, 0) << r.error;
  const nlohmann::json s = summary(dir);
  EXPECT_TRUE(s["arrived"].get<bool>()) << s.dump(2);
  EXPECT_EQ(s["collisions"], 0) << s["collision_events"].dump();
  EXPECT_GE(s["human_interventions"].get<int>(), 1) << s.dump(2);
  // The plan holds the person's action, which Manipulation's human unit carried out.
  const std::string acl = slurp(dir + "/acl.log");
  EXPECT_NE(acl.find("(request :sender (agent-identifier :name plan-sequencer) :receiver (set (agent-identifier :name "
                     "manipulation)) :content (open-door \"door-meeting\")"),
            std::string::npos);
  EXPECT_NE(acl.find("(inform :sender (agent-identifier :name manipulation) :receiver (set (agent-identifier :name "
                     "plan-sequencer)) :content (done (open-door \"door-meeting\"))"),
            std::string::npos);
}

// A run cut short: remaining_route_m is the way left (the grid path from the
// final pose), and with the cost-to-go form the selector was given every
// term but progress, so the two sums differ by 20 per metre driven along the
// route: about the route's length less the way left.
TEST(SimRunner, ARunCutShortReportsTheWayLeftAndTheLearnersReward) {
  const std::string scen = std::string(MARCA_SOURCE_DIR) + "/sim/scenarios/default.yaml";
  MissionOptions o = options(scen, out_dir("cut_short"));
  o.duration_s = 25.0;
  o.write_files = false;
  o.nav_learner_reward = learning::NavLearnerReward::kCostToGo;
  const MissionResult r = run_mission(o);
  ASSERT_EQ(r.exit_code, 0) << r.error;
  const MissionSummary& s = r.summary;
  ASSERT_FALSE(s.arrived);
  ASSERT_GT(s.path_length_m, 20.0);
  EXPECT_GT(s.remaining_route_m, 3.0);
  EXPECT_LT(s.remaining_route_m, s.path_length_m - 3.0);
  const double progress_paid = s.total_reward - s.learner_reward;
  EXPECT_NEAR(progress_paid, learning::kRewardPerProgressM * (s.path_length_m - s.remaining_route_m),
              learning::kRewardPerProgressM * 3.0);
  // The full form (the default) gives the selector the reward itself.
  MissionOptions f = options(scen, out_dir("cut_short_full"));
  f.duration_s = 25.0;
  f.write_files = false;
  const MissionResult rf = run_mission(f);
  ASSERT_EQ(rf.exit_code, 0) << rf.error;
  EXPECT_DOUBLE_EQ(rf.summary.learner_reward, rf.summary.total_reward);
  EXPECT_DOUBLE_EQ(rf.summary.total_reward, s.total_reward);  // the measure does not depend on the form
}

TEST(SimRunner, SameSeedGivesByteIdenticalOutputsAndAnotherSeedDiffers) {
  const std::string scen = std::string(MARCA_SOURCE_DIR) + "/sim/scenarios/default.yaml";
  std::string dirs[3] = {out_dir("det_a"), out_dir("det_b"), out_dir("det_c")};
  for (int i = 0; i < 3; ++i) {
    MissionOptions o = options(scen, dirs[i]);
    o.duration_s = 20.0;
    o.seed = i < 2 ? 7u : 8u;
    const MissionResult r = run_mission(o);
    ASSERT_EQ(r.exit_code, 0) << r.error;
  }
  EXPECT_EQ(slurp(dirs[0] + "/trajectory.csv"), slurp(dirs[1] + "/trajectory.csv"));
  EXPECT_EQ(slurp(dirs[0] + "/acl.log"), slurp(dirs[1] + "/acl.log"));
  nlohmann::json a = summary(dirs[0]);
  nlohmann::json b = summary(dirs[1]);
  a.erase("wall_time_s");
  b.erase("wall_time_s");
  a.erase("real_time_factor");
  b.erase("real_time_factor");
  for (nlohmann::json* j : {&a, &b}) {  // the planner's wall-clock time, like wall_time_s
    (*j)["navigation"].erase("planner_max_ms");
    (*j)["navigation"].erase("planner_total_ms");
  }
  EXPECT_EQ(a, b);
  // The laser's noise is seeded: the ranges the controller saw differ.
  EXPECT_NE(slurp(dirs[0] + "/trajectory.csv"), slurp(dirs[2] + "/trajectory.csv"));
}

struct FaultCase {
  const char* scenario;
  const char* reason_part;  // in the recorded reaction
};
// --gtest_list_tests prints the parameter: without this it dumps the pointers' bytes.
void PrintTo(const FaultCase& c, std::ostream* os) { *os << c.scenario << " (reason contains \"" << c.reason_part << "\")"; }


class SimRunnerFault : public ::testing::TestWithParam<FaultCase> {};

TEST_P(SimRunnerFault, ChairStopsAndTheReactionIsRecorded) {
  const FaultCase& fc = GetParam();
  const std::string dir = out_dir(fc.scenario);
  const MissionResult r = run_mission(options(test_scenario(fc.scenario), dir));
  ASSERT_EQ(r.exit_code, 0) << r.error;
  const nlohmann::json s = summary(dir);
  ASSERT_EQ(s["faults"].size(), 1u) << s.dump(2);
  const nlohmann::json& f = s["faults"][0];
  EXPECT_TRUE(f["stopped"].get<bool>()) << s.dump(2);
  EXPECT_GE(f["reaction_s"].get<double>(), 0.0);
  EXPECT_LE(f["reaction_s"].get<double>(), 1.0) << s.dump(2);
  // Standing still within a bounded (simulated) time of the fault.
  EXPECT_GE(f["standstill_s"].get<double>(), 0.0) << s.dump(2);
  EXPECT_LE(f["standstill_s"].get<double>(), 3.0) << s.dump(2);
  EXPECT_NE(f["reaction"].get<std::string>().find(fc.reason_part), std::string::npos) << f.dump(2);
  EXPECT_EQ(f["drive_states"].get<std::string>().find("left operation-enabled, right operation-enabled"),
            std::string::npos)
      << f.dump(2);
  EXPECT_FALSE(s["arrived"].get<bool>());
  EXPECT_EQ(s["collisions"], 0);
}

INSTANTIATE_TEST_SUITE_P(
    Faults, SimRunnerFault,
    ::testing::Values(FaultCase{"drive_fault", "drive"}, FaultCase{"heartbeat_lost", "drive"},
                      FaultCase{"laser_stale", "laser"},
                      FaultCase{"laser_garbage", "laser"}, FaultCase{"bms_critical", "battery"},
                      FaultCase{"bus_off", ""}, FaultCase{"frame_corruption", ""},
                      FaultCase{"controller_freeze", "heartbeat"}),
    [](const ::testing::TestParamInfo<FaultCase>& i) { return std::string(i.param.scenario); });

// A stuck laser (the same ranges, new seq and stamp, valid CRC) passes
// CanHal's checks; the SafetyMonitor's content check (identical scans while
// moving) must stop the chair and name the cause.
TEST(SimRunnerFault, LaserStuckStopsTheChair) {
  const std::string dir = out_dir("laser_stuck");
  const MissionResult r = run_mission(options(test_scenario("laser_stuck"), dir));
  ASSERT_EQ(r.exit_code, 0) << r.error;
  const nlohmann::json s = summary(dir);
  ASSERT_EQ(s["faults"].size(), 1u);
  EXPECT_TRUE(s["faults"][0]["stopped"].get<bool>()) << s.dump(2);
  EXPECT_GE(s["faults"][0]["standstill_s"].get<double>(), 0.0);
  EXPECT_NE(s["faults"][0]["reaction"].get<std::string>().find("laser stuck"), std::string::npos)
      << s.dump(2);
}

TEST(SimRunner, RealTimeControllerFreezeQuickStopsTheDrives) {
  const std::string dir = out_dir("rt_freeze");
  // On the real clock the mission's timing follows the machine's load: in
  // lockstep the chair drives at 0.8 m/s from 2 to 5.5 s, but under a loaded
  // ctest -j2 it once had not started by 3 s, and once stood for a corner
  // at 6 s. A fault that hits a standing chair ("none: the chair was already
  // stopped when the fault began") tests nothing, so such a run is repeated,
  // at most three times; a chair that moved and did not stop fails at once.
  nlohmann::json s;
  for (int attempt = 0; attempt < 3; ++attempt) {
    MissionOptions o = options(test_scenario("controller_freeze_rt"), dir);
    o.realtime = true;
    o.duration_s = 7.0;
    const MissionResult r = run_mission(o);
    ASSERT_EQ(r.exit_code, 0) << r.error;
    s = summary(dir);
    ASSERT_EQ(s["faults"].size(), 1u);
    if (s["faults"][0]["reaction"].get<std::string>().rfind("none: the chair was already stopped", 0) != 0) break;
  }
  EXPECT_EQ(s["mode"], "realtime");
  const nlohmann::json& f = s["faults"][0];
  EXPECT_TRUE(f["stopped"].get<bool>()) << s.dump(2);
  EXPECT_NE(f["reaction"].get<std::string>().find("heartbeat"), std::string::npos) << f.dump(2);
  EXPECT_TRUE(s.contains("timing"));
}

// ---- the command line

struct CliRun {
  int code;
  std::string out;
};

CliRun marca(const std::string& args) {
  const std::string cmd = std::string(MARCA_PATH) + " sim --quiet --no-plot " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[512];
  while (p != nullptr && std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  const int st = p != nullptr ? pclose(p) : -1;
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

const std::string kLab = std::string(MARCA_SOURCE_DIR) + "/sim/worlds/lab/";

TEST(SimRunnerCli, MissingMapIsExit2WithThePath) {
  const CliRun r = marca("--map /nonexistent/map.yaml --places " + kLab + "places.yaml --start 8,8,0 --out " +
                      out_dir("cli1"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("/nonexistent/map.yaml"), std::string::npos) << r.out;
}

TEST(SimRunnerCli, MalformedYamlIsExit2WithFileAndLine) {
  const CliRun r = marca("--scenario " + test_scenario("malformed") + " --out " + out_dir("cli2"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("malformed.yaml:"), std::string::npos) << r.out;
}

TEST(SimRunnerCli, UnknownPlaceLabelIsExit2) {
  const CliRun r = marca("--goal \"Nobody's office\" --duration 1 --out " + out_dir("cli3"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("unknown place label \"Nobody's office\""), std::string::npos) << r.out;
}

TEST(SimRunnerCli, StartInsideAWallIsExit2) {
  const CliRun r = marca("--map " + kLab + "lab.yaml --start 0.0,0.0,0 --goal \"Ana's office\" --out " + out_dir("cli4"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("inside a wall"), std::string::npos) << r.out;
}

TEST(SimRunnerCli, BadStartSyntaxIsExit2) {
  const CliRun r = marca("--start 1,2 --out " + out_dir("cli5"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("X,Y,THETA"), std::string::npos) << r.out;
}

}  // namespace
