tentacle_cc_library(NAME monitor SRCS src/health_board.cc
  DEPS tentacle::telemetry nlohmann_json::nlohmann_json)

tentacle_cc_test(NAME health_board_test SRCS test/health_board_test.cc DEPS tentacle::monitor
  LABELS unit)
