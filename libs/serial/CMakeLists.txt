tentacle_cc_library(NAME serial SRCS src/serial_port.cc src/baud.cc src/pty.cc
  src/latency_timer.cc)

tentacle_cc_test(NAME serial_test SRCS test/serial_test.cc DEPS tentacle::serial LABELS unit)
