// The calibration phase machine: a rest phase, then a reference contraction (MVC or RVC),
// fed one envelope sample at a time, ending in a CalibrationProfile or a rejection reason.
//
//   Idle --Start--> Rest --(rest_duration_s)--> Contraction --(contraction_duration_s)--> Done
//                     |                             |                                |
//                     +------- NaN, saturation, too little margin ------------------> Rejected
//
// Levels are order statistics, so neither a spike at rest nor one during the contraction moves
// them: rest = median, rest spread = scaled MAD, reference = a high quantile (MVC, default 0.95)
// or the median (RVC, a held submaximal contraction) of the contraction phase. The first
// settle_s of each phase is discarded while the user relaxes or ramps up. Buffers are allocated
// once at construction for the longest phase allowed; Add() never allocates.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "tentacle/config/calibration.pb.h"

namespace tentacle::calibration {

enum class Phase { kIdle, kRest, kContraction, kDone, kRejected };

enum class Method {
  kMvc,  // maximal voluntary contraction: the reference maps to activation 1
  kRvc,  // submaximal reference contraction: the reference maps to reference_activation
};

/// How a calibration is measured and judged. Fixed for the life of a Calibrator.
struct CalibratorConfig {
  /// Envelope sample rate, Hz (the paper samples at 1 kHz).
  double sample_rate_hz = 1000.0;
  /// Longest rest or contraction phase a session may ask for, s. Sizes the two buffers.
  double max_phase_duration_s = 30.0;
  /// Discarded start of the rest phase (the user settles after pressing start), s.
  double rest_settle_s = 0.5;
  /// Discarded start of the contraction phase (the ramp up to the held contraction), s.
  double contraction_settle_s = 0.5;
  /// Quantile of the contraction envelope taken as the MVC level, (0, 1). Below 1 so a spike
  /// (a motion artefact) does not become the reference; high so the peak effort counts.
  double mvc_quantile = 0.95;
  /// Quantile taken as the RVC level, (0, 1): the median of a held submaximal contraction.
  double rvc_quantile = 0.5;
  /// The reference must exceed rest by max(margin_spread_factor * rest_spread,
  /// margin_absolute_counts). 10 spreads keeps rest noise up to 3 spreads below activation 0.3.
  double margin_spread_factor = 10.0;
  /// Absolute floor of that margin, ADC counts of the envelope.
  double margin_absolute_counts = 10.0;
  /// Largest tolerated fraction of raw samples at the ADC rail in a phase, [0, 1).
  double max_saturated_fraction = 0.01;
  /// When true, a completed rest phase waits for NextPhase() before the contraction starts;
  /// when false the contraction starts at once (the caller cues the user on the phase change).
  bool wait_for_next_phase = false;

  /// Why this config is unusable, naming the field; empty when it is valid.
  std::string Validate() const;
};

/// One calibration run: who, which channel, which method and how long each phase lasts.
struct CalibrationSession {
  std::string user;           // profile owner; must pass CheckUserName
  std::uint32_t channel = 0;  // EMG channel, 0-based
  Method method = Method::kMvc;
  double reference_activation = 1.0;    // RVC only, (0, 1]; MVC always records 1
  double rest_duration_s = 5.0;         // including rest_settle_s
  double contraction_duration_s = 5.0;  // including contraction_settle_s
  std::string date;  // ISO 8601 UTC written into the profile; the library reads no clock

  /// Why this session cannot run with `config`, naming the field; empty when it can.
  std::string Validate(const CalibratorConfig& config) const;
};

/// What a calibration measured. Meaningful in Done; in Rejected, what was measured so far.
struct CalibrationLevels {
  double rest_level = 0.0;               // median envelope at rest, ADC counts
  double rest_spread = 0.0;              // scaled MAD of the envelope at rest, ADC counts
  double reference_level = 0.0;          // envelope quantile of the contraction, ADC counts
  double required_margin = 0.0;          // how far the reference had to clear rest, ADC counts
  double rest_saturated_fraction = 0.0;  // raw samples at the rail at rest, [0, 1]
  double contraction_saturated_fraction = 0.0;  // raw samples at the rail, contraction, [0, 1]
};

class Calibrator {
 public:
  /// Allocates the phase buffers. Throws std::invalid_argument with config.Validate()'s reason.
  explicit Calibrator(const CalibratorConfig& config = {});

  /// Begins a new calibration in the rest phase, from any phase (a running one is abandoned).
  /// Throws std::invalid_argument with session.Validate()'s reason; the state is then unchanged.
  void Start(const CalibrationSession& session);

  /// Feeds one envelope sample (ADC counts) and whether its raw sample was at the ADC rail.
  /// Ignored outside Rest and Contraction. The sample that ends a phase computes its levels
  /// (a linear-time selection over the phase buffer); no call allocates.
  void Add(float envelope, bool saturated = false) noexcept;

  /// Starts the contraction once the rest phase is complete and waiting (wait_for_next_phase).
  /// Returns whether it did.
  bool NextPhase() noexcept;

  /// Abandons the calibration and returns to Idle.
  void Cancel() noexcept;

  Phase phase() const noexcept { return phase_; }
  /// The rest phase is complete and waits for NextPhase().
  bool waiting_for_next_phase() const noexcept;
  /// Time left in the current phase at the configured sample rate, s (0 outside Rest and
  /// Contraction, and while waiting).
  double phase_remaining_s() const noexcept;
  /// Why the calibration was rejected; empty unless phase() is kRejected.
  std::string_view rejection_reason() const noexcept { return reason_.data(); }
  const CalibrationLevels& levels() const noexcept { return levels_; }
  const CalibratorConfig& config() const noexcept { return config_; }
  const CalibrationSession& session() const noexcept { return session_; }

  /// The profile of a completed calibration. Throws std::logic_error unless phase() is kDone.
  tentacle::config::CalibrationProfile Profile() const;

 private:
  struct PhaseBuffer {
    std::vector<float> samples;  // sized at construction, never resized
    std::size_t needed = 0;      // samples the phase lasts, settle included
    std::size_t settle = 0;      // leading samples not kept
    std::size_t seen = 0;        // samples received in this phase
    std::size_t saturated = 0;   // kept samples whose raw value was at the rail
  };

  // Returns false (and rejects) when the phase must stop here.
  bool Accept(PhaseBuffer& buffer, float envelope, bool saturated, const char* phase_name) noexcept;
  void FinishRest() noexcept;
  void FinishContraction() noexcept;
  // Enters Rejected; the caller has written the reason into reason_.
  void Reject() noexcept;
  double reference_quantile() const noexcept;

  CalibratorConfig config_;
  CalibrationSession session_;
  Phase phase_ = Phase::kIdle;
  PhaseBuffer rest_;
  PhaseBuffer contraction_;
  bool waiting_ = false;
  CalibrationLevels levels_;
  std::array<char, 256> reason_{};
};

}  // namespace tentacle::calibration
