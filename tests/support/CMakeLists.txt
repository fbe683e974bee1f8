add_library(tentacle_test_support STATIC process.cc monitor_stream.cc json_file.cc
  stall_witness.cc)
add_library(tentacle::test_support ALIAS tentacle_test_support)
target_include_directories(tentacle_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(tentacle_test_support PRIVATE ${TENTACLE_WARNINGS})
target_link_libraries(tentacle_test_support PUBLIC tentacle::process Threads::Threads
  nlohmann_json::nlohmann_json)
target_compile_definitions(tentacle_test_support PRIVATE TENTACLE_BIN_DIR="${CMAKE_BINARY_DIR}/bin")

# Counting replacements of the global operator new/delete, for the tests that prove a hot path
# allocates nothing (alloc_counter.h). An object library, so a binary that links it always gets
# the replacements; the libraries' tests link it by name (resolved when the build is generated).
add_library(tentacle_alloc_counter OBJECT alloc_counter.cc)
add_library(tentacle::alloc_counter ALIAS tentacle_alloc_counter)
target_include_directories(tentacle_alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(tentacle_alloc_counter PRIVATE ${TENTACLE_WARNINGS})

# What the fuzz replay tests share (fuzz_corpus.h); cmake/Fuzzing.cmake links it into each one.
add_library(tentacle_fuzz_corpus STATIC fuzz_corpus.cc)
add_library(tentacle::fuzz_corpus ALIAS tentacle_fuzz_corpus)
target_include_directories(tentacle_fuzz_corpus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(tentacle_fuzz_corpus PRIVATE ${TENTACLE_WARNINGS})
target_link_libraries(tentacle_fuzz_corpus PUBLIC GTest::gtest)

# Header-only helpers of the libraries' unit tests (expect_invalid.h).
add_library(tentacle_test_expect INTERFACE)
add_library(tentacle::test_expect ALIAS tentacle_test_expect)
target_include_directories(tentacle_test_expect INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tentacle_test_expect INTERFACE GTest::gtest)

# Foxglove's @mcap/core as the independent reader of our files (mcap_core_check.h).
add_library(tentacle_mcap_core_check STATIC mcap_core_check.cc)
add_library(tentacle::mcap_core_check ALIAS tentacle_mcap_core_check)
target_include_directories(tentacle_mcap_core_check PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(tentacle_mcap_core_check PRIVATE ${TENTACLE_WARNINGS})
target_link_libraries(tentacle_mcap_core_check PUBLIC GTest::gtest)
