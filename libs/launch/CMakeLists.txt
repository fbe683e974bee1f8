tentacle_cc_library(NAME launch SRCS src/supervisor.cc DEPS tentacle::config Threads::Threads)

tentacle_cc_test(NAME supervisor_test SRCS test/supervisor_test.cc DEPS tentacle::launch
  LABELS unit TIMEOUT 60)
