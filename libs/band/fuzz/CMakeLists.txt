# libFuzzer target of the band decoder and band logic, and its replay test (docs/fuzzing.md).
include(Fuzzing)
tentacle_fuzz_target(NAME band_decoder_fuzz SRCS band_decoder_fuzz.cc DEPS tentacle::band
  CORPUS_SRCS band_decoder_corpus_test.cc)
