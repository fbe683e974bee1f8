// ContactEvent <-> its plain struct: detection writes it, haptics, control and the session read it.
#pragma once

#include <cstdint>

#include "detectionPubSubTypes.h"

namespace tentacle::translate {

enum class ContactKind { kDetected, kReleased };

struct ContactEvent {
  ContactKind kind = ContactKind::kDetected;
  std::uint8_t motor_id = 0;           ///< servo whose current triggered it
  std::int64_t detection_time_ns = 0;  ///< CLOCK_REALTIME of the motor sample that met the rule
  double slope_ma_s = 0.0;             ///< filtered-current slope at detection
  double threshold_ma_s = 0.0;         ///< mu + k sigma
  double baseline_mean_ma_s = 0.0;
  double baseline_std_ma_s = 0.0;
  double motor_rotation_deg = 0.0;
};

/// Fills every field of `out` but the header.
void ToMsg(const ContactEvent& event, msg::ContactEvent& out);
/// A kind beyond the IDL's reads as kReleased (no detection is invented).
ContactEvent FromMsg(const msg::ContactEvent& event);

}  // namespace tentacle::translate
