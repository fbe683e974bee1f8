// The one table of per-topic QoS for every Tentacle topic.
//
// Plain data, no DDS types: the transport turns an entry into Fast DDS QoS (qos_convert.cc), and
// a Fast DDS XML profile named after the topic replaces the entry without a rebuild.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace tentacle::transport {

namespace topic {
inline constexpr std::string_view kEmgRaw = "tentacle/emg/raw";
inline constexpr std::string_view kEmgEnvelope = "tentacle/emg/envelope";
inline constexpr std::string_view kActivation = "tentacle/control/activation";
inline constexpr std::string_view kVelocityCommand = "tentacle/control/velocity_command";
inline constexpr std::string_view kMotorState = "tentacle/actuation/motor_state";
inline constexpr std::string_view kContact = "tentacle/detection/contact";
inline constexpr std::string_view kTentacleState = "tentacle/kinematics/state";
inline constexpr std::string_view kTactorCommand = "tentacle/haptics/tactor_command";
inline constexpr std::string_view kTactorState = "tentacle/haptics/tactor_state";
inline constexpr std::string_view kCalibrationRequest = "tentacle/control/calibration_request";
inline constexpr std::string_view kCalibrationState = "tentacle/control/calibration_state";
inline constexpr std::string_view kHealth = "tentacle/health";
}  // namespace topic

enum class Reliability { kBestEffort, kReliable };
enum class Durability { kVolatile, kTransientLocal };
/// kManualByTopic: a writer is alive while it writes (or asserts) within the lease; catches a
/// dead or hung process one lease after its last sample. kAutomatic: alive while the process runs.
enum class Liveliness { kAutomatic, kManualByTopic };

struct TopicQos {
  std::string topic;
  double deadline_ms = 0.0;  ///< 0: no deadline
  Reliability reliability = Reliability::kReliable;
  int history_depth = 10;  ///< KEEP_LAST depth
  Durability durability = Durability::kVolatile;
  Liveliness liveliness = Liveliness::kAutomatic;
  double lease_ms = 0.0;         ///< liveliness lease; 0: infinite
  double nominal_rate_hz = 0.0;  ///< documented publication rate (0: on event)
  /// Rate at which the writer asserts liveliness besides writing (0: only by writing).
  double liveliness_assert_hz = 0.0;
};

/// Every Tentacle topic with its QoS.
const std::vector<TopicQos>& QosTable();

/// The table entry of `topic`; a topic outside the table gets reliable, depth 10, no deadline,
/// automatic liveliness (so users can add their own topics).
TopicQos QosFor(std::string_view topic);

/// True when `topic` is in the table.
bool IsKnownTopic(std::string_view topic);

/// Checks an entry for consistency; returns an empty string when valid, otherwise what is wrong
/// (e.g. a manual liveliness lease shorter than the deadline, a non-positive history depth).
std::string Validate(const TopicQos& qos);

}  // namespace tentacle::transport
