# One helper per kind of target, so every target gets the same warnings, alias and registration.
#
#   tentacle_cc_library(NAME name SRCS ... [HDRS_DIR dir] DEPS ...)   -> tentacle::name
#   tentacle_cc_binary(NAME name SRCS ... DEPS ...)                    -> executable `name`
#   tentacle_cc_test(NAME name SRCS ... DEPS ... [LABELS ...] [TIMEOUT s] [RUN_SERIAL]
#                    [RESOURCE_LOCK name])   RESOURCE_LOCK rig: a whole-rig test, never two at once
#   tentacle_cc_benchmark(NAME name SRCS ... DEPS ...)

set(TENTACLE_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
    -Wcast-align -Woverloaded-virtual -Wconversion -Wno-sign-conversion -Wnull-dereference
    -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
if(TENTACLE_WERROR)
  list(APPEND TENTACLE_WARNINGS -Werror)
endif()

function(tentacle_cc_library)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(tentacle_${ARG_NAME} STATIC ${ARG_SRCS})
  add_library(tentacle::${ARG_NAME} ALIAS tentacle_${ARG_NAME})
  target_include_directories(tentacle_${ARG_NAME} PUBLIC
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  target_compile_options(tentacle_${ARG_NAME} PRIVATE ${TENTACLE_WARNINGS})
  target_link_libraries(tentacle_${ARG_NAME} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  set_target_properties(tentacle_${ARG_NAME} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

function(tentacle_cc_binary)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SRCS})
  target_compile_options(${ARG_NAME} PRIVATE ${TENTACLE_WARNINGS})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS})
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  install(TARGETS ${ARG_NAME} RUNTIME DESTINATION bin)
endfunction()

function(tentacle_cc_test)
  cmake_parse_arguments(ARG "RUN_SERIAL" "NAME;TIMEOUT;RESOURCE_LOCK" "SRCS;DEPS;LABELS" ${ARGN})
  if(NOT TENTACLE_BUILD_TESTS)
    return()
  endif()
  add_executable(${ARG_NAME} ${ARG_SRCS})
  target_compile_options(${ARG_NAME} PRIVATE ${TENTACLE_WARNINGS})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${ARG_NAME} PRIVATE
      TENTACLE_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
      TENTACLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  add_test(NAME ${ARG_NAME} COMMAND ${ARG_NAME})
  set_tests_properties(${ARG_NAME} PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}")
  if(TENTACLE_SANITIZE_ADDRESS)
    # libfastrtps 2.9.1 itself deletes an RTPSWriter member through the wrong type (reported in
    # ~RTPSWriter, not in our code); keep every other ASan check on.
    set_tests_properties(${ARG_NAME} PROPERTIES
        ENVIRONMENT "ASAN_OPTIONS=new_delete_type_mismatch=0")
  endif()
  if(TENTACLE_SANITIZE_THREAD)
    # Reports from inside the uninstrumented libfastrtps only (tests/tsan-suppressions.txt).
    set_tests_properties(${ARG_NAME} PROPERTIES ENVIRONMENT
        "TSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/tsan-suppressions.txt")
  endif()
  if(ARG_RUN_SERIAL)
    set_tests_properties(${ARG_NAME} PROPERTIES RUN_SERIAL TRUE)
  endif()
  if(ARG_RESOURCE_LOCK)
    set_tests_properties(${ARG_NAME} PROPERTIES RESOURCE_LOCK ${ARG_RESOURCE_LOCK})
  endif()
endfunction()

function(tentacle_cc_benchmark)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS" ${ARGN})
  if(NOT TENTACLE_BUILD_BENCHMARKS)
    return()
  endif()
  add_executable(${ARG_NAME} ${ARG_SRCS})
  target_compile_options(${ARG_NAME} PRIVATE ${TENTACLE_WARNINGS})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} benchmark::benchmark)
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endfunction()
