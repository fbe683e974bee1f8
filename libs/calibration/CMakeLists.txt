# Calibration: rest + MVC/RVC phases to robust levels, the envelope-to-activation map, the
# per-user profile store (Protobuf text through tentacle::config), and control's coordination of
# users, profiles and calibrations.
tentacle_cc_library(NAME calibration
  SRCS src/robust_stats.cc src/activation_map.cc src/calibrator.cc src/profile_store.cc
    src/calibrator_settings.cc src/calibration_coordinator.cc
  DEPS tentacle::config tentacle::proto PRIVATE_DEPS fmt::fmt)

tentacle_cc_test(NAME calibration_test SRCS test/calibration_test.cc
  DEPS tentacle::calibration tentacle::test_expect LABELS unit)
tentacle_cc_test(NAME calibration_coordinator_test SRCS test/calibration_coordinator_test.cc
  DEPS tentacle::calibration tentacle::alloc_counter LABELS unit)
