tentacle_cc_binary(NAME tentacle-haptics SRCS haptics_main.cc
  DEPS tentacle::app tentacle::band tentacle::haptics tentacle::geometry tentacle::config
  tentacle::translate)
