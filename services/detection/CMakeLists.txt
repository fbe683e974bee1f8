tentacle_cc_binary(NAME tentacle-detection SRCS detection_main.cc
  DEPS tentacle::app tentacle::detection_settings tentacle::config tentacle::translate)
