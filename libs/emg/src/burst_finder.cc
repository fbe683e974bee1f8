// Double-threshold burst finder.
#include "tentacle/emg/burst_finder.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tentacle::emg {

namespace {

double Median(std::vector<double> values) {
  const auto mid = static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  double median = values[static_cast<std::size_t>(mid)];
  if (values.size() % 2 == 0) {
    median = 0.5 * (median + *std::max_element(values.begin(), values.begin() + mid));
  }
  return median;
}

}  // namespace

BurstAnalysis FindBursts(const std::vector<double>& envelope, double sample_rate_hz,
                         const BurstRule& rule) {
  if (!(std::isfinite(sample_rate_hz) && sample_rate_hz > 0.0)) {
    throw std::invalid_argument("FindBursts: sample_rate_hz must be finite and positive");
  }
  if (!(rule.detection_fraction > 0.0 && rule.detection_fraction < 1.0)) {
    throw std::invalid_argument("FindBursts: detection_fraction must be in (0, 1)");
  }
  if (!(rule.edge_fraction > 0.0 && rule.edge_fraction <= rule.detection_fraction)) {
    throw std::invalid_argument("FindBursts: edge_fraction must be in (0, detection_fraction]");
  }
  BurstAnalysis analysis;
  if (envelope.empty()) return analysis;
  analysis.rest_level = Median(envelope);
  analysis.peak_level = *std::max_element(envelope.begin(), envelope.end());
  const double range = analysis.peak_level - analysis.rest_level;
  analysis.detection_level = analysis.rest_level + rule.detection_fraction * range;
  analysis.edge_level = analysis.rest_level + rule.edge_fraction * range;

  const double min_samples = rule.min_duration_ms * 1e-3 * sample_rate_hz;
  const double gap_samples = rule.merge_gap_ms * 1e-3 * sample_rate_hz;
  std::vector<Burst> bursts;
  std::size_t i = 0;
  while (i < envelope.size()) {
    if (envelope[i] <= analysis.edge_level) {
      ++i;
      continue;
    }
    // One run above the edge level; track its longest stretch above the detection level.
    Burst run;
    run.onset_index = i;
    run.peak = envelope[i];
    run.peak_s = static_cast<double>(i) / sample_rate_hz;
    std::size_t stretch = 0;
    std::size_t longest = 0;
    for (; i < envelope.size() && envelope[i] > analysis.edge_level; ++i) {
      stretch = envelope[i] > analysis.detection_level ? stretch + 1 : 0;
      longest = std::max(longest, stretch);
      if (envelope[i] > run.peak) {
        run.peak = envelope[i];
        run.peak_s = static_cast<double>(i) / sample_rate_hz;
      }
    }
    run.offset_index = i;
    if (static_cast<double>(longest) < min_samples) continue;
    if (!bursts.empty() &&
        static_cast<double>(run.onset_index - bursts.back().offset_index) < gap_samples) {
      Burst& last = bursts.back();
      last.offset_index = run.offset_index;
      if (run.peak > last.peak) {
        last.peak = run.peak;
        last.peak_s = run.peak_s;
      }
    } else {
      bursts.push_back(run);
    }
  }
  for (Burst& burst : bursts) {
    burst.onset_s = static_cast<double>(burst.onset_index) / sample_rate_hz;
    burst.offset_s = static_cast<double>(burst.offset_index) / sample_rate_hz;
  }
  analysis.bursts = std::move(bursts);
  return analysis;
}

}  // namespace tentacle::emg
