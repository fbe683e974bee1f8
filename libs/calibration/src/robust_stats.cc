// Nearest-rank quantile and scaled MAD with std::nth_element (linear time, no allocation).
#include "tentacle/calibration/robust_stats.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace tentacle::calibration {

float QuantileInPlace(float* first, float* last, double q) noexcept {
  if (first == nullptr || last <= first) return std::numeric_limits<float>::quiet_NaN();
  const auto size = static_cast<std::size_t>(last - first);
  q = std::clamp(q, 0.0, 1.0);
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(size)));
  const std::size_t index = rank == 0 ? 0 : rank - 1;
  float* nth = first + index;
  std::nth_element(first, nth, last);
  return *nth;
}

float ScaledMadInPlace(float* first, float* last, float center) noexcept {
  // 1 / Phi^-1(3/4): makes the MAD of Gaussian noise equal to its standard deviation.
  constexpr float kGaussianConsistency = 1.4826f;
  if (first == nullptr || last <= first) return std::numeric_limits<float>::quiet_NaN();
  for (float* it = first; it != last; ++it) *it = std::fabs(*it - center);
  return kGaussianConsistency * QuantileInPlace(first, last, 0.5);
}

}  // namespace tentacle::calibration
