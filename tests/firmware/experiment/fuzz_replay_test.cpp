// Runs the shard-file fuzz harness (fuzz_experiment_shard.cpp) on its seed
// corpus and on every truncation and some byte flips of the shard seed, so
// the reader's error paths run in every build, not only under libFuzzer.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

int feed(const std::string& s) {
  return LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
}

TEST(ExperimentFuzzReplay, CorpusTruncationsAndFlips) {
  const std::filesystem::path dir = std::filesystem::path(EXPERIMENT_TEST_DIR) / "corpus_experiment_shard";
  std::string shard;
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    std::ifstream f(e.path(), std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    EXPECT_EQ(feed(ss.str()), 0) << e.path();
    if (e.path().filename() == "shard_small.json") shard = ss.str();
    ++files;
  }
  EXPECT_GE(files, 3U);
  ASSERT_FALSE(shard.empty());
  for (std::size_t n = 0; n < shard.size(); ++n) EXPECT_EQ(feed(shard.substr(0, n)), 0);
  for (std::size_t i = 0; i < shard.size(); i += 7) {
    std::string m = shard;
    m[i] = static_cast<char>(m[i] ^ 0x5a);
    EXPECT_EQ(feed(m), 0);
  }
}

}  // namespace
