// Mean, sample sd and the 95% t interval on data with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "marca/experiment/stats.hpp"

namespace marca::experiment {
namespace {

TEST(ExperimentStats, KnownData) {
  const std::vector<double> v{2, 4, 4, 4, 5, 5, 7, 9};
  const Stats s = summarize(v);
  EXPECT_EQ(s.n, 8U);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_NEAR(s.sd, 2.138089935, 1e-9);  // sqrt(32 / 7)
  EXPECT_NEAR(s.ci95, 2.365 * 2.138089935 / std::sqrt(8.0), 1e-9);
  EXPECT_EQ(s.min, 2.0);
  EXPECT_EQ(s.max, 9.0);
}

TEST(ExperimentStats, DegenerateSizes) {
  EXPECT_EQ(summarize(std::vector<double>{}).n, 0U);
  const Stats one = summarize(std::vector<double>{3.5});
  EXPECT_DOUBLE_EQ(one.mean, 3.5);
  EXPECT_EQ(one.sd, 0.0);
  EXPECT_EQ(one.ci95, 0.0);
}

TEST(ExperimentStats, LargeOffsetDoesNotLoseDigits) {
  std::vector<double> v;
  for (int i = 0; i < 1000; ++i) v.push_back(1e9 + (i % 2 == 0 ? 1.0 : -1.0));
  EXPECT_NEAR(summarize(v).sd, 1.0005, 1e-3);
}

TEST(ExperimentStats, TQuantiles) {
  EXPECT_NEAR(t_quantile_975(1), 12.706, 1e-3);
  EXPECT_NEAR(t_quantile_975(29), 2.045, 1e-3);
  EXPECT_NEAR(t_quantile_975(40), 2.021, 2e-3);
  EXPECT_NEAR(t_quantile_975(120), 1.980, 2e-3);
  EXPECT_NEAR(t_quantile_975(100000), 1.960, 1e-3);
  EXPECT_EQ(t_quantile_975(0), 0.0);
}

}  // namespace
}  // namespace marca::experiment
