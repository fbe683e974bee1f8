# Calibration: rest + MVC/RVC phases to robust levels, the envelope-to-activation map, and the
# per-user profile store (Protobuf text through tentacle::config).
tentacle_cc_library(NAME calibration
  SRCS src/robust_stats.cc src/activation_map.cc src/calibrator.cc src/profile_store.cc
    src/calibrator_settings.cc
  DEPS tentacle::config tentacle::proto)

tentacle_cc_test(NAME calibration_test SRCS test/calibration_test.cc
  DEPS tentacle::calibration LABELS unit)
