// Descriptive statistics of one interval over a set of trials, as the report gives them.
#pragma once

#include <cstddef>
#include <vector>

#include <nlohmann/json.hpp>

namespace tentacle::experiment {

struct Stats {
  std::size_t n = 0;
  double mean = 0, sd = 0;  ///< sd: the sample standard deviation (n - 1); 0 for n < 2
  double p50 = 0, p99 = 0;  ///< nearest-rank percentiles
  double min = 0, max = 0;
};

/// The statistics of `values` (all zero when empty).
Stats Describe(std::vector<double> values);

/// {"n", "mean", "sd", "p50", "p99", "min", "max"}.
nlohmann::json ToJson(const Stats& stats);

}  // namespace tentacle::experiment
