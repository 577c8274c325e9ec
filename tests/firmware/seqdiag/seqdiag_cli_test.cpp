// `marca seqdiag` end to end: the sample Figure 8 log to SVG (and PNG when
// rsvg-convert is there), malformed lines reported as FILE:LINE and counted,
// and the errors for a missing file and bad option values.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "xml_check.hpp"

namespace fs = std::filesystem;

namespace {

struct CliResult {
  int status = -1;
  std::string out;
  std::string err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class SeqdiagCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("marca_seqdiag_cli_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // Arguments are ours (no shell metacharacters); stdout and stderr to files.
  CliResult marca(const std::string& args) const {
    const fs::path out = dir_ / "stdout.txt";
    const fs::path err = dir_ / "stderr.txt";
    const std::string cmd = std::string(MARCA_PATH) + " seqdiag " + args + " >" + out.string() +
                            " 2>" + err.string();
    CliResult r;
    const int raw = std::system(cmd.c_str());
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }

  static std::string sample() { return std::string(SEQDIAG_TEST_DIR) + "/data/figure8.acl.log"; }

  fs::path dir_;
};

TEST_F(SeqdiagCli, DrawsTheSampleLogAsWellFormedSvg) {
  const fs::path svg = dir_ / "f8.svg";
  const CliResult r = marca(sample() + " -o " + svg.string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("19 messages, 15 SKB notes on 5 lifelines"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0 malformed lines skipped"), std::string::npos) << r.out;
  const std::string doc = slurp(svg);
  EXPECT_EQ(seqdiag_test::xml_error(doc), "");
  EXPECT_NE(doc.find("data-perf=\"cancel\""), std::string::npos);
}

TEST_F(SeqdiagCli, WithoutOutputTheSvgGoesToStdout) {
  const CliResult r = marca(sample() + " --agents planner,plan-sequencer --to 11");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(seqdiag_test::xml_error(r.out), "");
  EXPECT_NE(r.err.find("on 2 lifelines"), std::string::npos) << r.err;
}

TEST_F(SeqdiagCli, MalformedLinesAreReportedCountedAndSkipped) {
  const fs::path log = dir_ / "acl.log";
  {
    std::ofstream f(log);
    f << slurp(sample());
    f << "22.000 (informx :sender (agent-identifier :name a))\n";
    f << "oops\n";
  }
  const CliResult r = marca(log.string() + " -o " + (dir_ / "x.svg").string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find(log.string() + ":38: bad ACL message at column 9"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(log.string() + ":39: expected the time"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("2 malformed lines skipped"), std::string::npos) << r.out;
}

TEST_F(SeqdiagCli, MaxEventsTruncatesAndSaysSo) {
  const CliResult r = marca(sample() + " --max-events 4 -o " + (dir_ / "t.svg").string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("truncated to the first 4 of 34 events"), std::string::npos) << r.out;
  EXPECT_NE(slurp(dir_ / "t.svg").find("showing the first 4 of 34"), std::string::npos);
}

TEST_F(SeqdiagCli, ClearErrorsForMissingFilesAndBadValues) {
  CliResult r = marca((dir_ / "nope.log").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("cannot read"), std::string::npos) << r.err;
  r = marca(sample() + " --from abc");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--from 'abc' is not a time in seconds"), std::string::npos) << r.err;
  r = marca(sample() + " --from 5 --to 2");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("after --to"), std::string::npos) << r.err;
  r = marca(sample() + " --max-events 0");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--max-events '0'"), std::string::npos) << r.err;
  r = marca(sample() + " --max-events 1x");
  EXPECT_EQ(r.status, 2);
  r = marca(sample() + " --agents a,,b");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("empty name"), std::string::npos) << r.err;
}

TEST_F(SeqdiagCli, NothingToDrawIsAFailure) {
  const fs::path log = dir_ / "empty.log";
  { std::ofstream f(log); f << "# nothing\n1.0 ; a only a note\n"; }
  const CliResult r = marca(log.string() + " -o " + (dir_ / "e.svg").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("no message to draw"), std::string::npos) << r.err;
  const CliResult w = marca(sample() + " --from 100 -o " + (dir_ / "w.svg").string());
  EXPECT_EQ(w.status, 1);
  EXPECT_NE(w.err.find("with these --from/--to/--agents"), std::string::npos) << w.err;
}

TEST_F(SeqdiagCli, PngThroughRsvgConvert) {
  if (std::system("command -v rsvg-convert >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "rsvg-convert not installed (Debian package librsvg2-bin)";
  }
  const fs::path png = dir_ / "f8.png";
  const CliResult r = marca(sample() + " --png " + png.string());
  EXPECT_EQ(r.status, 0) << r.err;
  const std::string bytes = slurp(png);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
}

}  // namespace
