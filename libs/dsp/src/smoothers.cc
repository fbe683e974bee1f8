// One-pole low-pass and moving RMS.
#include "tentacle/dsp/smoothers.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace tentacle::dsp {

namespace {

std::string Number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

}  // namespace

OnePoleLowPass::OnePoleLowPass(double time_constant_s, double sample_rate_hz) {
  if (!(std::isfinite(time_constant_s) && time_constant_s > 0.0)) {
    throw std::invalid_argument("OnePoleLowPass: time_constant_s = " + Number(time_constant_s) +
                                " must be finite and positive");
  }
  if (!(std::isfinite(sample_rate_hz) && sample_rate_hz > 0.0)) {
    throw std::invalid_argument("OnePoleLowPass: sample_rate_hz = " + Number(sample_rate_hz) +
                                " must be finite and positive");
  }
  alpha_ = 1.0 - std::exp(-1.0 / (time_constant_s * sample_rate_hz));
}

MovingRms::MovingRms(std::size_t window_samples) {
  if (window_samples < 1 || window_samples > kMaxWindowSamples) {
    throw std::invalid_argument("MovingRms: window_samples = " + std::to_string(window_samples) +
                                " must be in 1.." + std::to_string(kMaxWindowSamples));
  }
  squares_.assign(window_samples, 0.0);
}

double MovingRms::Process(double x) noexcept {
  const double square = x * x;
  sum_ += square - squares_[next_];
  squares_[next_] = square;
  fresh_ += square;
  if (++next_ == squares_.size()) {
    // Every slot was written once since the last wrap: fresh_ is the exact-as-possible sum of
    // the whole ring, free of the cancellation error the running sum has collected.
    next_ = 0;
    sum_ = fresh_;
    fresh_ = 0.0;
  }
  return std::sqrt(std::max(sum_, 0.0) / static_cast<double>(squares_.size()));
}

void MovingRms::Reset() noexcept {
  std::fill(squares_.begin(), squares_.end(), 0.0);
  next_ = 0;
  sum_ = 0.0;
  fresh_ = 0.0;
}

}  // namespace tentacle::dsp
