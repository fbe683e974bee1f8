tentacle_cc_binary(NAME tentacle-actuation
  SRCS actuation_main.cc actuation_config.cc actuation_translate.cc
  DEPS tentacle::app tentacle::actuation tentacle::dynamixel tentacle::config)
