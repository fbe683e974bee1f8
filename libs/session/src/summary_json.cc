// Summary -> JSON (summary_json.h).
#include "tentacle/session/summary_json.h"

namespace tentacle::session {
namespace {

nlohmann::json Latency(const LatencyStatsMs& stats, const char* count_key) {
  return {{"p50", stats.p50_ms},
          {"p99", stats.p99_ms},
          {"max", stats.max_ms},
          {count_key, stats.count}};
}

nlohmann::json Optional(const std::optional<double>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

nlohmann::json Grip(const std::optional<GripStats>& grip) {
  if (!grip) return nullptr;
  return {{"max", grip->max_ma}, {"steady", Optional(grip->steady_ma)}};
}

}  // namespace

nlohmann::json ToJson(const Summary& s) {
  nlohmann::json by_endpoint = nlohmann::json::array();
  for (const auto& e : s.misses_by_endpoint) {
    by_endpoint.push_back(
        {{"process", e.process},
         {"topic", e.topic},
         {"role", e.role == telemetry::EndpointRole::kWriter ? "writer" : "reader"},
         {"deadline_misses_steady_state", e.deadline_misses_steady_state},
         {"samples_lost_steady_state", e.samples_lost_steady_state},
         {"samples_lost_total", e.samples_lost_total}});
  }
  nlohmann::json j = {{"scenario", s.scenario},
                      {"calibration", s.calibration},
                      {"response_latency_ms", Latency(s.response_latency, "trials")},
                      {"response_latency_trials_ms", s.response_latency_trials_ms},
                      {"object_present", s.object_present},
                      {"contact_detected", s.contact_detection_delay_ms.has_value()},
                      {"contact_detection_delay_ms", Optional(s.contact_detection_delay_ms)},
                      {"false_contacts", s.false_contacts},
                      {"contact_cue_latency_ms", Optional(s.contact_cue_latency_ms)},
                      {"contact_cues", s.contact_cues},
                      {"grip_current_ma", Grip(s.grip_current)},
                      {"servo_overloads", s.servo_overloads},
                      {"max_rotation_deg", s.max_rotation_deg},
                      {"zones_visited", s.zones_visited},
                      {"max_active_tactors", s.max_active_tactors},
                      {"deadline_misses_steady_state", s.deadline_misses_steady_state},
                      {"samples_lost", s.samples_lost_steady_state},
                      {"samples_lost_including_startup", s.samples_lost_including_startup},
                      {"misses_by_endpoint", std::move(by_endpoint)},
                      {"observers",
                       {{"deadline_misses_steady_state", s.observer_deadline_misses_steady_state},
                        {"samples_lost", s.observer_samples_lost_steady_state}}},
                      {"emg_to_bus_latency_ms", Latency(s.emg_to_bus_latency, "samples")}};
  if (!s.calibration_reason.empty()) j["calibration_reason"] = s.calibration_reason;
  return j;
}

}  // namespace tentacle::session
