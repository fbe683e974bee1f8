// Butterworth and notch designs by the bilinear transform with prewarping.
//
// With K = tan(pi * fc / fs) the prewarped analog cutoff is 2 fs K, and the 2 fs factors of the
// bilinear substitution s = 2 fs (1 - z^-1) / (1 + z^-1) cancel, so each section is written
// directly in K. The Butterworth poles come in conjugate pairs at angles
// pi (2m + 1) / (2n) from the imaginary axis; pair m is a section with
// Q_m = 1 / (2 sin(pi (2m + 1) / (2n))), and an odd order adds one real pole.
#include "tentacle/dsp/filter_design.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace tentacle::dsp {

namespace {

enum class Kind { kLowPass, kHighPass };

[[noreturn]] void Reject(const std::string& message) { throw std::invalid_argument(message); }

std::string Number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

void CheckOrder(const char* who, int order) {
  if (order < 1 || order > kMaxButterworthOrder) {
    Reject(std::string(who) + ": order = " + std::to_string(order) + " must be in 1.." +
           std::to_string(kMaxButterworthOrder));
  }
}

BiquadCoefficients SecondOrderSection(Kind kind, double k, double q) {
  const double k2 = k * k;
  const double norm = 1.0 / (1.0 + k / q + k2);
  BiquadCoefficients c;
  if (kind == Kind::kLowPass) {
    c.b0 = k2 * norm;
    c.b1 = 2.0 * c.b0;
  } else {
    c.b0 = norm;
    c.b1 = -2.0 * c.b0;
  }
  c.b2 = c.b0;
  c.a1 = 2.0 * (k2 - 1.0) * norm;
  c.a2 = (1.0 - k / q + k2) * norm;
  return c;
}

BiquadCoefficients FirstOrderSection(Kind kind, double k) {
  const double norm = 1.0 / (1.0 + k);
  BiquadCoefficients c;
  if (kind == Kind::kLowPass) {
    c.b0 = k * norm;
    c.b1 = c.b0;
  } else {
    c.b0 = norm;
    c.b1 = -norm;
  }
  c.a1 = (k - 1.0) * norm;
  return c;
}

SosCascade DesignButterworth(const char* who, Kind kind, int order, double cutoff_hz,
                             double sample_rate_hz) {
  CheckOrder(who, order);
  CheckSampleRate(who, sample_rate_hz);
  CheckBelowNyquist(who, "cutoff_hz", cutoff_hz, sample_rate_hz);
  const double k = std::tan(M_PI * cutoff_hz / sample_rate_hz);
  SosCascade cascade;
  for (int m = 0; m < order / 2; ++m) {
    const double q = 1.0 / (2.0 * std::sin(M_PI * (2.0 * m + 1.0) / (2.0 * order)));
    cascade.Append(SecondOrderSection(kind, k, q));
  }
  if (order % 2 == 1) cascade.Append(FirstOrderSection(kind, k));
  return cascade;
}

}  // namespace

void CheckSampleRate(const char* who, double sample_rate_hz) {
  if (!std::isfinite(sample_rate_hz) || sample_rate_hz <= 0.0) {
    Reject(std::string(who) + ": sample_rate_hz = " + Number(sample_rate_hz) +
           " must be finite and positive");
  }
}

void CheckBelowNyquist(const char* who, const char* parameter, double frequency_hz,
                       double sample_rate_hz) {
  const double nyquist_hz = 0.5 * sample_rate_hz;
  // Written so that NaN fails too.
  if (!(frequency_hz > 0.0 && frequency_hz < nyquist_hz)) {
    Reject(std::string(who) + ": " + parameter + " = " + Number(frequency_hz) +
           " Hz must be above 0 and below the Nyquist frequency " + Number(nyquist_hz) +
           " Hz (sample_rate_hz = " + Number(sample_rate_hz) + ")");
  }
}

SosCascade DesignButterworthLowPass(int order, double cutoff_hz, double sample_rate_hz) {
  return DesignButterworth("DesignButterworthLowPass", Kind::kLowPass, order, cutoff_hz,
                           sample_rate_hz);
}

SosCascade DesignButterworthHighPass(int order, double cutoff_hz, double sample_rate_hz) {
  return DesignButterworth("DesignButterworthHighPass", Kind::kHighPass, order, cutoff_hz,
                           sample_rate_hz);
}

BiquadCoefficients DesignNotch(double notch_hz, double q, double sample_rate_hz) {
  constexpr const char* kWho = "DesignNotch";
  CheckSampleRate(kWho, sample_rate_hz);
  CheckBelowNyquist(kWho, "notch_hz", notch_hz, sample_rate_hz);
  if (!(std::isfinite(q) && q > 0.0)) {
    Reject(std::string(kWho) + ": q = " + Number(q) + " must be finite and positive");
  }
  // The analog notch (s^2 + W^2) / (s^2 + (W / qa) s + W^2), prewarped at W. The bilinear map
  // narrows the band, so qa is chosen for the digital -3 dB edges to be exactly notch_hz / q
  // apart: the edges satisfy tan(t1) tan(t2) = k^2 and tan(t2) - tan(t1) = k / qa, hence
  // tan(t2 - t1) = (k / qa) / (1 + k^2) with t = pi f / fs, and t2 - t1 = pi (notch_hz / q) / fs.
  const double bandwidth_t = M_PI * notch_hz / (q * sample_rate_hz);
  if (!(bandwidth_t < 0.5 * M_PI)) {
    Reject(std::string(kWho) + ": q = " + Number(q) +
           " is too small: the bandwidth notch_hz / q = " + Number(notch_hz / q) +
           " Hz must be below the Nyquist frequency");
  }
  const double k = std::tan(M_PI * notch_hz / sample_rate_hz);
  const double k2 = k * k;
  const double k_over_qa = (1.0 + k2) * std::tan(bandwidth_t);
  const double norm = 1.0 / (1.0 + k_over_qa + k2);
  BiquadCoefficients c;
  c.b0 = (1.0 + k2) * norm;
  c.b1 = 2.0 * (k2 - 1.0) * norm;
  c.b2 = c.b0;
  c.a1 = c.b1;
  c.a2 = (1.0 - k_over_qa + k2) * norm;
  return c;
}

}  // namespace tentacle::dsp
