tentacle_cc_binary(NAME tentacle-session SRCS session_main.cc session_translate.cc
  DEPS tentacle::app tentacle::config tentacle::session tentacle::translate tentacle::textio)
