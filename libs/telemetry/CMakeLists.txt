tentacle_cc_library(NAME telemetry
  SRCS src/latency_window.cc src/sequence_tracker.cc src/deadline_counter.cc src/rate_meter.cc)

tentacle_cc_test(NAME telemetry_test SRCS test/telemetry_test.cc DEPS tentacle::telemetry
  LABELS unit)
