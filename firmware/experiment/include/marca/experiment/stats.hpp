// Summary statistics of the experiment: mean, sample standard deviation and
// the 95% confidence half-width of the mean (Student t), as results.json and
// the plots report them. Off the real-time path.
#pragma once

#include <cstddef>
#include <span>

namespace marca::experiment {

struct Stats {
  std::size_t n{0};
  double mean{0.0};
  double sd{0.0};    // sample standard deviation (n - 1); 0 for n < 2
  double ci95{0.0};  // half-width of the 95% confidence interval of the mean; 0 for n < 2
  double min{0.0};
  double max{0.0};
};

// Two-sided 97.5% quantile of Student's t with `df` degrees of freedom
// (table to 30, the Cornish-Fisher expansion beyond); df 0 gives 0.
[[nodiscard]] double t_quantile_975(std::size_t df) noexcept;

// Summed in index order, so the same values in the same order give the same
// bits (the merge of shards relies on it).
[[nodiscard]] Stats summarize(std::span<const double> values) noexcept;

}  // namespace marca::experiment
