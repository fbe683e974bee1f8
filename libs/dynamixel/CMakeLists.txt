tentacle_cc_library(NAME dynamixel
  SRCS src/protocol.cc src/control_table.cc src/bus.cc src/xm430_driver.cc
  src/xm430_servo_pair.cc DEPS tentacle::serial tentacle::actuation)

tentacle_cc_test(NAME dynamixel_protocol_test SRCS test/protocol_test.cc
  DEPS tentacle::dynamixel LABELS unit)
add_subdirectory(fuzz)
tentacle_cc_test(NAME dynamixel_bus_test SRCS test/bus_test.cc DEPS tentacle::dynamixel LABELS unit)
