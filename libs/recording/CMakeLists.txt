# The recorder's logic without DDS: the hand-over queue, the MCAP writing thread, the metadata.
tentacle_cc_library(NAME recording
  SRCS src/sample_queue.cc src/recorder.cc src/session_metadata.cc src/delivery_batcher.cc
  DEPS tentacle::mcap tentacle::topic_catalog tentacle::textio spdlog::spdlog Threads::Threads)

tentacle_cc_test(NAME sample_queue_test SRCS test/sample_queue_test.cc
  DEPS tentacle::recording tentacle::alloc_counter LABELS unit)
tentacle_cc_test(NAME recorder_test SRCS test/recorder_test.cc DEPS tentacle::recording
  LABELS unit)
tentacle_cc_test(NAME delivery_batcher_test SRCS test/delivery_batcher_test.cc
  DEPS tentacle::recording LABELS unit)
tentacle_cc_benchmark(NAME recorder_bench SRCS bench/recorder_bench.cc
  DEPS tentacle::recording tentacle::msgs)
if(TARGET recorder_bench)
  target_include_directories(recorder_bench PRIVATE ${PROJECT_SOURCE_DIR}/libs/mcap/bench)
endif()
