// tentacle-detection: contact events from the motor current. Every motor-state sample of the
// watched servos goes through the slope detector (mu + k sigma of the baseline slope, more than
// N consecutive grid points, docs/detection.md), placed in time by its bus_time_ns, with the
// servo's goal velocity as the motion signal; a detection is published as CONTACT_DETECTED, and
// the end of that motion as CONTACT_RELEASED.
#include <map>
#include <mutex>

#include <spdlog/spdlog.h>

#include "tentacle/app/service.h"
#include "tentacle/config/detection_service.pb.h"
#include "tentacle/config/text_config.h"
#include "tentacle/detection/contact_detector.h"
#include "tentacle/detection/contact_detector_settings.h"
#include "tentacle/detection/motor_feed.h"
#include "tentacle/translate/contact.h"
#include "tentacle/translate/motor_state.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/writer.h"

namespace {

namespace msg = tentacle::msg;
namespace transport = tentacle::transport;
namespace detection = tentacle::detection;
namespace translate = tentacle::translate;

class DetectionService {
 public:
  DetectionService(const tentacle::config::DetectionServiceConfig& config, transport::Node& node)
      : detector_config_(detection::ContactDetectorConfigFromSettings(config.detector())),
        coil_only_(config.coil_only()) {
    if (config.motor_ids_size() == 0) {
      watched_.emplace(1, detection::ContactDetector(detector_config_));
    }
    for (auto id : config.motor_ids()) {
      watched_.emplace(static_cast<std::uint8_t>(id), detection::ContactDetector(detector_config_));
    }
    start_ns_ = transport::RealtimeNs();
    writer_ = node.CreateWriter<msg::ContactEvent>(transport::topic::kContact);
    reader_ = node.CreateReader<msg::MotorState>(
        transport::topic::kMotorState,
        [this](const msg::MotorState& m, const transport::ReceiveInfo&) { OnMotorState(m); });
    spdlog::info("detection running on domain {}", node.domain_id());
  }

 private:
  void OnMotorState(const msg::MotorState& state) {
    const tentacle::actuation::MotorSample m = translate::FromMsg(state);
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = watched_.find(m.motor_id);
    if (it == watched_.end() || m.bus_time_ns == 0) return;
    detection::ContactDetector& detector = it->second;
    const auto before = detector.phase();
    const auto gaps_before = detector.gaps();
    // The goal velocity (positive while coiling, the actuation sign convention) decides what a
    // motion is; the present one models the current the motion itself needs (motor_feed.h).
    auto hit = detection::FeedMotorState(detector, start_ns_, m.bus_time_ns, m.current_ma,
                                         m.goal_velocity_rad_s, m.velocity_rad_s, coil_only_);
    if (detector.gaps() != gaps_before) {
      spdlog::debug("servo {}: no motor state for more than {} s; detector restarted", m.motor_id,
                    detector_config_.max_gap_s);
    }
    if (detector.phase() != before) {
      spdlog::debug(
          "servo {} at {:.0f} deg: {} -> {} (mu {:.0f}, sigma {:.0f}, threshold {:.0f} "
          "mA/s; slope {:.0f} mA/s, current {:.0f} mA)",
          m.motor_id, m.rotation_deg, detection::PhaseName(before),
          detection::PhaseName(detector.phase()), detector.mean_ma_s(), detector.std_ma_s(),
          detector.threshold_ma_s(), detector.slope_ma_s(), detector.filtered_ma());
    }
    if (hit) {
      event_ = {translate::ContactKind::kDetected,
                m.motor_id,
                m.bus_time_ns,
                hit->slope_ma_s,
                hit->threshold_ma_s,
                hit->mean_ma_s,
                hit->std_ma_s,
                m.rotation_deg};
      translate::ToMsg(event_, event_msg_);
      writer_->Write(event_msg_, state.header().origin_time_ns());
      spdlog::info(
          "contact on servo {} at {:.0f} deg: slope {:.0f} mA/s over threshold {:.0f} "
          "(mu {:.0f}, sigma {:.0f})",
          m.motor_id, m.rotation_deg, hit->slope_ma_s, hit->threshold_ma_s, hit->mean_ma_s,
          hit->std_ma_s);
    }
    // A sample after a gap can complete the detection on the points inside the gap and then end
    // the motion, so a detection and its release may come from the same sample.
    const bool was_detected = hit || before == detection::Phase::kDetected;
    if (was_detected && detector.phase() != detection::Phase::kDetected) {
      event_.kind = translate::ContactKind::kReleased;
      event_.motor_id = m.motor_id;
      event_.detection_time_ns = m.bus_time_ns;
      event_.motor_rotation_deg = m.rotation_deg;
      translate::ToMsg(event_, event_msg_);
      writer_->Write(event_msg_);
      spdlog::info("motion of servo {} ended: contact released", m.motor_id);
    }
  }

  detection::ContactDetectorConfig detector_config_;
  bool coil_only_ = true;
  std::map<std::uint8_t, detection::ContactDetector> watched_;
  std::int64_t start_ns_ = 0;
  std::mutex mutex_;
  translate::ContactEvent event_;  // a release keeps the detection's slope and baseline
  msg::ContactEvent event_msg_;
  std::unique_ptr<transport::Writer<msg::ContactEvent>> writer_;
  std::unique_ptr<transport::Reader<msg::MotorState>> reader_;
};

}  // namespace

int main(int argc, char** argv) {
  tentacle::app::App app("tentacle-detection", "Contact events from the motor-current slope.");
  // The slope runs in the motor state's listener (docs/realtime.md).
  app.UseRealtime(60, /*has_loop=*/false);
  return tentacle::app::RunService<DetectionService, tentacle::config::DetectionServiceConfig>(
      app, argc, argv, [](tentacle::config::DetectionServiceConfig& config) {
        detection::ContactDetectorConfigFromSettings(config.detector());
      });
}
