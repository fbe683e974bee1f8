// The session summary as the JSON that tentacle-session prints (SUMMARY ...) and writes
// (--summary-json); the tests, deploy/bench-*.sh and the README read these keys.
#pragma once

#include <nlohmann/json.hpp>

#include "tentacle/session/session_recorder.h"

namespace tentacle::session {

/// {"scenario", "calibration", ["calibration_reason"], "response_latency_ms" {p50, p99, max,
/// trials}, "response_latency_trials_ms", "object_present", "contact_detected",
/// "contact_detection_delay_ms" (null when none), "false_contacts", "max_rotation_deg",
/// "zones_visited", "max_active_tactors", "deadline_misses_steady_state", "samples_lost" (steady
/// state), "samples_lost_including_startup", "misses_by_endpoint" [...], "observers" {the
/// observers' (the recorder's) steady-state "deadline_misses_steady_state", "samples_lost"},
/// "emg_to_bus_latency_ms" {p50, p99, max, samples}}; latencies in ms.
nlohmann::json ToJson(const Summary& summary);

}  // namespace tentacle::session
