tentacle_cc_binary(NAME tentacle-replay SRCS replay_main.cc
  DEPS tentacle::app tentacle::replay tentacle::recording)
