tentacle_cc_binary(NAME tentacle-control SRCS control_main.cc
  DEPS tentacle::app tentacle::calibration tentacle::control tentacle::config tentacle::translate)
