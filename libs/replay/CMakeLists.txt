# tentacle-replay's logic without DDS: the plan against the topic catalog, the reorder buffer and
# the pacing (docs/recording.md "Replay").
tentacle_cc_library(NAME replay SRCS src/replayer.cc
  DEPS tentacle::mcap tentacle::cdr tentacle::topic_catalog)

tentacle_cc_test(NAME replayer_test SRCS test/replayer_test.cc
  DEPS tentacle::replay tentacle::msgs tentacle::alloc_counter LABELS unit)
