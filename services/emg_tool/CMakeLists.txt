# tentacle-emg: the EMG chain over a recording, offline.
tentacle_cc_binary(NAME tentacle-emg SRCS emg_tool_main.cc
  DEPS tentacle::cli tentacle::emg tentacle::calibration tentacle::config spdlog::spdlog)

# Runs the real binary as a process (on tests/data/biosppy-emg_1.txt and on files it writes).
tentacle_cc_test(NAME emg_tool_test SRCS test/emg_tool_test.cc test/emg_tool_input_test.cc
  DEPS tentacle::emg tentacle::dsp tentacle::test_support LABELS multiprocess TIMEOUT 180)
if(TARGET emg_tool_test)
  add_dependencies(emg_tool_test tentacle-emg)
endif()
