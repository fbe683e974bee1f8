# tentacle-sim-band: the tactor band on a pty, with a CSV log of every tactor event
# (docs/tactor-band.md).
tentacle_cc_binary(NAME tentacle-sim-band SRCS sim_band_main.cc tactor_log.cc
  DEPS tentacle::band tentacle::serial tentacle::cli nlohmann_json::nlohmann_json spdlog::spdlog)

# The simulator as a process, and the host driver against it.
tentacle_cc_test(NAME sim_band_test SRCS test/sim_band_test.cc
  DEPS tentacle::band tentacle::test_support LABELS multiprocess TIMEOUT 120)
tentacle_cc_test(NAME band_driver_sim_test SRCS test/driver_sim_test.cc
  DEPS tentacle::band tentacle::test_support LABELS multiprocess TIMEOUT 120)
foreach(test sim_band_test band_driver_sim_test)
  if(TARGET ${test})
    target_include_directories(${test} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
    add_dependencies(${test} tentacle-sim-band)
  endif()
endforeach()
