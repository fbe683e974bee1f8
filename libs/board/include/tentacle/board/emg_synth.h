// Synthetic surface EMG as the acquisition board's ADC would see it, sample by sample: Gaussian
// noise shaped to the spectrum of real biceps sEMG and band-limited (20-450 Hz by default),
// scaled by the scenario's activation profile (ramps, holds, fatigue), plus DC offset, power-line
// hum, electrode noise and occasional motion artefacts, then quantised and clipped to the ADC
// range. Seeded, so the same settings give the same samples. docs/acquisition-board.md compares
// it with the real recording. Settings are a plain struct; the scenario translator is in
// scenario_settings.h.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "tentacle/board/random.h"
#include "tentacle/dsp/sos_cascade.h"

namespace tentacle::board {

/// One phase of the effort on one channel: a linear ramp from start to end activation
/// (fraction of the maximal voluntary contraction, 0..1).
struct ActivationPhase {
  std::string label;
  double duration_s = 1.0;
  double start_activation = 0.0;
  double end_activation = 0.0;
  int channel = 0;
};

/// Field names and defaults follow tentacle.config.EmgSimulation (scenario.proto).
struct SynthSettings {
  std::uint64_t seed = 1;
  int channel_count = 1;
  double sample_rate_hz = 1000.0;
  int adc_bits = 10;
  double dc_offset_counts = 512.0;
  double mvc_amplitude_counts = 180.0;  ///< RMS of the EMG at activation 1
  double rest_noise_counts = 2.0;       ///< RMS of white electrode/amplifier noise
  double hum_amplitude_counts = 6.0;    ///< peak amplitude of the power-line sine
  double hum_frequency_hz = 60.0;
  double artefact_rate_per_s = 0.05;         ///< mean rate of motion artefacts (Poisson)
  double artefact_amplitude_counts = 150.0;  ///< peak of the largest artefacts
  double fatigue_per_s = 0.0;  ///< amplitude growth per second spent above 0.3 activation
  double band_low_hz = 20.0;   ///< 4th-order Butterworth band of the EMG component
  double band_high_hz = 450.0;

  // Not in the scenario schema: the model's constants, fitted to the real recording
  // (docs/acquisition-board.md). The EMG spectrum before the band-pass is
  // s^2 / ((s + w_low)^2 (s + w_high)^2): a peak near 60 Hz, median near 90 Hz.
  double shape_low_hz = 20.0;
  double shape_high_hz = 165.0;
  /// Slow (kFluctuationHz) random modulation of the EMG amplitude, relative RMS: motor units are
  /// recruited and released even when the effort is held. Normalised so the mean power, and so
  /// mvc_amplitude_counts, is unchanged; it makes the amplitude distribution heavy-tailed like
  /// the real bursts' (kurtosis about 4 instead of a Gaussian's 3).
  double amplitude_fluctuation = 0.3;

  /// Each channel's phases run back to back from t = 0, in the order given.
  std::vector<ActivationPhase> phases;
};

/// "" when `settings` is usable, otherwise the first problem, naming the field as the scenario
/// does ("emg.channel_count: 17 is outside 1..16", "phases[2].duration_s: ...").
std::string ValidateSynthSettings(const SynthSettings& settings);

/// Activation of `channel` at `time_s` under `phases` (0 outside every phase of the channel).
double ActivationAt(const std::vector<ActivationPhase>& phases, int channel, double time_s);

/// Longest channel timeline: when the user relaxes for good, s.
double SessionDuration(const std::vector<ActivationPhase>& phases);

class EmgSynth {
 public:
  static constexpr int kMaxChannels = 16;
  static constexpr int kMaxArtefacts = 4;  ///< concurrent artefacts per channel
  static constexpr double kFatigueThreshold = 0.3;
  static constexpr double kFluctuationHz = 2.0;

  /// Throws std::invalid_argument with ValidateSynthSettings()'s message when invalid.
  explicit EmgSynth(const SynthSettings& settings);

  /// The next sample of every channel, ADC counts, into counts[0..channel_count). When `analog`
  /// is given it receives the same samples before quantisation and clipping. Returns true when
  /// a sample sits on an ADC rail (0 or max_count(), what the board flags as clipped).
  /// Allocates nothing.
  bool Next(std::uint16_t* counts, double* analog = nullptr);

  /// Paced by an operator instead of the clock (a simulated user who follows the prompts of a
  /// calibration): a phase then ends only at AdvancePhase(), and past its duration it holds its
  /// end activation. Off by default: the phases run back to back on the clock.
  void set_operator_paced(bool paced) { operator_paced_ = paced; }
  bool operator_paced() const { return operator_paced_; }
  /// When operator-paced: every channel's current phase ends before the next sample, where the
  /// next phase starts. Safe to call between any two Next(); no effect otherwise.
  void AdvancePhase() { advance_pending_ = operator_paced_; }
  /// Index of `channel`'s current phase among its own phases (its count once all have ended).
  std::size_t phase_index(int channel) const;

  const SynthSettings& settings() const { return settings_; }
  std::uint64_t sample_index() const { return sample_index_; }  ///< samples produced so far
  /// Activation of `channel` in the last sample produced.
  double activation(int channel) const;
  /// Fatigue gain of `channel`'s EMG amplitude in the last sample (1 without fatigue).
  double fatigue_gain(int channel) const;
  /// Samples whose value lay beyond the ADC range and were clipped to it.
  std::uint64_t clipped_samples() const { return clipped_samples_; }
  std::uint64_t artefacts_started() const { return artefacts_started_; }
  std::uint16_t max_count() const { return max_count_; }

 private:
  struct Artefact {
    bool active = false;
    double amplitude_counts = 0.0;
    double tau_samples = 1.0;
    double age_samples = 0.0;
  };
  struct Channel {
    std::vector<ActivationPhase> phases;  // this channel's, in order
    std::size_t phase = 0;                // current phase
    double phase_start_s = 0.0;
    double seconds_fatigued = 0.0;
    double activation = 0.0;
    double fatigue_gain = 1.0;
    double fluctuation = 0.0;  // unit-variance low-passed noise
    dsp::SosCascade emg_filter;
    Rng emg_rng, noise_rng, artefact_rng, fluctuation_rng;
    std::array<Artefact, kMaxArtefacts> artefacts;
    Channel(std::uint64_t seed, int index);
  };

  double ActivationNow(Channel& channel, double time_s) const;

  SynthSettings settings_;
  std::vector<Channel> channels_;
  double emg_norm_ = 1.0;  // makes the filtered noise unit RMS
  double hum_phase_rad_ = 0.0;
  double fluctuation_pole_ = 0.0;
  double fluctuation_gain_ = 0.0;
  double fluctuation_norm_ = 1.0;      // 1 / sqrt(1 + amplitude_fluctuation^2)
  double artefact_probability_ = 0.0;  // per sample
  std::uint16_t max_count_ = 0;
  bool operator_paced_ = false;
  bool advance_pending_ = false;
  std::uint64_t sample_index_ = 0;
  std::uint64_t clipped_samples_ = 0;
  std::uint64_t artefacts_started_ = 0;
};

}  // namespace tentacle::board
