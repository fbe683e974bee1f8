// The synthetic sEMG model: shaped noise x activation x fatigue x fluctuation + DC + hum +
// electrode noise + artefacts, quantised.
#include "tentacle/board/emg_synth.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "tentacle/dsp/filter_design.h"

namespace tentacle::board {

namespace {

constexpr double kTwoPi = 6.28318530717958647692;
constexpr double kMaxSampleRateHz = 20000.0;
// Motion artefacts: an alpha-function bump u e^(1-u), u = t / tau, peaking at t = tau; tau is
// drawn from this range, which puts nearly all of an artefact's energy below 20 Hz.
constexpr double kArtefactTauMinS = 0.02;
constexpr double kArtefactTauSpanS = 0.06;
constexpr double kArtefactEndTaus = 12.0;  // u e^(1-u) < 1e-3 beyond this
// Seconds of impulse response summed to normalise the filter chain; its slowest pole (the
// 4th-order high-pass at 20 Hz) has decayed to 1e-9 well before that.
constexpr double kImpulseSeconds = 4.0;

std::string Num(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// Stage order: spectral shape (a high- and a low-pass, each two equal real poles, as two
// first-order sections), then the 4th-order Butterworth band-pass (4 sections).
dsp::SosCascade DesignEmgFilter(const SynthSettings& s) {
  const double rate = s.sample_rate_hz;
  const dsp::SosCascade shape_high = dsp::DesignButterworthHighPass(1, s.shape_low_hz, rate);
  const dsp::SosCascade shape_low = dsp::DesignButterworthLowPass(1, s.shape_high_hz, rate);
  dsp::SosCascade filter;
  filter.Append(shape_high);
  filter.Append(shape_high);
  filter.Append(shape_low);
  filter.Append(shape_low);
  filter.Append(dsp::DesignButterworthHighPass(4, s.band_low_hz, rate));
  filter.Append(dsp::DesignButterworthLowPass(4, s.band_high_hz, rate));
  return filter;
}

}  // namespace

std::string ValidateSynthSettings(const SynthSettings& s) {
  const auto finite_at_least = [](double value, double low) {
    return std::isfinite(value) && value >= low;
  };
  if (s.channel_count < 1 || s.channel_count > EmgSynth::kMaxChannels) {
    return "emg.channel_count: " + std::to_string(s.channel_count) + " is outside 1..16";
  }
  if (!std::isfinite(s.sample_rate_hz) || s.sample_rate_hz <= 0.0 ||
      s.sample_rate_hz > kMaxSampleRateHz) {
    return "emg.sample_rate_hz: " + Num(s.sample_rate_hz) + " is outside (0, 20000]";
  }
  const double nyquist_hz = 0.5 * s.sample_rate_hz;
  if (s.adc_bits < 1 || s.adc_bits > 16) {
    return "emg.adc_bits: " + std::to_string(s.adc_bits) + " is outside 1..16";
  }
  const double max_count = std::ldexp(1.0, s.adc_bits) - 1.0;
  if (!std::isfinite(s.dc_offset_counts) || s.dc_offset_counts < 0.0 ||
      s.dc_offset_counts > max_count) {
    return "emg.dc_offset_counts: " + Num(s.dc_offset_counts) + " is outside the ADC range 0.." +
           Num(max_count);
  }
  struct NonNegative {
    const char* name;
    double value;
  };
  for (const NonNegative& field :
       {NonNegative{"emg.mvc_amplitude_counts", s.mvc_amplitude_counts},
        NonNegative{"emg.rest_noise_counts", s.rest_noise_counts},
        NonNegative{"emg.hum_amplitude_counts", s.hum_amplitude_counts},
        NonNegative{"emg.artefact_rate_per_s", s.artefact_rate_per_s},
        NonNegative{"emg.artefact_amplitude_counts", s.artefact_amplitude_counts},
        NonNegative{"emg.fatigue_per_s", s.fatigue_per_s},
        NonNegative{"amplitude_fluctuation", s.amplitude_fluctuation}}) {
    if (!finite_at_least(field.value, 0.0)) {
      return std::string(field.name) + ": " + Num(field.value) + " must be finite and >= 0";
    }
  }
  if (s.artefact_rate_per_s > s.sample_rate_hz) {
    return "emg.artefact_rate_per_s: " + Num(s.artefact_rate_per_s) + " is above the sample rate";
  }
  struct Frequency {
    const char* name;
    double value;
  };
  for (const Frequency& field :
       {Frequency{"emg.hum_frequency_hz", s.hum_frequency_hz},
        Frequency{"emg.band_low_hz", s.band_low_hz}, Frequency{"emg.band_high_hz", s.band_high_hz},
        Frequency{"shape_low_hz", s.shape_low_hz}, Frequency{"shape_high_hz", s.shape_high_hz}}) {
    if (!std::isfinite(field.value) || field.value <= 0.0 || field.value >= nyquist_hz) {
      return std::string(field.name) + ": " + Num(field.value) +
             " Hz must lie between 0 and half the sample rate (" + Num(nyquist_hz) + " Hz)";
    }
  }
  if (s.band_low_hz >= s.band_high_hz) {
    return "emg.band_low_hz: " + Num(s.band_low_hz) + " must be below emg.band_high_hz (" +
           Num(s.band_high_hz) + ")";
  }
  for (std::size_t i = 0; i < s.phases.size(); ++i) {
    const ActivationPhase& phase = s.phases[i];
    const std::string name = "phases[" + std::to_string(i) + "]";
    if (!std::isfinite(phase.duration_s) || phase.duration_s <= 0.0) {
      return name + ".duration_s: " + Num(phase.duration_s) + " must be > 0";
    }
    if (!std::isfinite(phase.start_activation) || phase.start_activation < 0.0 ||
        phase.start_activation > 1.0) {
      return name + ".start_activation: " + Num(phase.start_activation) + " is outside [0, 1]";
    }
    if (!std::isfinite(phase.end_activation) || phase.end_activation < 0.0 ||
        phase.end_activation > 1.0) {
      return name + ".end_activation: " + Num(phase.end_activation) + " is outside [0, 1]";
    }
    if (phase.channel < 0 || phase.channel >= s.channel_count) {
      return name + ".channel: " + std::to_string(phase.channel) + " but the board has " +
             std::to_string(s.channel_count) + " channel(s)";
    }
  }
  return {};
}

double ActivationAt(const std::vector<ActivationPhase>& phases, int channel, double time_s) {
  double start_s = 0.0;
  for (const ActivationPhase& phase : phases) {
    if (phase.channel != channel) continue;
    if (time_s >= start_s && time_s < start_s + phase.duration_s) {
      const double fraction = (time_s - start_s) / phase.duration_s;
      return phase.start_activation + (phase.end_activation - phase.start_activation) * fraction;
    }
    start_s += phase.duration_s;
  }
  return 0.0;
}

double SessionDuration(const std::vector<ActivationPhase>& phases) {
  std::array<double, EmgSynth::kMaxChannels> end_s{};
  double longest_s = 0.0;
  for (const ActivationPhase& phase : phases) {
    if (phase.channel < 0 || phase.channel >= EmgSynth::kMaxChannels) continue;
    auto& end = end_s[static_cast<std::size_t>(phase.channel)];
    end += phase.duration_s;
    longest_s = std::max(longest_s, end);
  }
  return longest_s;
}

EmgSynth::Channel::Channel(std::uint64_t seed, int index)
    : emg_rng(seed, static_cast<std::uint64_t>(8 * index)),
      noise_rng(seed, static_cast<std::uint64_t>(8 * index + 1)),
      artefact_rng(seed, static_cast<std::uint64_t>(8 * index + 2)),
      fluctuation_rng(seed, static_cast<std::uint64_t>(8 * index + 3)) {}

EmgSynth::EmgSynth(const SynthSettings& settings) : settings_(settings) {
  const std::string error = ValidateSynthSettings(settings_);
  if (!error.empty()) throw std::invalid_argument(error);
  const double rate = settings_.sample_rate_hz;
  max_count_ = static_cast<std::uint16_t>((1u << settings_.adc_bits) - 1u);

  // Unit RMS for unit white noise in: divide by the root energy of the impulse response.
  dsp::SosCascade probe = DesignEmgFilter(settings_);
  double energy = 0.0;
  const auto impulse_samples = static_cast<long>(kImpulseSeconds * rate);
  for (long n = 0; n < impulse_samples; ++n) {
    double x = n == 0 ? 1.0 : 0.0;
    x = probe.Process(x);
    energy += x * x;
  }
  emg_norm_ = 1.0 / std::sqrt(energy);

  // One-pole low-pass with unit output variance: y = p y + sqrt(1 - p^2) w.
  fluctuation_pole_ = std::exp(-kTwoPi * kFluctuationHz / rate);
  fluctuation_gain_ = std::sqrt(1.0 - fluctuation_pole_ * fluctuation_pole_);
  // E[(1 + a g)^2] = 1 + a^2 for unit-variance g.
  fluctuation_norm_ =
      1.0 / std::sqrt(1.0 + settings_.amplitude_fluctuation * settings_.amplitude_fluctuation);
  // Bernoulli per sample approximates the Poisson process (rate / fs << 1).
  artefact_probability_ = settings_.artefact_rate_per_s / rate;
  // Stream numbers above every channel's: the mains phase is shared by all channels.
  Rng hum_rng(settings_.seed, 1000);
  hum_phase_rad_ = kTwoPi * hum_rng.Uniform();

  channels_.reserve(static_cast<std::size_t>(settings_.channel_count));
  for (int c = 0; c < settings_.channel_count; ++c) {
    Channel channel(settings_.seed, c);
    for (const ActivationPhase& phase : settings_.phases) {
      if (phase.channel == c) channel.phases.push_back(phase);
    }
    channel.emg_filter = DesignEmgFilter(settings_);
    channels_.push_back(std::move(channel));
  }
}

double EmgSynth::ActivationNow(Channel& channel, double time_s) const {
  if (operator_paced_) {
    if (advance_pending_ && channel.phase < channel.phases.size()) {
      ++channel.phase;
      channel.phase_start_s = time_s;
    }
  } else {
    // Time only moves forward, so a cursor replaces ActivationAt's search.
    while (channel.phase < channel.phases.size() &&
           time_s >= channel.phase_start_s + channel.phases[channel.phase].duration_s) {
      channel.phase_start_s += channel.phases[channel.phase].duration_s;
      ++channel.phase;
    }
  }
  if (channel.phase >= channel.phases.size()) return 0.0;
  const ActivationPhase& phase = channel.phases[channel.phase];
  const double fraction = std::min(1.0, (time_s - channel.phase_start_s) / phase.duration_s);
  return phase.start_activation + (phase.end_activation - phase.start_activation) * fraction;
}

std::size_t EmgSynth::phase_index(int channel) const {
  return channels_.at(static_cast<std::size_t>(channel)).phase;
}

bool EmgSynth::Next(std::uint16_t* counts, double* analog) {
  const SynthSettings& s = settings_;
  const double dt_s = 1.0 / s.sample_rate_hz;
  // From the index, not by accumulation, so hours of streaming do not drift.
  const double time_s = static_cast<double>(sample_index_) * dt_s;
  const double hum =
      s.hum_amplitude_counts * std::sin(kTwoPi * s.hum_frequency_hz * time_s + hum_phase_rad_);
  bool on_rail = false;
  for (std::size_t c = 0; c < channels_.size(); ++c) {
    Channel& ch = channels_[c];
    ch.activation = ActivationNow(ch, time_s);
    if (ch.activation > kFatigueThreshold) ch.seconds_fatigued += dt_s;
    ch.fatigue_gain = 1.0 + s.fatigue_per_s * ch.seconds_fatigued;
    ch.fluctuation =
        fluctuation_pole_ * ch.fluctuation + fluctuation_gain_ * ch.fluctuation_rng.Gaussian();
    const double modulation =
        fluctuation_norm_ * std::max(0.0, 1.0 + s.amplitude_fluctuation * ch.fluctuation);

    double shaped = ch.emg_rng.Gaussian();
    shaped = ch.emg_filter.Process(shaped);
    const double emg =
        s.mvc_amplitude_counts * ch.activation * ch.fatigue_gain * modulation * emg_norm_ * shaped;
    const double noise = s.rest_noise_counts * ch.noise_rng.Gaussian();

    if (ch.artefact_rng.Uniform() < artefact_probability_) {
      for (Artefact& artefact : ch.artefacts) {
        if (artefact.active) continue;
        const double size = 0.5 + 0.5 * ch.artefact_rng.Uniform();
        const double sign = ch.artefact_rng.Uniform() < 0.5 ? -1.0 : 1.0;
        artefact.active = true;
        artefact.amplitude_counts = sign * size * s.artefact_amplitude_counts;
        artefact.tau_samples =
            (kArtefactTauMinS + kArtefactTauSpanS * ch.artefact_rng.Uniform()) * s.sample_rate_hz;
        artefact.age_samples = 0.0;
        ++artefacts_started_;
        break;
      }
    }
    double artefacts = 0.0;
    for (Artefact& artefact : ch.artefacts) {
      if (!artefact.active) continue;
      const double u = artefact.age_samples / artefact.tau_samples;
      artefacts += artefact.amplitude_counts * u * std::exp(1.0 - u);
      artefact.age_samples += 1.0;
      if (u > kArtefactEndTaus) artefact.active = false;
    }

    const double value = s.dc_offset_counts + emg + noise + hum + artefacts;
    if (analog != nullptr) analog[c] = value;
    const double rounded = std::nearbyint(value);
    std::uint16_t count = 0;
    if (rounded > 0.0) {
      count = rounded >= static_cast<double>(max_count_) ? max_count_
                                                         : static_cast<std::uint16_t>(rounded);
    }
    if (rounded < 0.0 || rounded > static_cast<double>(max_count_)) ++clipped_samples_;
    // The firmware can only see a rail, not what lies beyond it: flag the same thing.
    on_rail = on_rail || count == 0 || count == max_count_;
    counts[c] = count;
  }
  advance_pending_ = false;
  ++sample_index_;
  return on_rail;
}

double EmgSynth::activation(int channel) const {
  return channels_.at(static_cast<std::size_t>(channel)).activation;
}

double EmgSynth::fatigue_gain(int channel) const {
  return channels_.at(static_cast<std::size_t>(channel)).fatigue_gain;
}

}  // namespace tentacle::board
