// Offline burst finding on an envelope: the double-threshold rule docs/emg.md states, which the
// tests apply to the output of tentacle-emg on the real recording and which a user can apply to
// any recording with isolated contractions.
//   rest      = median of the envelope (bursts are a small part of a recording)
//   peak      = maximum of the envelope
//   detection = rest + detection_fraction * (peak - rest)
//   edge      = rest + edge_fraction * (peak - rest)
// A burst is a run of the envelope above the edge level that stays above the detection level
// for at least min_duration_ms in one stretch; its onset is the first sample of the run above
// the edge level, its offset the first sample back at or below it. Bursts separated by less than
// merge_gap_ms are one burst. The low edge level puts the onset where the envelope leaves rest,
// not where it is already well up; the high detection level keeps low-level activity out.
#pragma once

#include <cstddef>
#include <vector>

namespace tentacle::emg {

struct BurstRule {
  double detection_fraction = 0.2;  ///< of (peak - rest), above rest; in (0, 1)
  double edge_fraction = 0.05;      ///< of (peak - rest), above rest; in (0, detection_fraction]
  double min_duration_ms = 100.0;   ///< time above the detection level, in one stretch
  double merge_gap_ms = 1000.0;     ///< shorter gaps between bursts do not split a burst
};

struct Burst {
  std::size_t onset_index = 0;   ///< first sample above the edge level
  std::size_t offset_index = 0;  ///< first sample back at or below it (one past the end)
  double onset_s = 0.0;          ///< onset_index / sample_rate_hz
  double offset_s = 0.0;
  double peak = 0.0;    ///< largest envelope value in the burst
  double peak_s = 0.0;  ///< when it occurs
};

struct BurstAnalysis {
  double rest_level = 0.0;
  double peak_level = 0.0;
  double detection_level = 0.0;
  double edge_level = 0.0;
  std::vector<Burst> bursts;
};

/// Applies `rule` to `envelope` sampled at `sample_rate_hz`; an empty envelope gives no burst.
/// Throws std::invalid_argument for a non-positive rate or fractions outside their ranges.
BurstAnalysis FindBursts(const std::vector<double>& envelope, double sample_rate_hz,
                         const BurstRule& rule = {});

}  // namespace tentacle::emg
