# libFuzzer target of the IDL parser and the CDR decoder, and its replay test (docs/fuzzing.md).
include(Fuzzing)
tentacle_fuzz_target(NAME cdr_decoder_fuzz SRCS cdr_decoder_fuzz.cc ../test/idl_files.cc
  DEPS tentacle::cdr CORPUS_SRCS cdr_decoder_corpus_test.cc)
# The corpus is made of real samples serialized by the generated types.
if(TARGET cdr_decoder_fuzz_replay)
  target_link_libraries(cdr_decoder_fuzz_replay PRIVATE tentacle::msgs)
  target_include_directories(cdr_decoder_fuzz_replay PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../test)
endif()
if(TARGET cdr_decoder_fuzz)
  target_compile_definitions(cdr_decoder_fuzz PRIVATE TENTACLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(cdr_decoder_fuzz PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../test)
endif()
