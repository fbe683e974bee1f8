# tentacle-sim-dynamixel: two simulated XM430-W210-R on a pty, the plant behind them
# (docs/simulator-dynamixel.md).
tentacle_cc_binary(NAME tentacle-sim-dynamixel
  SRCS sim_dynamixel_main.cc simulated_bus.cc scenario_plant.cc
  DEPS tentacle::dynamixel_sim tentacle::plant tentacle::serial tentacle::config
       tentacle::geometry tentacle::cli spdlog::spdlog)

# Bus cycles per second of the real driver against the simulator (docs/simulator-dynamixel.md).
tentacle_cc_binary(NAME tentacle-bench-bus SRCS bus_speed.cc
  DEPS tentacle::dynamixel tentacle::serial tentacle::process tentacle::cli)
add_dependencies(tentacle-bench-bus tentacle-sim-dynamixel)

# The plant through a scenario offline: CSV and the figures of docs/simulator-dynamixel.md.
# The goal velocity is libs/control's law and the filter the detector's low-pass, so the figures
# show what the rig would do.
tentacle_cc_binary(NAME tentacle-plant-trace
  SRCS plant_trace.cc plant_trace_run.cc svg_plot.cc scenario_plant.cc
  DEPS tentacle::plant tentacle::config tentacle::geometry tentacle::control tentacle::detection
       tentacle::cli)

# Every file in deploy/scenarios/ through the strict loader.
tentacle_cc_test(NAME scenario_files_test SRCS test/scenario_files_test.cc scenario_plant.cc
  DEPS tentacle::config tentacle::plant tentacle::geometry LABELS unit)
if(TARGET scenario_files_test)
  target_include_directories(scenario_files_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()

# The simulator as a process, driven by the real driver.
tentacle_cc_test(NAME sim_dynamixel_test
  SRCS test/sim_dynamixel_test.cc test/sim_dynamixel_physics_test.cc
  DEPS tentacle::dynamixel tentacle::serial tentacle::test_support nlohmann_json::nlohmann_json
  LABELS multiprocess TIMEOUT 120)
if(TARGET sim_dynamixel_test)
  add_dependencies(sim_dynamixel_test tentacle-sim-dynamixel)
endif()

# The offline trace against the scenario files (the law, the travel limit, the contact).
tentacle_cc_test(NAME plant_trace_run_test
  SRCS test/plant_trace_run_test.cc plant_trace_run.cc scenario_plant.cc
  DEPS tentacle::config tentacle::plant tentacle::geometry tentacle::control tentacle::detection
  LABELS unit)
if(TARGET plant_trace_run_test)
  target_include_directories(plant_trace_run_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()
