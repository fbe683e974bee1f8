tentacle_cc_binary(NAME tentacle-geometry SRCS geometry_main.cc
  DEPS tentacle::geometry tentacle::app nlohmann_json::nlohmann_json)
