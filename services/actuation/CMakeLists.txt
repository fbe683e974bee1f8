tentacle_cc_binary(NAME tentacle-actuation SRCS actuation_main.cc
  DEPS tentacle::app tentacle::actuation tentacle::dynamixel tentacle::config)
