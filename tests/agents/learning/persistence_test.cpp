// Crash-safe persistence: alternating copies, every corruption falls back to
// the other copy or the default table with a reason, and a saver SIGKILLed at
// random moments always leaves a loadable table at least as new as the last
// save it completed.
#include "marca/agents/learning/persistence.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "marca/agents/learning/learners.hpp"

namespace marca::agents::learning::test {
namespace {

namespace fs = std::filesystem;

class Persist : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/marca_learning_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    path_ = dir_ + "/nav_q";
  }
  void TearDown() override { fs::remove_all(dir_); }

  static std::vector<std::uint8_t> read(const std::string& f) {
    std::ifstream in(f, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  static void write(const std::string& f, const std::vector<std::uint8_t>& b) {
    std::ofstream out(f, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  }
  // Same-size rewrite in place: truncate-and-write makes ext4 flush on close
  // (auto_da_alloc), which would make the byte-flip sweep crawl.
  static void overwrite(const std::string& f, const std::vector<std::uint8_t>& b) {
    const int fd = ::open(f.c_str(), O_WRONLY);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::pwrite(fd, b.data(), b.size(), 0), static_cast<ssize_t>(b.size()));
    ::close(fd);
  }
  static void shrink(const std::string& f, std::size_t n) {
    ASSERT_EQ(::truncate(f.c_str(), static_cast<off_t>(n)), 0);
  }

  std::string dir_;
  std::string path_;
};

// A learner with a recognisable table: Q(s, a) = tag + s + a / 10.
void fill(TabularLearner& l, double tag) {
  for (std::size_t s = 0; s < l.states(); ++s) {
    for (std::size_t a = 0; a < l.action_count(); ++a) {
      for (std::size_t t = 0; t < l.table_count(); ++t) {
        l.table(t).set_q(s, a, tag + static_cast<double>(s) + static_cast<double>(a) / 10.0);
        l.table(t).set_visits(s, a, static_cast<std::uint32_t>(s * 3 + a));
      }
    }
  }
}

bool holds(const TabularLearner& l, double tag) {
  for (std::size_t s = 0; s < l.states(); ++s) {
    for (std::size_t a = 0; a < l.action_count(); ++a) {
      if (l.q(s, a) != tag + static_cast<double>(s) + static_cast<double>(a) / 10.0) return false;
      if (l.visits(s, a) != l.table_count() * (s * 3 + a)) return false;
    }
  }
  return true;
}

TEST_F(Persist, RoundTripAndAlternation) {
  static QLearning l;
  fill(l, 100.0);
  const PersistResult r1 = l.save(path_);
  ASSERT_TRUE(r1.ok) << r1.message;
  EXPECT_EQ(r1.seq, 1U);
  EXPECT_EQ(r1.file, path_ + ".a");
  fill(l, 200.0);
  const PersistResult r2 = l.save(path_);
  ASSERT_TRUE(r2.ok) << r2.message;
  EXPECT_EQ(r2.file, path_ + ".b");
  const PersistResult r3 = l.save(path_);
  EXPECT_EQ(r3.file, path_ + ".a");  // the older one is replaced
  EXPECT_EQ(r3.seq, 3U);
  EXPECT_EQ(read(path_ + ".a").size(), learner_file_bytes(72, 3, 1));
  EXPECT_FALSE(fs::exists(path_ + ".a.tmp"));

  static QLearning back;
  const PersistResult lr = back.load(path_);
  ASSERT_TRUE(lr.ok) << lr.message;
  EXPECT_EQ(lr.seq, 3U);
  EXPECT_EQ(lr.file, path_ + ".a");
  EXPECT_TRUE(holds(back, 200.0));
  EXPECT_EQ(back.sequence(), 3U);
}

TEST_F(Persist, EveryAlgorithmRoundTrips) {
  static Sarsa s;
  static DoubleQ d;
  static Ucb1 u;
  for (TabularLearner* l : {static_cast<TabularLearner*>(&s), static_cast<TabularLearner*>(&d),
                            static_cast<TabularLearner*>(&u)}) {
    const std::string p = path_ + std::string(to_string(l->algorithm()));
    fill(*l, 5.0);
    ASSERT_TRUE(l->save(p).ok);
    fill(*l, 0.0);
    const PersistResult r = l->load(p);
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_TRUE(holds(*l, 5.0)) << to_string(l->algorithm());
  }
}

TEST_F(Persist, WrongAlgorithmOrShapeIsRejected) {
  static QLearning q;
  ASSERT_TRUE(q.save(path_).ok);
  static DoubleQ d;
  const PersistResult r = d.load(path_);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.used_default);
  EXPECT_NE(r.message.find("written by q-learning"), std::string::npos) << r.message;
  static QLearning chain(LearnerConfig{}, kChainSpace, kChainActions);
  const PersistResult c = chain.load(path_);
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.message.find("this learner has 5 x 2 x 1"), std::string::npos) << c.message;
}

TEST_F(Persist, BothMissingGivesTheDefaultWithAWarning) {
  static QLearning l;
  fill(l, 9.0);
  const PersistResult r = l.load(path_);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.used_default);
  EXPECT_NE(r.message.find(path_ + ".a: missing"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find(path_ + ".b: missing"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("default table (the prior)"), std::string::npos) << r.message;
  static QLearning fresh;
  for (std::size_t s = 0; s < 72; ++s) {
    for (std::size_t a = 0; a < 3; ++a) ASSERT_DOUBLE_EQ(l.q(s, a), fresh.q(s, a));
  }
}

TEST_F(Persist, EveryFlippedByteFallsBackToTheOtherCopy) {
  static QLearning l;
  fill(l, 1.0);
  ASSERT_TRUE(l.save(path_).ok);  // .a seq 1
  fill(l, 2.0);
  ASSERT_TRUE(l.save(path_).ok);  // .b seq 2
  const std::vector<std::uint8_t> good = read(path_ + ".b");
  static QLearning back;
  for (std::size_t off = 0; off < good.size(); ++off) {
    std::vector<std::uint8_t> bad = good;
    bad[off] ^= static_cast<std::uint8_t>(1U << (off % 8));
    overwrite(path_ + ".b", bad);
    const PersistResult r = back.load(path_);
    ASSERT_TRUE(r.ok) << "offset " << off << ": " << r.message;
    ASSERT_EQ(r.seq, 1U) << "offset " << off << ": " << r.message;
    ASSERT_TRUE(holds(back, 1.0)) << off;
    ASSERT_NE(r.message.find(path_ + ".b: "), std::string::npos);
  }
  overwrite(path_ + ".b", good);
  EXPECT_EQ(back.load(path_).seq, 2U);
}

TEST_F(Persist, TruncationsAndGarbageGiveReasons) {
  static QLearning l;
  fill(l, 1.0);
  ASSERT_TRUE(l.save(path_).ok);
  ASSERT_TRUE(l.save(path_).ok);
  const std::vector<std::uint8_t> a = read(path_ + ".a");
  static QLearning back;
  // Every truncation of .a with .b also gone.
  fs::remove(path_ + ".b");
  for (std::size_t n = a.size(); n-- > 0;) {
    shrink(path_ + ".a", n);
    const PersistResult r = back.load(path_);
    ASSERT_FALSE(r.ok) << n;
    ASSERT_TRUE(r.used_default);
    ASSERT_NE(r.message.find(path_ + ".a: "), std::string::npos);
    const bool named = r.message.find("truncated") != std::string::npos ||
                       r.message.find("header declares") != std::string::npos;
    ASSERT_TRUE(named) << n << ": " << r.message;
  }
  write(path_ + ".a", std::vector<std::uint8_t>(200, 0x5A));
  PersistResult r = back.load(path_);
  EXPECT_NE(r.message.find("bad magic"), std::string::npos) << r.message;
  std::vector<std::uint8_t> v = a;
  v[8] = 9;  // version
  write(path_ + ".a", v);
  r = back.load(path_);
  EXPECT_NE(r.message.find("format version 9"), std::string::npos) << r.message;
  v = a;
  v.push_back(0);
  write(path_ + ".a", v);
  r = back.load(path_);
  EXPECT_NE(r.message.find("header declares"), std::string::npos) << r.message;
  v = a;
  v[100] ^= 0xFF;
  write(path_ + ".a", v);
  r = back.load(path_);
  EXPECT_NE(r.message.find("CRC mismatch"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find(path_ + ".b: missing"), std::string::npos) << r.message;
}

TEST_F(Persist, NonFiniteValuesAreRejectedEvenWithAGoodCrc) {
  static QLearning l;
  l.table(0).set_q(5, 1, std::nan(""));
  ASSERT_TRUE(l.save(path_).ok);
  static QLearning back;
  const PersistResult r = back.load(path_);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("non-finite Q in table 0 at state 5 action 1"), std::string::npos)
      << r.message;
}

TEST_F(Persist, SaveAfterACorruptNewestKeepsTheValidOne) {
  static QLearning l;
  fill(l, 1.0);
  ASSERT_TRUE(l.save(path_).ok);  // a 1
  ASSERT_TRUE(l.save(path_).ok);  // b 2
  std::vector<std::uint8_t> b = read(path_ + ".b");
  b[70] ^= 1;
  write(path_ + ".b", b);
  static QLearning fresh;  // knows no sequence number
  fill(fresh, 3.0);
  const PersistResult r = fresh.save(path_);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.file, path_ + ".b");  // the invalid one is replaced, .a kept
  EXPECT_EQ(r.seq, 2U);
  static QLearning back;
  EXPECT_EQ(back.load(path_).seq, 2U);
  EXPECT_TRUE(holds(back, 3.0));
}

// The child saves forever with Q(0,0) = its next sequence number, reporting
// each completed save on a pipe; the parent kills it at a random moment.
TEST_F(Persist, SigkillDuringSavesNeverLosesACompletedSave) {
  constexpr int kRounds = 200;
  SplitMix64 rng(2026);
  std::uint64_t last_reported = 0;
  std::uint64_t last_loaded = 0;  // a save completed but never reported still counts
  int rounds = 0;
  int loaded_newer = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (; rounds < kRounds; ++rounds) {
    // A bound on the whole test's duration, not an assertion on speed.
    if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(90)) break;
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::close(fds[0]);
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      static QLearning child;
      (void)child.load(path_);
      for (int k = 0; k < 100000; ++k) {
        child.table(0).set_q(0, 0, static_cast<double>(child.sequence() + 1));
        const PersistResult r = child.save(path_);
        if (!r.ok) ::_exit(3);
        const std::uint64_t seq = r.seq;
        if (::write(fds[1], &seq, sizeof seq) != static_cast<ssize_t>(sizeof seq)) ::_exit(4);
      }
      ::_exit(0);
    }
    ::close(fds[1]);
    ::usleep(static_cast<useconds_t>(rng.below(60'000)));
    ::kill(pid, SIGKILL);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    // A child that exited by itself failed a save: that is a test failure.
    ASSERT_TRUE(WIFSIGNALED(status)) << "child exit status " << WEXITSTATUS(status);
    std::uint64_t seq = 0;
    while (::read(fds[0], &seq, sizeof seq) == static_cast<ssize_t>(sizeof seq)) {
      if (seq > last_reported) last_reported = seq;
    }
    ::close(fds[0]);

    static QLearning back;
    const PersistResult r = back.load(path_);
    if (last_reported == 0 && !r.ok) continue;  // killed before the first save
    ASSERT_TRUE(r.ok) << "round " << rounds << ": " << r.message;
    const std::uint64_t floor = std::max(last_reported, last_loaded);
    ASSERT_GE(r.seq, floor) << "round " << rounds << ": " << r.message;
    // At most the save in flight when the kill came can be newer.
    ASSERT_LE(r.seq, floor + 1) << "round " << rounds;
    if (r.seq > last_reported) ++loaded_newer;
    last_loaded = r.seq;
    // The content is that save's, not a mix.
    ASSERT_DOUBLE_EQ(back.q(0, 0), static_cast<double>(r.seq)) << "round " << rounds;
  }
  EXPECT_GE(rounds, 20);
  EXPECT_GT(last_reported, 0U);
  RecordProperty("rounds", rounds);
  RecordProperty("last_seq", static_cast<int>(last_reported));
  RecordProperty("loaded_unreported", loaded_newer);
  std::printf(
      "kill test: %d rounds, last reported seq %llu, last loaded seq %llu, %d loads newer than "
      "reported\n",
      rounds, static_cast<unsigned long long>(last_reported),
      static_cast<unsigned long long>(last_loaded), loaded_newer);
}

TEST(Crc32, KnownVector) {
  const char* s = "123456789";
  EXPECT_EQ(crc32(reinterpret_cast<const std::uint8_t*>(s), 9), 0xCBF43926U);
  // Continuation equals one pass.
  const std::uint32_t part = crc32(reinterpret_cast<const std::uint8_t*>(s), 4);
  EXPECT_EQ(crc32(reinterpret_cast<const std::uint8_t*>(s) + 4, 5, part), 0xCBF43926U);
}

}  // namespace
}  // namespace marca::agents::learning::test
