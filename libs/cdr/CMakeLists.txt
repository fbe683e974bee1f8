# Generic CDR decoding driven by IDL text (docs/recording.md "Export and analysis"): pure C++, no
# middleware, no generated types; the tests compare it with the generated types.
tentacle_cc_library(NAME cdr SRCS src/idl.cc src/decoder.cc)

if(TENTACLE_BUILD_TESTS)
  # idl/*.idl read from the source tree, with header.idl inlined as in a recording's schemas.
  add_library(tentacle_cdr_test_idl STATIC test/idl_files.cc)
  add_library(tentacle::cdr_test_idl ALIAS tentacle_cdr_test_idl)
  target_include_directories(tentacle_cdr_test_idl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/test)
  target_compile_options(tentacle_cdr_test_idl PRIVATE ${TENTACLE_WARNINGS})
  target_compile_definitions(tentacle_cdr_test_idl PRIVATE
      TENTACLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

tentacle_cc_test(NAME cdr_test SRCS test/idl_test.cc test/decoder_test.cc
  DEPS tentacle::cdr LABELS unit)
# Every topic type serialized by its generated PubSubType (Fast CDR) and decoded generically.
tentacle_cc_test(NAME cdr_generated_types_test SRCS test/generated_types_test.cc
  DEPS tentacle::cdr tentacle::cdr_test_idl tentacle::msgs LABELS unit)
foreach(target cdr_test cdr_generated_types_test)
  if(TARGET ${target})
    target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
  endif()
endforeach()

add_subdirectory(fuzz)
