// marca-fw as a user meets it: --help, bad arguments and bad configuration
// files give a clear message and exit code 2; a missing CAN interface exits 1;
// and the binary links no simulator code and no ODE.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <string>
#include <tuple>

namespace {

struct Outcome {
  int code{-1};
  std::string out;  // stdout and stderr together
};

Outcome run(const std::string& args) {
  Outcome r;
  const std::string cmd = std::string(MARCA_FW_PATH) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

Outcome shell(const std::string& cmd) {
  Outcome r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

bool has(const Outcome& r, const std::string& s) { return r.out.find(s) != std::string::npos; }

std::string temp_file(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(MarcaFwCli, HelpExplainsEveryOptionAndExitsZero) {
  const Outcome r = run("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* opt : {"--iface", "--config", "--record-candump", "--record-pcap", "--period-us",
                          "--priority", "--cpu", "--fd", "--classic", "--check-config", "Exit codes"}) {
    EXPECT_TRUE(has(r, opt)) << opt << "\n" << r.out;
  }
}

TEST(MarcaFwCli, VersionNamesTheProjectVersionAndTheSource) {
  // CMake's project() number, then `git describe` of the tree it was built
  // from, or "not built from git" for a tarball.
  const Outcome r = run("--version");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.rfind("marca-fw 0.1.0 (", 0), 0U) << r.out;
  EXPECT_TRUE(has(r, "(git ") || has(r, "(not built from git)")) << r.out;
}

TEST(MarcaFwCli, BadArgumentsExitTwoWithAMessage) {
  struct Case {
    const char* args;
    const char* message;
  };
  const Case cases[] = {
      {"", "--iface is required"},
      {"--iface can0 --period-us 5", "--period-us"},
      {"--iface can0 --period-us abc", "--period-us"},
      {"--iface can0 --priority 120", "--priority"},
      {"--iface can0 --fd --classic", "excludes"},
      {"--iface can0 --bogus", "--bogus"},
      {"--iface can0 --config /nonexistent/marca.yaml", "/nonexistent/marca.yaml: cannot open"},
  };
  for (const Case& c : cases) {
    const Outcome r = run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.out;
    EXPECT_TRUE(has(r, c.message)) << c.args << "\n" << r.out;
  }
}

TEST(MarcaFwCli, BadConfigurationNamesFileAndLine) {
  const std::string path = temp_file("marca_fw_bad.yaml", "bus:\n  heartbeat_period_ms: fast\n");
  const Outcome r = run("--iface can0 --config " + path);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_TRUE(has(r, path + ":2:24: bus.heartbeat_period_ms: 'fast' is not an integer")) << r.out;
}

TEST(MarcaFwCli, CheckConfigValidatesTheShippedDefault) {
  const Outcome r = run("--iface can0 --check-config --config " MARCA_SOURCE_DIR "/firmware/config/default.yaml");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(has(r, "configuration ok")) << r.out;
  EXPECT_TRUE(has(r, "left drive")) << r.out;
  const Outcome c = run("--iface can0 --check-config --classic");
  EXPECT_EQ(c.code, 0) << c.out;
  EXPECT_TRUE(has(c, "classic CAN")) << c.out;
  EXPECT_TRUE(has(c, "136 beams")) << c.out;
}

TEST(MarcaFwCli, MissingInterfaceExitsOneAndSaysWhy) {
  const Outcome r = run("--iface marca_no_such_if0");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(has(r, "cannot open the CAN bus")) << r.out;
}

TEST(MarcaFwLink, NoOdeAndNoSimulatorCode) {
  const Outcome ldd = shell(std::string("ldd ") + MARCA_FW_PATH);
  ASSERT_EQ(ldd.code, 0) << ldd.out;
  EXPECT_TRUE(has(ldd, "libc.so")) << ldd.out;  // the check itself works
  EXPECT_FALSE(has(ldd, "libode")) << ldd.out;
  // Static libraries do not show in ldd: look for the simulator's symbols too.
  const Outcome nm = shell(std::string("nm -C ") + MARCA_FW_PATH + " | grep -c 'marca::sim' || true");
  EXPECT_EQ(nm.out, "0\n") << nm.out;
  const Outcome ode = shell(std::string("nm -C ") + MARCA_FW_PATH + " | grep -ci 'dWorld\\|dBody' || true");
  EXPECT_EQ(ode.out, "0\n") << ode.out;
}

// Mode marca: the world files are loaded and checked before the bus is touched
// (the interface named here does not exist, so reaching the bus would exit 1).
TEST(MarcaFwCli, ModeMarcaChecksTheWorldBeforeTheBusAndSaysWhereItIsWrong) {
  const std::string lab = std::string(MARCA_SOURCE_DIR) + "/sim/worlds/lab/";
  const std::string world = "world:\n  map: " + lab + "lab.yaml\n  places: " + lab + "places.yaml\n";
  {
    const Outcome r = run("--iface nosuchcan0 --config " +
                          temp_file("fw_unknown_start.yaml", "mode: marca\n" + world + "  start: kitchn\n"));
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_TRUE(has(r, "fw_unknown_start.yaml:5:10: world.start: no place \"kitchn\"")) << r.out;
  }
  {
    const Outcome r = run("--iface nosuchcan0 --config " + temp_file("fw_no_world.yaml", "mode: marca\n"));
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_TRUE(has(r, "fw_no_world.yaml:1:7: mode marca needs world.map")) << r.out;
  }
  {
    const Outcome r = run("--iface nosuchcan0 --config " +
                          temp_file("fw_missing_map.yaml",
                                    "mode: marca\nworld:\n  map: no-such-map.yaml\n  places: " + lab +
                                        "places.yaml\n  start: lab\n"));
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_TRUE(has(r, "no-such-map.yaml")) << r.out;  // resolved against the config's folder
  }
  {
    const Outcome r = run("--iface nosuchcan0 --config " +
                          temp_file("fw_in_wall.yaml", "mode: marca\n" + world + "  start: [0.1, 0.1, 0]\n"));
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_TRUE(has(r, "inside a wall or off the map")) << r.out;
  }
  {
    const Outcome r = run("--iface nosuchcan0 --config " +
                          temp_file("fw_bad_mode.yaml", "mode: autopilot\n"));
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_TRUE(has(r, "mode: 'autopilot' (use marca or joystick)")) << r.out;
  }
}

// A blank SLAM-sized map (all free) of width x height cells with one place.
std::string big_map(const std::string& name, unsigned width, unsigned height, double res) {
  const std::string dir = ::testing::TempDir();
  {
    std::ofstream pgm(dir + name + ".pgm", std::ios::binary);
    pgm << "P5\n" << width << " " << height << "\n255\n"
        << std::string(std::size_t{width} * height, static_cast<char>(254));
  }
  (void)temp_file(name + ".yaml", "image: " + name + ".pgm\nresolution: " + std::to_string(res) +
                                      "\norigin: [0, 0, 0]\nnegate: 0\n"
                                      "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  (void)temp_file(name + "_places.yaml",
                  "places:\n  - name: \"ward\"\n    kind: room\n    pose: [1.0, 1.0, 0]\n");
  return "mode: marca\nworld:\n  map: " + name + ".yaml\n  places: " + name +
         "_places.yaml\n  start: ward\n";
}

TEST(MarcaFwCli, AMapLargerThanWorldMaxCellsIsRefusedWithTheNumbers) {
  // The warehouse of the real-buildings issue: 30 x 50 m at 3 cm, 1.68 M cells,
  // against a configuration that allows 1 M.
  const std::string cfg = big_map("fw_big", 1006, 1674, 0.03) + "  max_cells: 1000000\n";
  const Outcome r = run("--iface nosuchcan0 --config " + temp_file("fw_big_cfg.yaml", cfg));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_TRUE(has(r, "map 1006 x 1674 = 1.68 M cells (30 x 50 m) would need")) << r.out;
  EXPECT_TRUE(has(r, "world.max_cells allows 1.00 M cells")) << r.out;
}

TEST(MarcaFwCli, WholeFloorMapsLoadIntoTheTeam) {
  // 30 x 50 m at 3 cm (1.68 M cells) and 100 x 100 m at 5 cm (4 M cells), with
  // the default world.max_cells: the team is set up (the planner's costmap and
  // the localiser's field built) and the configuration checks out.
  for (const auto& [name, w, h, res] :
       {std::tuple<const char*, unsigned, unsigned, double>{"fw_depot", 1000, 1667, 0.03},
        std::tuple<const char*, unsigned, unsigned, double>{"fw_floor", 2000, 2000, 0.05}}) {
    const Outcome r = run("--iface vcan0 --check-config --config " +
                          temp_file(std::string(name) + "_cfg.yaml", big_map(name, w, h, res)));
    EXPECT_EQ(r.code, 0) << name << ": " << r.out;
    EXPECT_TRUE(has(r, "mode marca: World Modeller")) << name << ": " << r.out;
  }
}

TEST(MarcaFwCli, TheSitlConfigurationLoadsTheLabTeamAndAnnouncesTheMode) {
  const Outcome r =
      run("--iface vcan0 --check-config --config " + std::string(MARCA_SOURCE_DIR) + "/firmware/config/sitl-lab.yaml");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(has(r, "mode marca: World Modeller, Agenda, Planner, Plan Sequencer, Navigational")) << r.out;
  EXPECT_TRUE(has(r, "start \"lab\" (8.00, 8.00, 0.00)")) << r.out;
  const Outcome j = run("--iface vcan0 --check-config");
  EXPECT_EQ(j.code, 0) << j.out;
  EXPECT_TRUE(has(j, "mode joystick: the MARCA agents are not running")) << j.out;
}

}  // namespace
