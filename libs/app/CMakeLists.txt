tentacle_cc_library(NAME app SRCS src/app.cc src/realtime.cc DEPS tentacle::transport tentacle::serial
  spdlog::spdlog Threads::Threads)
target_compile_definitions(tentacle_app PRIVATE TENTACLE_VERSION="${PROJECT_VERSION}")

tentacle_cc_test(NAME app_flags_test SRCS test/app_flags_test.cc DEPS tentacle::app LABELS unit)
