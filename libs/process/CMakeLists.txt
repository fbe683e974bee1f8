# Child processes (fork/exec, pipes, signals, waits with a timeout, reaping): the launcher's
# supervisor, the bus benchmark and the multi-process tests all start processes through it.
tentacle_cc_library(NAME process SRCS src/child.cc DEPS Threads::Threads)

tentacle_cc_test(NAME process_test SRCS test/child_test.cc DEPS tentacle::process
  LABELS unit TIMEOUT 60)
