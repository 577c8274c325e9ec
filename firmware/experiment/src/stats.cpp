// Mean, standard deviation and t-based confidence interval (stats.hpp).
#include "marca/experiment/stats.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace marca::experiment {

double t_quantile_975(std::size_t df) noexcept {
  // Student t, two-sided 95% (one-sided 0.975), df = 1..30.
  static constexpr std::array<double, 30> kTable{
      12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
      2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
      2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (df == 0) return 0.0;
  if (df <= kTable.size()) return kTable[df - 1U];
  // Beyond the table the expansion is within 1e-3 of the exact value.
  const double z = 1.959963984540054;
  const double v = static_cast<double>(df);
  const double z3 = z * z * z;
  const double z5 = z3 * z * z;
  return z + (z3 + z) / (4.0 * v) + (5.0 * z5 + 16.0 * z3 + 3.0 * z) / (96.0 * v * v);
}

Stats summarize(std::span<const double> values) noexcept {
  Stats s;
  s.n = values.size();
  if (s.n == 0) return s;
  double sum = 0.0;
  s.min = values[0];
  s.max = values[0];
  for (const double v : values) {
    sum += v;
    s.min = std::min(s.min, v);
    s.max = std::max(s.max, v);
  }
  const double n = static_cast<double>(s.n);
  s.mean = sum / n;
  if (s.n < 2) return s;
  // Two passes: the deviations from the mean, not sum of squares minus square
  // of sums (rewards of ~1e3 would lose digits).
  double ss = 0.0;
  for (const double v : values) ss += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(ss / (n - 1.0));
  s.ci95 = t_quantile_975(s.n - 1U) * s.sd / std::sqrt(n);
  return s;
}

}  // namespace marca::experiment
