# ContactDetectorConfig from its text-format schema (detection_service.proto), for the detection
# service and tentacle-detect alike; apart from tentacle::detection so that stays protobuf-free.
tentacle_cc_library(NAME detection_settings SRCS src/contact_detector_settings.cc
  DEPS tentacle::detection tentacle::config)

tentacle_cc_test(NAME detection_settings_test SRCS test/contact_detector_settings_test.cc
  DEPS tentacle::detection_settings LABELS unit)
