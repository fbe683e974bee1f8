# An MCAP recording as one CSV per topic, decoded with the file's own schemas (libs/cdr);
# docs/recording.md "Export and analysis". No middleware.
tentacle_cc_library(NAME exporter SRCS src/csv_export.cc DEPS tentacle::cdr tentacle::mcap)

if(TENTACLE_BUILD_TESTS)
  # The grasp recording the export tests (and services/export's tool test) read.
  add_library(tentacle_exporter_test_recording STATIC test/test_recording.cc)
  add_library(tentacle::exporter_test_recording ALIAS tentacle_exporter_test_recording)
  target_include_directories(tentacle_exporter_test_recording PUBLIC
      ${CMAKE_CURRENT_SOURCE_DIR}/test)
  target_compile_options(tentacle_exporter_test_recording PRIVATE ${TENTACLE_WARNINGS})
  target_link_libraries(tentacle_exporter_test_recording PUBLIC tentacle::mcap
      PRIVATE tentacle::msgs tentacle::cdr_test_idl)
endif()
tentacle_cc_test(NAME exporter_test SRCS test/csv_export_test.cc
  DEPS tentacle::exporter tentacle::exporter_test_recording LABELS unit)
