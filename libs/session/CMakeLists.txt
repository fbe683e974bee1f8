# Session: what a scripted session measures on a live rig (response trials, contact delay,
# steady-state misses and losses, zones, tactors) from plain samples, its timeline from the
# scenario, and the summary JSON. No middleware: tentacle-session feeds it.
tentacle_cc_library(NAME session
  SRCS src/session_recorder.cc src/session_plan.cc src/summary_json.cc src/motor_log.cc
  DEPS tentacle::telemetry tentacle::proto nlohmann_json::nlohmann_json)

tentacle_cc_test(NAME session_test SRCS test/session_test.cc DEPS tentacle::session LABELS unit)
