tentacle_cc_binary(NAME tentacle-record SRCS record_main.cc
  DEPS tentacle::app tentacle::recording tentacle::mcap)
