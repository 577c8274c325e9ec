// `marca experiment` as a user meets it: help, argument errors with exit 2,
// merge of a folder without shards.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace {

struct CmdResult {
  int code{-1};
  std::string out;
};

CmdResult marca(const std::string& args) {
  CmdResult r;
  FILE* p = popen((std::string(MARCA_PATH) + " " + args + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p) != nullptr) r.out += buf;
  const int st = pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

TEST(ExperimentCli, Help) {
  const CmdResult r = marca("experiment --help");
  EXPECT_EQ(r.code, 0) << r.out;
  for (const char* k : {"--episodes", "--seeds", "--shard", "--policies", "--eval-episodes", "--jobs", "merge"}) {
    EXPECT_NE(r.out.find(k), std::string::npos) << k;
  }
}

TEST(ExperimentCli, BadArgumentsExitTwoWithTheReason) {
  CmdResult r = marca("experiment --shard 3/2");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--shard 3/2: index must be < count"), std::string::npos) << r.out;
  r = marca("experiment --policies q-learning,foo");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("unknown policy \"foo\""), std::string::npos) << r.out;
  r = marca("experiment --episodes 2 --seeds 1 --world /nonexistent.yaml --quiet");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("/nonexistent.yaml"), std::string::npos) << r.out;
  r = marca("experiment merge /nonexistent-dir --out /tmp/marca_exp_cli");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("not a folder"), std::string::npos) << r.out;
}

}  // namespace
