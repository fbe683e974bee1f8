// Three-parameter sine fit (sin, cos, constant) by the normal equations.
#include "tentacle/dsp/sine_fit.h"

#include <array>
#include <cmath>
#include <stdexcept>

#include "tentacle/dsp/filter_design.h"

namespace tentacle::dsp {

namespace {

using Matrix3 = std::array<std::array<double, 3>, 3>;
using Vector3 = std::array<double, 3>;

double Determinant(const Matrix3& m) {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
         m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

// Cramer's rule: the system is 3x3 and well conditioned for 0 < f < fs / 2 and enough samples.
Vector3 Solve(const Matrix3& m, const Vector3& v) {
  const double det = Determinant(m);
  if (det == 0.0 || !std::isfinite(det)) {
    throw std::invalid_argument("FitSine: singular system (too few samples for this frequency)");
  }
  Vector3 x{};
  for (std::size_t col = 0; col < 3; ++col) {
    Matrix3 replaced = m;
    for (std::size_t row = 0; row < 3; ++row) replaced[row][col] = v[row];
    x[col] = Determinant(replaced) / det;
  }
  return x;
}

}  // namespace

SineFit FitSine(const double* samples, std::size_t count, double frequency_hz,
                double sample_rate_hz, std::size_t first_index) {
  CheckSampleRate("FitSine", sample_rate_hz);
  CheckBelowNyquist("FitSine", "frequency_hz", frequency_hz, sample_rate_hz);
  if (samples == nullptr || count < 3) {
    throw std::invalid_argument("FitSine: count must be at least 3");
  }
  const double w = 2.0 * M_PI * frequency_hz / sample_rate_hz;
  Matrix3 m{};
  Vector3 v{};
  for (std::size_t i = 0; i < count; ++i) {
    // fmod keeps the argument small so sin/cos stay accurate over long streams.
    const double angle = std::fmod(w * static_cast<double>(first_index + i), 2.0 * M_PI);
    const Vector3 basis{std::sin(angle), std::cos(angle), 1.0};
    for (std::size_t r = 0; r < 3; ++r) {
      v[r] += basis[r] * samples[i];
      for (std::size_t c = 0; c < 3; ++c) m[r][c] += basis[r] * basis[c];
    }
  }
  const Vector3 x = Solve(m, v);
  SineFit fit;
  fit.amplitude = std::hypot(x[0], x[1]);
  fit.phase_rad = std::atan2(x[1], x[0]);  // a sin + b cos = A sin(. + atan2(b, a))
  fit.offset = x[2];
  double residual = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const double angle = std::fmod(w * static_cast<double>(first_index + i), 2.0 * M_PI);
    const double e = samples[i] - (x[0] * std::sin(angle) + x[1] * std::cos(angle) + x[2]);
    residual += e * e;
  }
  fit.residual_rms = std::sqrt(residual / static_cast<double>(count));
  return fit;
}

}  // namespace tentacle::dsp
