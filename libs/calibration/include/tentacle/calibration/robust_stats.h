// Order statistics over a caller-owned buffer, for calibration levels that one spike cannot move.
//
// Both functions reorder (or overwrite) the range in place and allocate nothing, so the
// calibrator can run them on its preallocated phase buffers at the end of a phase.
#pragma once

namespace tentacle::calibration {

/// Nearest-rank q-quantile (q in [0, 1], clamped) of [first, last): the smallest value with at
/// least q of the samples at or below it. Reorders the range. An empty range gives NaN.
float QuantileInPlace(float* first, float* last, double q) noexcept;

/// Median absolute deviation from `center`, scaled by 1.4826 so that it estimates the standard
/// deviation of Gaussian noise. Overwrites the range with |x - center|. An empty range gives NaN.
float ScaledMadInPlace(float* first, float* last, float center) noexcept;

}  // namespace tentacle::calibration
