# Simulated XM430-W210 servos: control-table memory, firmware and the bus endpoint that answers
# decoded instruction packets (docs/simulator-dynamixel.md).
tentacle_cc_library(NAME dynamixel_sim
  SRCS src/control_table_memory.cc src/servo.cc src/endpoint.cc
  DEPS tentacle::dynamixel tentacle::plant)

tentacle_cc_test(NAME dynamixel_sim_test SRCS test/servo_endpoint_test.cc
  DEPS tentacle::dynamixel_sim LABELS unit)
# Its own binary: tentacle::alloc_counter replaces the global operator new/delete to count
# allocations.
tentacle_cc_test(NAME dynamixel_sim_no_alloc_test SRCS test/no_alloc_test.cc
  DEPS tentacle::dynamixel_sim tentacle::alloc_counter LABELS unit)
