tentacle_cc_library(NAME transport
  SRCS src/qos_table.cc src/qos_convert.cc src/health_translate.cc src/node.cc
  DEPS tentacle::msgs tentacle::telemetry fastrtps spdlog::spdlog Threads::Threads)

tentacle_cc_test(NAME qos_table_test SRCS test/qos_table_test.cc DEPS tentacle::transport
  LABELS unit)
tentacle_cc_test(NAME health_translate_test SRCS test/health_translate_test.cc
  DEPS tentacle::transport LABELS unit)
tentacle_cc_test(NAME transport_inprocess_test SRCS test/transport_inprocess_test.cc
  DEPS tentacle::transport LABELS dds TIMEOUT 120)
tentacle_cc_test(NAME qos_profiles_example_test SRCS test/qos_profiles_example_test.cc
  DEPS tentacle::transport LABELS dds TIMEOUT 60)
