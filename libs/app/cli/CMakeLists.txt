# Flags, --help/--version/--log-level, the log format, SIGINT/SIGTERM, real time: no DDS.
tentacle_cc_library(NAME cli SRCS src/flags.cc src/cli.cc src/stop_signal.cc src/realtime.cc
  DEPS tentacle::serial spdlog::spdlog Threads::Threads)
target_compile_definitions(tentacle_cli PRIVATE TENTACLE_VERSION="${PROJECT_VERSION}")

tentacle_cc_test(NAME cli_test SRCS test/cli_test.cc DEPS tentacle::cli LABELS unit)
