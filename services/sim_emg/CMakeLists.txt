# tentacle-sim-emg: the acquisition board simulated on a pty (docs/acquisition-board.md).
tentacle_cc_binary(NAME tentacle-sim-emg
  SRCS sim_emg_main.cc sample_source.cc frame_queue.cc board_clock.cc
  DEPS tentacle::cli tentacle::board tentacle::board_scenario tentacle::config tentacle::serial
       nlohmann_json::nlohmann_json spdlog::spdlog)

# The real binary as a process, read through the real host reader.
tentacle_cc_test(NAME sim_emg_test SRCS test/sim_emg_test.cc test/sim_emg_replay_test.cc
  DEPS tentacle::board tentacle::test_support nlohmann_json::nlohmann_json
  LABELS multiprocess TIMEOUT 120)
if(TARGET sim_emg_test)
  add_dependencies(sim_emg_test tentacle-sim-emg)
endif()
