# tentacle-export: an MCAP recording as one CSV per topic (docs/recording.md).
tentacle_cc_binary(NAME tentacle-export SRCS export_main.cc
  DEPS tentacle::cli tentacle::exporter spdlog::spdlog)

# Runs the real binary (and deploy/plot-recording.py) on recordings it writes with the Writer.
tentacle_cc_test(NAME export_tool_test SRCS test/export_tool_test.cc
  DEPS tentacle::exporter_test_recording tentacle::test_support LABELS tool TIMEOUT 180)
if(TARGET export_tool_test)
  add_dependencies(export_tool_test tentacle-export)
endif()
