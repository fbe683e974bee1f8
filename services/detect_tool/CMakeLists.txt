# tentacle-detect: the contact detector offline over a CSV motor log (docs/detection.md).
tentacle_cc_binary(NAME tentacle-detect SRCS detect_main.cc
  DEPS tentacle::cli tentacle::detection_settings nlohmann_json::nlohmann_json spdlog::spdlog)

# Runs the real binary as a process on logs it writes.
tentacle_cc_test(NAME detect_tool_test
  SRCS test/detect_tool_test.cc test/detect_tool_input_test.cc
  DEPS tentacle::detection tentacle::test_support nlohmann_json::nlohmann_json
  LABELS tool TIMEOUT 120)
if(TARGET detect_tool_test)
  target_include_directories(detect_tool_test PRIVATE
      ${PROJECT_SOURCE_DIR}/libs/detection/test)
  add_dependencies(detect_tool_test tentacle-detect)
endif()
