tentacle_cc_binary(NAME tentacle-actuation
  SRCS actuation_main.cc actuation_config.cc
  DEPS tentacle::app tentacle::actuation tentacle::dynamixel tentacle::config tentacle::translate)
