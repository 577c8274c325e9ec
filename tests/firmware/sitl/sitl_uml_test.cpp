// SITL: the unchanged marca-fw binary drives the virtual chair (`marca chair`)
// over real kernel SocketCAN, inside user-mode Linux (run_uml_tests.sh gives
// vcan0, a classic bus). Two processes, as on the chair: marca-fw with
// firmware/config/sitl-lab.yaml, and the ODE world with the emulated drives,
// laser, BMS, user-input module and the simulated person.
//
//   Sitl.DefaultMission...       arrives at Ana's office, 0 collisions; the
//                                person's command crosses the bus; acl.log
//                                shows the chain of the paper's Figure 8
//   Sitl.Abort...                the cancel chain, and the chair stops
//   Sitl.Kill9...                the drives quick-stop on the lost controller
//                                heartbeat; a restarted marca-fw waits for the
//                                person's next command
//   Sitl.Kill9ToStandstill...    kills at random moments: kill to standstill
//   Sitl.StopCont...             SIGSTOP for 2 s, SIGCONT: stopped and blocked
//
// Times come from the chair's wheels.csv, whose mono_s column is the guest's
// CLOCK_MONOTONIC, the clock this test stamps its signals with.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../../support/uml_guest.hpp"

namespace {

double mono_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

using marca::test::slurp;
std::string work_dir() {
  return marca::test::uml_work_dir();
}

bool has(const std::string& hay, const std::string& needle) {
  return hay.find(needle) != std::string::npos;
}

// How a message from one agent to another starts in acl.log (FIPA string form).
std::string msg(const char* performative, const char* from, const char* to) {
  return std::string("(") + performative + " :sender (agent-identifier :name " + from +
         ") :receiver (set (agent-identifier :name " + to + ")";
}

const std::string kSrc = MARCA_SOURCE_DIR;
const std::string kConfig = kSrc + "/firmware/config/sitl-lab.yaml";

struct Proc {
  pid_t pid{-1};
  std::string log;
};

Proc spawn(const std::string& cmd, const std::string& log) {
  Proc p;
  p.log = log;
  p.pid = fork();
  if (p.pid == 0) {
    const std::string sh = "exec " + cmd + " > '" + log + "' 2>&1";
    execl("/bin/sh", "sh", "-c", sh.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return p;
}

// Exit code, 128 + signal, or -1 after the timeout (then killed).
int wait_exit(Proc& p, double timeout_s) {
  if (p.pid <= 0) return -2;
  const double until = mono_s() + timeout_s;
  while (mono_s() < until) {
    int status = 0;
    const pid_t r = waitpid(p.pid, &status, WNOHANG);
    if (r == p.pid) {
      p.pid = -1;
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(p.pid, SIGKILL);
  int status = 0;
  waitpid(p.pid, &status, 0);
  p.pid = -1;
  return -1;
}

bool wait_for_text(const std::string& path, const std::string& text, double timeout_s) {
  const double until = mono_s() + timeout_s;
  while (mono_s() < until) {
    if (has(slurp(path), text)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

// One row of the chair's wheels.csv.
struct WheelRow {
  double t_s{0.0};
  double mono_s{0.0};
  double left{0.0};
  double right{0.0};
  std::string left_state;
  std::string right_state;
  bool heartbeat_lost{false};
  [[nodiscard]] bool still(double tol = 0.05) const {
    return std::fabs(left) < tol && std::fabs(right) < tol;
  }
};

std::vector<WheelRow> read_wheels(const std::string& path) {
  std::vector<WheelRow> rows;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return rows;
  std::map<std::string, std::size_t> col;
  {
    std::stringstream h(line);
    std::string name;
    for (std::size_t i = 0; std::getline(h, name, ','); ++i) col[name] = i;
  }
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    std::string v;
    while (std::getline(ls, v, ',')) f.push_back(v);
    if (f.size() < col.size()) continue;  // a row being written
    auto num = [&](const char* k) {
      return col.count(k) != 0 ? std::atof(f[col[k]].c_str()) : 0.0;
    };
    WheelRow r;
    r.t_s = num("t_s");
    r.mono_s = num("mono_s");
    r.left = num("left_rad_s");
    r.right = num("right_rad_s");
    if (col.count("left_state") != 0) r.left_state = f[col["left_state"]];
    if (col.count("right_state") != 0) r.right_state = f[col["right_state"]];
    r.heartbeat_lost = num("controller_heartbeat_lost") != 0.0;
    rows.push_back(r);
  }
  return rows;
}

// The latest wheel speed the chair has written (0 when nothing yet).
double last_speed(const std::string& path) {
  const std::vector<WheelRow> w = read_wheels(path);
  return w.empty() ? 0.0 : std::max(std::fabs(w.back().left), std::fabs(w.back().right));
}

bool wait_moving(const std::string& wheels, double timeout_s, double min_rad_s = 1.0) {
  const double until = mono_s() + timeout_s;
  while (mono_s() < until) {
    if (last_speed(wheels) > min_rad_s) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

// The first time at or after `from` (mono_s) from which both wheels stay
// still for `hold_s`; -1 when they never do.
double standstill_after(const std::vector<WheelRow>& w, double from, double hold_s = 1.0) {
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (w[i].mono_s < from || !w[i].still()) continue;
    bool holds = true;
    std::size_t j = i;
    for (; j < w.size() && w[j].mono_s < w[i].mono_s + hold_s; ++j) holds = holds && w[j].still();
    if (holds && j < w.size()) return w[i].mono_s;
  }
  return -1.0;
}

double max_speed_between(const std::vector<WheelRow>& w, double from, double to) {
  double m = 0.0;
  for (const WheelRow& r : w) {
    if (r.mono_s >= from && r.mono_s <= to)
      m = std::max({m, std::fabs(r.left), std::fabs(r.right)});
  }
  return m;
}

// A run: the virtual chair on vcan0 and marca-fw driving it.
class Sitl : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::getenv("MARCA_UML_WORK") == nullptr)
      GTEST_SKIP() << "SITL runs inside user-mode Linux (ctest SitlUml)";
    const ::testing::TestInfo* t = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = work_dir() + "/" + t->name();
    std::string cmd = "rm -rf '" + dir_ + "' && mkdir -p '" + dir_ + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
  }
  void TearDown() override {
    for (Proc* p : {&fw_, &chair_}) {
      if (p->pid > 0) {
        kill(p->pid, SIGKILL);
        (void)wait_exit(*p, 5);
      }
    }
  }

  // The guest has one CPU, as a small chair computer might: the chair's 1 ms
  // steps (the devices, standing in for hardware) run SCHED_FIFO 30 above
  // marca-fw's loop (SCHED_FIFO 20); marca-fw's planner runs at normal
  // priority in what is left, as configured for the chair.
  void start_chair(const std::string& scenario, const std::string& extra = "") {
    chair_ = spawn("chrt -f 30 " + std::string(MARCA_PATH) + " chair --iface vcan0 --scenario " +
                       kSrc + "/" + scenario + " --out " + dir_ + "/chair " + extra,
                   dir_ + "/chair.log");
    // The chair's devices are on the bus when its progress starts.
    ASSERT_TRUE(wait_for_text(dir_ + "/chair.log", "marca chair:", 20))
        << slurp(dir_ + "/chair.log");
  }
  // `state` names the state folder: a restart given its predecessor's finds
  // the pose that one saved; a fresh chair gets a fresh one.
  void start_fw(const std::string& tag = "fw", const std::string& state = "state") {
    fw_log_ = dir_ + "/" + tag + ".log";
    (void)std::system(("mkdir -p '" + dir_ + "/" + state + "'").c_str());
    fw_ = spawn(std::string(MARCA_FW_PATH) + " --iface vcan0 --priority 20 --config " + kConfig +
                    " --state-dir " + dir_ + "/" + state + " --acl-log " + dir_ + "/" + tag +
                    "-acl.log",
                fw_log_);
    ASSERT_TRUE(wait_for_text(fw_log_, "SIGTERM, SIGINT or SIGHUP stops", 30)) << slurp(fw_log_);
  }
  std::string wheels() const { return dir_ + "/chair/wheels.csv"; }
  std::string summary() const { return slurp(dir_ + "/chair/summary.json"); }
  int stop_fw() {
    if (fw_.pid <= 0) return -2;
    kill(fw_.pid, SIGTERM);
    return wait_exit(fw_, 20);
  }

  std::string dir_;
  std::string fw_log_;
  Proc chair_;
  Proc fw_;
};

// "key": value from summary.json (numbers and booleans as text).
std::string json_value(const std::string& j, const std::string& key) {
  const std::size_t k = j.find("\"" + key + "\"");
  if (k == std::string::npos) return {};
  std::size_t v = j.find(':', k) + 1;
  while (v < j.size() && j[v] == ' ') ++v;
  std::size_t e = v;
  if (j[v] == '"') {
    e = j.find('"', v + 1);
    return j.substr(v + 1, e - v - 1);
  }
  while (e < j.size() && j[e] != ',' && j[e] != '\n' && j[e] != '}') ++e;
  return j.substr(v, e - v);
}

TEST_F(Sitl, DefaultMissionArrivesAtAnasOfficeOverTheBus) {
  start_chair("sim/scenarios/default.yaml");
  start_fw();
  const int chair_rc = wait_exit(chair_, 300);
  const int fw_rc = stop_fw();
  const std::string s = summary();
  const std::string fw = slurp(fw_log_);
  std::printf("---- chair summary.json\n%s\n---- marca-fw (tail)\n%s\n", s.c_str(),
              fw.substr(fw.size() > 6000 ? fw.size() - 6000 : 0).c_str());
  ASSERT_EQ(chair_rc, 0) << slurp(dir_ + "/chair.log");
  EXPECT_EQ(fw_rc, 0) << fw;
  EXPECT_EQ(json_value(s, "arrived"), "true") << s;
  EXPECT_EQ(json_value(s, "collisions"), "0") << s;
  // The person's "go to Ana's office" crossed the bus to marca-fw's Agenda.
  EXPECT_TRUE(has(fw, "team: 1 user commands (0 refused)")) << fw;
  EXPECT_TRUE(has(fw, "mode marca")) << fw;
  // The chain of Figure 8, as marca-fw's own acl.log has it.
  const std::string acl = slurp(dir_ + "/fw-acl.log");
  for (const std::string& link :
       {msg("request", "agenda", "planner"), msg("request", "planner", "plan-sequencer"),
        msg("request", "plan-sequencer", "navigational"),
        msg("agree", "navigational", "plan-sequencer"),
        msg("inform", "navigational", "plan-sequencer"), msg("inform", "plan-sequencer", "planner"),
        msg("inform", "planner", "agenda"), std::string("execute-plan"),
        std::string(":X-timestamp")}) {
    EXPECT_TRUE(has(acl, link)) << "acl.log lacks " << link;
  }
}

TEST_F(Sitl, AbortGivesTheCancelChainAndTheChairStops) {
  start_chair("sim/scenarios/abort.yaml");
  start_fw();
  const int chair_rc = wait_exit(chair_, 200);
  const int fw_rc = stop_fw();
  const std::string s = summary();
  ASSERT_EQ(chair_rc, 0) << slurp(dir_ + "/chair.log");
  EXPECT_EQ(fw_rc, 0) << slurp(fw_log_);
  EXPECT_TRUE(has(json_value(s, "stop_reason"), "cancelled") ||
              has(json_value(s, "stop_reason"), "stopped"))
      << s;
  EXPECT_LT(std::fabs(std::atof(json_value(s, "final_speed_mps").c_str())), 0.05) << s;
  const std::string acl = slurp(dir_ + "/fw-acl.log");
  for (const std::string& link :
       {msg("cancel", "agenda", "planner"), msg("cancel", "planner", "plan-sequencer"),
        msg("cancel", "plan-sequencer", "navigational")}) {
    EXPECT_TRUE(has(acl, link)) << "acl.log lacks " << link;
  }
  EXPECT_EQ(json_value(s, "collisions"), "0") << s;
}

// One kill -9 of a moving chair's controller: the time to standstill.
double kill9_once(const std::string& wheels, Proc& fw, double& kill_at) {
  kill_at = mono_s();
  kill(fw.pid, SIGKILL);
  (void)wait_exit(fw, 5);
  const double until = kill_at + 6.0;
  while (mono_s() < until) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const std::vector<WheelRow> w = read_wheels(wheels);
  const double still = standstill_after(w, kill_at);
  return still < 0.0 ? -1.0 : still - kill_at;
}

TEST_F(Sitl, Kill9QuickStopsTheDrivesAndARestartWaitsForThePerson) {
  // The person asks again at 45 s (sim/scenarios/sitl_restart.yaml).
  start_chair("sim/scenarios/sitl_restart.yaml");
  start_fw();
  ASSERT_TRUE(wait_moving(wheels(), 40)) << slurp(fw_log_);
  std::mt19937 rng(7);
  std::this_thread::sleep_for(std::chrono::milliseconds(500 + rng() % 3000));
  double kill_at = 0.0;
  const double to_still = kill9_once(wheels(), fw_, kill_at);
  std::printf("kill -9 to standstill: %.3f s (drive heartbeat consumer 300 ms)\n", to_still);
  ASSERT_GT(to_still, 0.0) << "the wheels never stood after the kill";
  EXPECT_LT(to_still, 0.3 + 1.5) << "consumer time 300 ms plus the quick-stop ramp";
  std::vector<WheelRow> w = read_wheels(wheels());
  ASSERT_FALSE(w.empty());
  EXPECT_TRUE(w.back().heartbeat_lost) << "the drives did not see the heartbeat go";
  // A new marca-fw: up where the old one left the chair (state/last-pose),
  // but the chair does not move before the person asks.
  const double restart_at = mono_s();
  start_fw("fw2");
  EXPECT_TRUE(has(slurp(fw_log_), "start the last pose")) << slurp(fw_log_);
  std::this_thread::sleep_for(std::chrono::seconds(5));
  w = read_wheels(wheels());
  EXPECT_LT(max_speed_between(w, restart_at, mono_s()), 0.05)
      << "the chair moved after a restart, unasked";
  // The person's next command (45 s into the mission) moves it again.
  EXPECT_TRUE(wait_moving(wheels(), 60)) << slurp(fw_log_);
}

TEST_F(Sitl, Kill9ToStandstillAtRandomMoments) {
  const char* n_env = std::getenv("MARCA_SITL_KILLS");
  const int kills = n_env != nullptr ? std::max(1, std::atoi(n_env)) : 10;
  std::mt19937 rng(20261222);
  std::vector<double> times;
  for (int k = 0; k < kills; ++k) {
    start_chair("sim/scenarios/default.yaml", "--duration 40");
    start_fw("fw-" + std::to_string(k), "state-" + std::to_string(k));  // a fresh chair each time
    ASSERT_TRUE(wait_moving(wheels(), 40)) << slurp(fw_log_);
    std::this_thread::sleep_for(std::chrono::milliseconds(rng() % 6000));
    double kill_at = 0.0;
    const double t = kill9_once(wheels(), fw_, kill_at);
    kill(chair_.pid, SIGTERM);
    (void)wait_exit(chair_, 20);
    ASSERT_GT(t, 0.0) << "kill " << k << ": the wheels never stood";
    times.push_back(t);
  }
  std::vector<double> s = times;
  std::sort(s.begin(), s.end());
  const double median = s[s.size() / 2];
  std::printf(
      "kill -9 to standstill over %d kills: median %.3f s, max %.3f s, min %.3f s "
      "(drive heartbeat consumer 300 ms)\n",
      kills, median, s.back(), s.front());
  EXPECT_LT(s.back(), 0.3 + 1.5);
}

TEST_F(Sitl, StopContForTwoSecondsStopsTheChairAndLeavesItBlocked) {
  start_chair("sim/scenarios/default.yaml", "--duration 60");
  start_fw();
  ASSERT_TRUE(wait_moving(wheels(), 40)) << slurp(fw_log_);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const double stop_at = mono_s();
  kill(fw_.pid, SIGSTOP);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const double cont_at = mono_s();
  kill(fw_.pid, SIGCONT);
  std::this_thread::sleep_for(std::chrono::seconds(5));
  const std::vector<WheelRow> w = read_wheels(wheels());
  const double still = standstill_after(w, stop_at);
  std::printf("SIGSTOP to standstill: %.3f s\n", still - stop_at);
  ASSERT_GT(still, 0.0) << "the wheels never stood after SIGSTOP";
  EXPECT_LT(still - stop_at, 0.3 + 1.5);
  // After SIGCONT: no lurch, the chair stays stopped and blocked.
  EXPECT_LT(max_speed_between(w, cont_at, mono_s()), 0.05) << "the chair moved after SIGCONT";
  const int rc = stop_fw();
  const std::string fw = slurp(fw_log_);
  EXPECT_EQ(rc, 0) << fw;
  EXPECT_TRUE(has(fw, "safety: stops")) << fw;
  EXPECT_FALSE(has(fw, "safety: stops 0,")) << "marca-fw did not latch a stop after SIGCONT\n"
                                            << fw;
}

}  // namespace
