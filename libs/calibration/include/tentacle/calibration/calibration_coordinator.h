// tentacle-control's coordination of users, profiles and calibrations, with no middleware: the
// service translates CalibrationRequest and EmgEnvelope into the plain values here and publishes
// the CalibrationStatus it is handed.
//
//   start-up   the configured user's stored profiles, or (resume_last_user) those of the user
//              last in use, recorded in <profile dir>/active_user;
//   START      a calibration (Calibrator) on the envelope stream; accepted, the profile is
//              stored and used at once for its channel; rejected or refused, the reason is
//              published and the profiles in use stay;
//   NEXT_PHASE, CANCEL   passed to the calibration (CANCEL keeps the profiles in use);
//   LOAD       the stored profiles of a user for every control channel; a channel without a
//              usable one is published with the reason and maps nothing (no motion), and a
//              LOAD during a running calibration is refused (one status about the requested
//              user), the calibration goes on;
//   ready      every control channel has a usable profile of the user the status is about; the
//              first ready status of a user records it as the one in use (resume_last_user).
// The status is published on every change and every state_period_s during a calibration. Not
// thread-safe: the caller locks (requests and envelopes arrive on different threads).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "tentacle/calibration/activation_map.h"
#include "tentacle/calibration/calibrator.h"
#include "tentacle/calibration/profile_store.h"
#include "tentacle/config/control_service.pb.h"

namespace tentacle::calibration {

enum class Command { kStart, kNextPhase, kCancel, kLoad };

/// A CalibrationRequest.
struct Request {
  Command command = Command::kStart;
  std::string user;
  std::uint32_t channel = 0;  ///< START: EMG channel, 0-based
  Method method = Method::kMvc;
  double reference_activation = 1.0;  ///< START, RVC only: (0, 1]
  double rest_duration_s = 0.0;
  double contraction_duration_s = 0.0;
  std::string date;  ///< START: ISO 8601 UTC written into the profile (the library reads no clock)
};

/// What control publishes as CalibrationState.
struct CalibrationStatus {
  Phase phase = Phase::kIdle;  ///< kRejected also for a refused START or an unstorable profile
  Method method = Method::kMvc;
  std::string user;  ///< whom the status is about: the last calibration or LOAD, else in use
  std::uint32_t channel = 0;
  double phase_remaining_s = 0.0;
  double rest_level = 0.0;       ///< ADC counts of the envelope
  double reference_level = 0.0;  ///< ADC counts of the envelope
  std::string reason;            ///< why a calibration or a LOAD was refused; empty otherwise
  bool ready = false;            ///< every control channel has a usable profile of `user`
};

enum class Severity { kInfo, kWarning, kError };

struct CoordinatorConfig {
  CalibratorConfig calibrator;
  std::filesystem::path profile_dir;    ///< the ProfileStore's directory
  std::vector<std::uint32_t> channels;  ///< EMG channel of each control input, in input order
  std::string user;                     ///< loaded at start; empty: see resume_last_user
  bool resume_last_user = true;         ///< record the user in use and load them at start
  double state_period_s = 0.1;          ///< status period during a calibration, s
};

/// The coordinator's part of control's config: the calibrator's settings, profile_dir with
/// ${NAME} replaced by the environment variable, the channels (default 0 .. inputs - 1; exactly
/// `inputs` of them). Throws tentacle::config::ConfigError naming the field.
CoordinatorConfig CoordinatorConfigFromSettings(
    const tentacle::config::ControlServiceConfig& config, std::size_t inputs);
/// `path` with every ${NAME} replaced by the environment variable NAME. Throws ConfigError
/// naming `field` for an unset variable or an unterminated ${.
std::string ExpandEnvironment(std::string path, const std::string& field);

class CalibrationCoordinator {
 public:
  using Publish = std::function<void(const CalibrationStatus&)>;
  using Log = std::function<void(Severity, const std::string&)>;

  /// Loads the start-up user's profiles (logging what it loaded and what is missing); publishes
  /// nothing until PublishStatus() or the first change. Throws std::invalid_argument for no
  /// channels or an invalid calibrator config.
  CalibrationCoordinator(CoordinatorConfig config, Publish publish, Log log);

  void OnRequest(const Request& request);

  /// One envelope sample, ADC counts, of `channel_count` EMG channels (and whether each raw
  /// sample was at the ADC rail) at monotonic time `now_s`. Feeds a running calibration and
  /// writes the activation of each control input into `activation` (channels().size() values;
  /// 0 for a channel the sample lacks). No allocation unless a phase ends or a status is due.
  void OnEnvelope(const float* envelope, const bool* saturated, std::size_t channel_count,
                  double now_s, float* activation);

  void PublishStatus();

  /// Every control input has a profile (of whichever user): EMG may move the tentacle.
  bool calibrated() const;
  /// A calibration is in its rest or contraction phase: nothing may move.
  bool calibrating() const;
  const std::vector<std::uint32_t>& channels() const { return config_.channels; }
  const Calibrator& calibrator() const { return calibrator_; }

 private:
  std::string LoadUser(const std::string& user);
  void Start(const Request& request);
  void Load(const std::string& user);
  void OnPhaseChange();
  void Info(const std::string& text) const { log_(Severity::kInfo, text); }
  void Warn(const std::string& text) const { log_(Severity::kWarning, text); }

  CoordinatorConfig config_;
  Calibrator calibrator_;
  ProfileStore store_;
  Publish publish_;
  Log log_;
  std::vector<ActivationMap> maps_;     // one per control input
  std::vector<std::string> map_users_;  // whose profile each of maps_ is
  std::string state_user_;              // whom the status is about: last calibration or LOAD
  std::string remembered_user_;         // recorded in the store's active_user
  std::string user_;                    // in use
  std::string reason_;
  bool rejected_now_ = false;
  double next_state_s_ = 0.0;
  CalibrationStatus status_;  // reused, so a periodic status allocates nothing
};

}  // namespace tentacle::calibration
