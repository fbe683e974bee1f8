// What a scripted session measures on a live rig, from plain samples of the rig's topics (no
// middleware: tentacle-session translates the IDL types and feeds them in; the tests feed scripted
// streams). The rules:
//   response latency   the activation sample whose intention first rises (calibrated) -> the first
//                      non-zero goal velocity written on the bus at or after its origin time;
//   EMG-to-bus         origin time -> goal write time of every non-zero goal on the bus;
//   contact delay      the coiling motor moving forward at or past the object's contact rotation
//                      -> the first contact detection at or after that moment; a detection
//                      before it (or with no object) is a false contact;
//   contact cue        the first detection -> the band's acknowledgement of the first frame of
//                      the contact cue at or after it (haptics' TactorState); the cues played
//                      are the runs of cue frames;
//   grip current       the coiling servo's current from the first true detection until the user
//                      asks to uncoil (the activation's direction, which is what releases
//                      control's grip): its maximum, and its median over the hold, from the first
//                      reading whose goal no longer coils (the squeeze has stopped);
//   overloads          readings of any servo whose Hardware Error Status newly has the Overload
//                      bit (0x20), i.e. a servo that shut itself down;
//   zones, tactors     every zone the tentacle reported; the most tactors on at once in the
//                      zone feedback (cue frames, which turn every tactor on, do not count);
//   misses and losses  from every process's health: counted from BeginSteadyState() (the end of
//                      calibration) per process and endpoint; a process whose pid changed since
//                      counts from its restart.
// Non-finite values (a NaN goal velocity, rotation or intensity) count as no motion and no
// rotation. Not thread-safe: the caller locks (the readers run on several threads).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "tentacle/telemetry/endpoint_stats.h"

namespace tentacle::session {

/// control's Activation, as far as the session uses it.
struct ActivationSample {
  bool intention = false;
  bool calibrated = false;
  std::int64_t origin_time_ns = 0;  ///< the EMG sample behind it (CLOCK_REALTIME)
  bool uncoil = false;              ///< the user asks to uncoil (the direction)
};

/// One MotorState of one servo (CLOCK_REALTIME times, ns since epoch).
struct MotorSample {
  std::uint32_t motor_id = 0;
  std::int64_t bus_time_ns = 0;         ///< the bus read
  std::int64_t goal_write_time_ns = 0;  ///< the first goal written since the previous sample
  std::int64_t origin_time_ns = 0;      ///< EMG sample behind that goal (0 for a stop)
  double goal_velocity_rad_s = 0.0;
  double velocity_rad_s = 0.0;  ///< present velocity
  double current_ma = 0.0;
  double rotation_deg = 0.0;  ///< coiling rotation since rest
  int stop_reason = 0;
  std::uint8_t hardware_error = 0;  ///< Hardware Error Status bits
};

/// A contact event: only detections are measured.
struct ContactSample {
  bool detected = false;
  std::int64_t detection_time_ns = 0;
};

/// The tactors' intensities, [0, 1] each; at most kMaxTactors.
struct TactorSample {
  static constexpr std::size_t kMaxTactors = 8;
  std::array<float, kMaxTactors> intensity{};
  std::size_t count = 0;
  bool contact_cue = false;      ///< the band acknowledged a frame of the contact cue
  std::int64_t ack_time_ns = 0;  ///< CLOCK_REALTIME of that acknowledgement
};

enum class CalibrationPhase { kIdle, kRest, kContraction, kDone, kRejected };

/// control's CalibrationState.
struct CalibrationSample {
  CalibrationPhase phase = CalibrationPhase::kIdle;
  std::uint32_t channel = 0;
  std::string user;
  bool ready = false;
  std::string reason;
};

/// What the session knows of the rig before it starts.
struct SessionSetup {
  std::string scenario;
  std::string user;        ///< whose calibration or stored profiles the session uses
  int channels = 1;        ///< EMG channels calibrated (one request each)
  bool calibrates = true;  ///< false: control loads the user's stored profiles
  bool object_present = false;
  double contact_motor_deg = 0.0;  ///< coiling rotation at which the tentacle meets the object
  std::uint32_t coiling_motor_id = 1;
  std::size_t expected_bus_samples = 0;  ///< reserved up front, so recording rarely allocates
  /// Processes that watch the loop without being part of it (the recorder, tentacle-record):
  /// their misses and losses are listed and summed apart (Summary::observer_*), not counted as
  /// the loop's.
  std::vector<std::string> observers;
};

/// p50, p99 and max (nearest rank, telemetry::Quantile) of latencies, ms; all 0 when count is 0.
struct LatencyStatsMs {
  double p50_ms = 0.0, p99_ms = 0.0, max_ms = 0.0;
  std::size_t count = 0;
};

/// The coiling servo's current while the tentacle held the object, mA.
struct GripStats {
  double max_ma = 0.0;
  std::optional<double> steady_ma;  ///< empty: the squeeze never stopped before the release
};

/// One endpoint with a miss in steady state or a loss at any time.
struct EndpointMisses {
  std::string process, topic;
  telemetry::EndpointRole role = telemetry::EndpointRole::kReader;
  std::uint64_t deadline_misses_steady_state = 0;
  std::uint64_t samples_lost_steady_state = 0;
  std::uint64_t samples_lost_total = 0;
};

struct Summary {
  std::string scenario;
  /// "accepted", "rejected", "not finished" (calibrating) or "stored profile", "no profile".
  std::string calibration;
  std::string calibration_reason;  ///< empty: none
  bool ready = false;              ///< every channel calibrated, or the stored profiles in use
  LatencyStatsMs response_latency;
  std::vector<double> response_latency_trials_ms;
  bool object_present = false;
  std::optional<double> contact_detection_delay_ms;  ///< empty: no contact detected
  int false_contacts = 0;
  std::optional<double> contact_cue_latency_ms;  ///< empty: no cue after a detection
  int contact_cues = 0;
  std::optional<GripStats> grip_current;  ///< empty: no true contact
  int servo_overloads = 0;
  double max_rotation_deg = 0.0;
  std::vector<int> zones_visited;  ///< ascending
  int max_active_tactors = 0;
  std::uint64_t deadline_misses_steady_state = 0;
  std::uint64_t samples_lost_steady_state = 0;
  std::uint64_t samples_lost_including_startup = 0;
  std::vector<EndpointMisses> misses_by_endpoint;  ///< by process name, then endpoint order
  std::uint64_t observer_deadline_misses_steady_state = 0;  ///< of SessionSetup::observers
  std::uint64_t observer_samples_lost_steady_state = 0;
  LatencyStatsMs emg_to_bus_latency;
};

class SessionRecorder {
 public:
  explicit SessionRecorder(SessionSetup setup);

  void OnActivation(const ActivationSample& sample);
  void OnMotor(const MotorSample& sample);
  void OnContact(const ContactSample& sample);
  void OnTentacleZone(int zone);
  void OnTactors(const TactorSample& sample);
  void OnHealth(telemetry::ProcessHealth report);
  void OnCalibration(const CalibrationSample& sample);

  /// Forgets a previous answer about the stored profiles (before a LOAD request).
  void ResetProfileReady() { profile_ready_ = false; }
  /// From now on, misses and losses count as steady state: each process's last report is the
  /// baseline (at most one report period old, so nothing in steady state is missed).
  void BeginSteadyState() { health_start_ = health_now_; }

  /// Whether `process` has reported its health.
  bool HasReported(const std::string& process) const { return health_now_.count(process) > 0; }
  /// control answered that every channel has a usable stored profile of the user.
  bool profile_ready() const { return profile_ready_; }
  /// Why control has no usable stored profile of the user (empty: no such answer).
  const std::string& load_reason() const { return load_reason_; }

  Summary Summarize() const;

 private:
  SessionSetup setup_;
  bool intention_ = false;
  std::int64_t pending_onset_origin_ns_ = 0;  // crossing waiting for its first goal on the bus
  std::vector<double> response_ms_;
  std::vector<double> emg_to_bus_ms_;
  std::int64_t contact_time_ns_ = 0;
  std::int64_t detection_time_ns_ = 0;
  int false_contacts_ = 0;
  std::int64_t first_detection_ns_ = 0;  // of any detection, for the cue
  std::int64_t cue_ack_ns_ = 0;          // the first cue frame acknowledged after it
  // Cue frames acknowledged before any detection reached this process (bounded).
  static constexpr std::size_t kMaxEarlyCueAcks = 64;
  std::vector<std::int64_t> early_cue_acks_;
  int contact_cues_ = 0;
  bool in_cue_ = false;
  bool gripping_ = false;  // from the true detection until the user asks to uncoil
  bool released_ = false;
  bool holding_ = false;  // the squeeze has stopped
  double grip_max_ma_ = 0.0;
  std::vector<double> hold_ma_;
  std::map<std::uint32_t, bool> overloaded_;
  int servo_overloads_ = 0;
  double max_rotation_deg_ = 0.0;
  std::set<int> zones_;
  int max_active_tactors_ = 0;
  std::map<std::string, telemetry::ProcessHealth> health_start_, health_now_;
  std::set<std::uint32_t> channels_accepted_;
  std::string calibration_reason_;
  bool profile_ready_ = false;
  std::string load_reason_;
};

}  // namespace tentacle::session
