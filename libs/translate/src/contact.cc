// ContactEvent translator (contact.h).
#include "tentacle/translate/contact.h"

namespace tentacle::translate {

void ToMsg(const ContactEvent& e, msg::ContactEvent& out) {
  out.kind(e.kind == ContactKind::kDetected ? msg::CONTACT_DETECTED : msg::CONTACT_RELEASED);
  out.motor_id(e.motor_id);
  out.detection_time_ns(e.detection_time_ns);
  out.slope_ma_s(static_cast<float>(e.slope_ma_s));
  out.threshold_ma_s(static_cast<float>(e.threshold_ma_s));
  out.baseline_mean_ma_s(static_cast<float>(e.baseline_mean_ma_s));
  out.baseline_std_ma_s(static_cast<float>(e.baseline_std_ma_s));
  out.motor_rotation_deg(static_cast<float>(e.motor_rotation_deg));
}

ContactEvent FromMsg(const msg::ContactEvent& e) {
  ContactEvent out;
  out.kind = e.kind() == msg::CONTACT_DETECTED ? ContactKind::kDetected : ContactKind::kReleased;
  out.motor_id = e.motor_id();
  out.detection_time_ns = e.detection_time_ns();
  out.slope_ma_s = e.slope_ma_s();
  out.threshold_ma_s = e.threshold_ma_s();
  out.baseline_mean_ma_s = e.baseline_mean_ma_s();
  out.baseline_std_ma_s = e.baseline_std_ma_s();
  out.motor_rotation_deg = e.motor_rotation_deg();
  return out;
}

}  // namespace tentacle::translate
