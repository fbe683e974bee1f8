// Descriptive statistics (stats.h).
#include "tentacle/experiment/stats.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace tentacle::experiment {

namespace {

// Nearest rank: the smallest value with at least p of the values at or below it.
double Percentile(const std::vector<double>& sorted, double p) {
  const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(sorted.size())));
  return sorted[std::clamp<std::size_t>(rank, 1, sorted.size()) - 1];
}

}  // namespace

Stats Describe(std::vector<double> values) {
  Stats s;
  s.n = values.size();
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  s.mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(s.n);
  if (s.n > 1) {
    double squares = 0;
    for (double v : values) squares += (v - s.mean) * (v - s.mean);
    s.sd = std::sqrt(squares / static_cast<double>(s.n - 1));
  }
  s.p50 = Percentile(values, 0.50);
  s.p99 = Percentile(values, 0.99);
  s.min = values.front();
  s.max = values.back();
  return s;
}

nlohmann::json ToJson(const Stats& s) {
  return {{"n", s.n},     {"mean", s.mean}, {"sd", s.sd},  {"p50", s.p50},
          {"p99", s.p99}, {"min", s.min},   {"max", s.max}};
}

}  // namespace tentacle::experiment
