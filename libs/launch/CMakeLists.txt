tentacle_cc_library(NAME launch SRCS src/supervisor.cc src/kernel_workers.cc
  DEPS tentacle::config tentacle::process
  Threads::Threads)

tentacle_cc_test(NAME supervisor_test SRCS test/supervisor_test.cc DEPS tentacle::launch
  LABELS unit TIMEOUT 60)

# Changes the host's kernel workers (and puts them back): under the rig lock, so it never resets
# them under a running rig test.
tentacle_cc_test(NAME kernel_workers_test SRCS test/kernel_workers_test.cc DEPS tentacle::launch
  LABELS unit TIMEOUT 60 RESOURCE_LOCK rig)
