tentacle_cc_binary(NAME tentacle-session SRCS session_main.cc
  DEPS tentacle::app tentacle::config nlohmann_json::nlohmann_json)
