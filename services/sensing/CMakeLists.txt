tentacle_cc_binary(NAME tentacle-sensing SRCS sensing_main.cc
  DEPS tentacle::app tentacle::board tentacle::emg tentacle::config tentacle::translate)
