tentacle_cc_library(NAME transport
  SRCS src/qos_table.cc src/qos_convert.cc src/health_translate.cc src/participant.cc
       src/node.cc src/endpoint_monitor.cc src/writer_core.cc src/reader_core.cc
       src/health_reporter.cc src/raw_endpoints.cc src/shared_memory.cc
  DEPS tentacle::msgs tentacle::telemetry fastrtps spdlog::spdlog Threads::Threads
  PRIVATE_DEPS tentacle::security)

tentacle_cc_test(NAME qos_table_test SRCS test/qos_table_test.cc DEPS tentacle::transport
  LABELS unit)
tentacle_cc_test(NAME participant_test SRCS test/participant_test.cc DEPS tentacle::transport
  LABELS unit)
tentacle_cc_test(NAME msg_traits_test SRCS test/msg_traits_test.cc DEPS tentacle::transport
  LABELS unit)
tentacle_cc_test(NAME health_translate_test SRCS test/health_translate_test.cc
  DEPS tentacle::transport LABELS unit)
tentacle_cc_test(NAME transport_inprocess_test SRCS test/transport_inprocess_test.cc
  DEPS tentacle::transport LABELS dds TIMEOUT 120)
tentacle_cc_test(NAME qos_profiles_example_test SRCS test/qos_profiles_example_test.cc
  DEPS tentacle::transport LABELS dds TIMEOUT 60)
tentacle_cc_test(NAME shared_memory_test SRCS test/shared_memory_test.cc DEPS tentacle::transport
  LABELS unit)
