# libFuzzer target of the Foxglove client-message parser, and its replay test (docs/fuzzing.md).
include(Fuzzing)
tentacle_fuzz_target(NAME web_protocol_fuzz SRCS web_protocol_fuzz.cc DEPS tentacle::web_protocol
  CORPUS_SRCS web_protocol_corpus_test.cc)
