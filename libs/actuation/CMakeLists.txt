tentacle_cc_library(NAME actuation SRCS src/command_gate.cc)

tentacle_cc_test(NAME command_gate_test SRCS test/command_gate_test.cc DEPS tentacle::actuation
  LABELS unit)
