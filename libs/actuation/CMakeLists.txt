tentacle_cc_library(NAME actuation SRCS src/command_gate.cc src/actuator.cc
  PRIVATE_DEPS spdlog::spdlog)

tentacle_cc_test(NAME command_gate_test SRCS test/command_gate_test.cc DEPS tentacle::actuation
  LABELS unit)
tentacle_cc_test(NAME actuator_test SRCS test/actuator_test.cc DEPS tentacle::actuation
  LABELS unit)
# Its own binary: tentacle::alloc_counter replaces the global operator new/delete.
tentacle_cc_test(NAME actuator_no_alloc_test SRCS test/actuator_no_alloc_test.cc
  DEPS tentacle::actuation tentacle::alloc_counter LABELS unit)
