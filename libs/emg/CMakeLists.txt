# The EMG chain (per channel and multi-channel), the recording reader and the burst rule.
tentacle_cc_library(NAME emg
  SRCS src/emg_chain_config.cc src/emg_chain.cc src/burst_finder.cc
       src/recording_reader.cc
  DEPS tentacle::dsp PRIVATE_DEPS tentacle::textio)

tentacle_cc_test(NAME emg_test
  SRCS test/emg_chain_test.cc test/envelope_test.cc test/recording_reader_test.cc
       test/burst_finder_test.cc
  DEPS tentacle::emg LABELS unit)

# Its own binary: tentacle::alloc_counter replaces the global operator new/delete.
tentacle_cc_test(NAME emg_alloc_test SRCS test/emg_alloc_test.cc
  DEPS tentacle::emg tentacle::alloc_counter LABELS unit)

tentacle_cc_benchmark(NAME emg_chain_bench SRCS bench/emg_chain_bench.cc DEPS tentacle::emg)
