tentacle_cc_binary(NAME tentacle-geometry SRCS geometry_main.cc
  DEPS tentacle::geometry tentacle::cli nlohmann_json::nlohmann_json)
