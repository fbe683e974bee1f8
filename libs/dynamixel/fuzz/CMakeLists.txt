# libFuzzer target of the Protocol 2.0 decoder and the Fast Sync Read parser, and its replay test
# (docs/fuzzing.md). Added by libs/dynamixel/CMakeLists.txt (add_subdirectory(fuzz)), or until
# then with -DTENTACLE_FUZZ_EXTRA_DIRS=libs/dynamixel/fuzz.
include(Fuzzing)
tentacle_fuzz_target(NAME dynamixel_decoder_fuzz SRCS dynamixel_decoder_fuzz.cc
  DEPS tentacle::dynamixel CORPUS_SRCS dynamixel_decoder_corpus_test.cc)
