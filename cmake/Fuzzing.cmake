# libFuzzer targets, and a replay test of each one so every build runs the same entry points.
#
#   tentacle_fuzz_target(NAME name SRCS ... DEPS ... [CORPUS_SRCS ...])
#
# SRCS define `extern "C" int LLVMFuzzerTestOneInput(const uint8_t*, size_t)`; CORPUS_SRCS hold
# GoogleTests that build a fixed, seeded corpus (valid, mutated, garbage inputs) and feed it
# through that function (docs/fuzzing.md).
#
# - With TENTACLE_FUZZ (default ON when the compiler is Clang, which ships libFuzzer): executable
#   `name` in ${CMAKE_BINARY_DIR}/fuzz, built with -fsanitize=fuzzer,address,undefined. Each
#   project library in DEPS is compiled again into a twin `<library>_fuzz` with
#   -fsanitize=fuzzer-no-link,address,undefined, so libFuzzer sees its branches and ASan its
#   memory accesses; the normal library and everything else in the build stay uninstrumented.
#   Target `name_seed_corpus` writes the replay corpus as files into
#   ${CMAKE_CURRENT_BINARY_DIR}/name_corpus, the starting corpus of a fuzzing run.
# - Always, when tests are built and CORPUS_SRCS are given: GoogleTest `name_replay` (label unit)
#   of SRCS + CORPUS_SRCS against the normal libraries and tests/support/fuzz_corpus.h.
#
# TENTACLE_FUZZ_EXTRA_DIRS (cache, default empty) names fuzz directories (relative to the source
# root) that no CMakeLists adds yet, for trying one before its parent adds it; a target that is
# defined twice (the flag left on after the parent adds the directory) is defined once.
include_guard(GLOBAL)

if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  set(_tentacle_fuzz_default ON)
else()
  set(_tentacle_fuzz_default OFF)
endif()
option(TENTACLE_FUZZ "Build the libFuzzer targets (needs Clang)" ${_tentacle_fuzz_default})
unset(_tentacle_fuzz_default)
set(TENTACLE_FUZZ_EXTRA_DIRS "" CACHE STRING
    "Fuzz directories (relative to the source root) to add although no CMakeLists adds them")

if(TENTACLE_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(WARNING "TENTACLE_FUZZ needs Clang (libFuzzer); ${CMAKE_CXX_COMPILER_ID} has none. "
                  "Only the replay tests are built.")
endif()

# Compile options of the instrumented code. A function, not a variable: this file may first be
# included from a subdirectory, whose variables the rest of the tree would not see.
function(_tentacle_fuzz_flags out)
  set(${out} -fsanitize=address,undefined -fno-sanitize-recover=undefined
      -fno-omit-frame-pointer -g PARENT_SCOPE)
endfunction()

# Name of the instrumented twin of project library `dep` (tentacle::x or tentacle_x) in `out`, or
# `dep` itself when it is not one of ours. The twin is made at the end of the configure step, so
# a fuzz directory may come before the library it fuzzes.
function(_tentacle_fuzz_twin dep out)
  if(dep MATCHES "^tentacle::(.+)$")
    set(real tentacle_${CMAKE_MATCH_1})
  elseif(dep MATCHES "^tentacle_")
    set(real ${dep})
  else()
    set(${out} ${dep} PARENT_SCOPE)
    return()
  endif()
  get_property(pending GLOBAL PROPERTY TENTACLE_FUZZ_TWINS)
  if(NOT real IN_LIST pending)
    set_property(GLOBAL APPEND PROPERTY TENTACLE_FUZZ_TWINS ${real})
    # EVAL: the arguments of a deferred call are read when it runs; the name must be read now.
    cmake_language(EVAL CODE "cmake_language(DEFER DIRECTORY [[${CMAKE_SOURCE_DIR}]]
        CALL _tentacle_fuzz_make_twin [[${real}]])")
  endif()
  set(${out} ${real}_fuzz PARENT_SCOPE)
endfunction()

# Compiles static library `real` again, instrumented, as `real`_fuzz: same sources, include
# directories, definitions, options and dependencies (which themselves stay uninstrumented).
function(_tentacle_fuzz_make_twin real)
  set(twin ${real}_fuzz)
  if(NOT TARGET ${real})
    message(FATAL_ERROR "tentacle_fuzz_target: no library ${real} to instrument")
  endif()
  get_target_property(type ${real} TYPE)
  if(NOT type STREQUAL "STATIC_LIBRARY")
    add_library(${twin} INTERFACE)
    target_link_libraries(${twin} INTERFACE ${real})
    return()
  endif()
  get_target_property(dir ${real} SOURCE_DIR)
  get_target_property(sources ${real} SOURCES)
  set(absolute)
  foreach(source IN LISTS sources)
    if(IS_ABSOLUTE "${source}" OR source MATCHES "^\\$<")
      list(APPEND absolute "${source}")
    else()
      list(APPEND absolute "${dir}/${source}")
    endif()
  endforeach()
  get_target_property(links ${real} LINK_LIBRARIES)
  if(NOT links)
    set(links)
  endif()
  add_library(${twin} STATIC EXCLUDE_FROM_ALL ${absolute})
  target_include_directories(${twin} PUBLIC $<TARGET_PROPERTY:${real},INCLUDE_DIRECTORIES>)
  target_compile_definitions(${twin} PUBLIC $<TARGET_PROPERTY:${real},COMPILE_DEFINITIONS>)
  _tentacle_fuzz_flags(flags)
  target_compile_options(${twin} PRIVATE $<TARGET_PROPERTY:${real},COMPILE_OPTIONS>
      -fsanitize=fuzzer-no-link ${flags})
  target_link_libraries(${twin} PUBLIC ${links})
endfunction()

# Adds TENTACLE_FUZZ_EXTRA_DIRS, once, from the first fuzz directory: late enough that the top
# directory has found GoogleTest, and not deferred, since CMake adds no directory then.
function(_tentacle_fuzz_add_extra_dirs)
  get_property(done GLOBAL PROPERTY TENTACLE_FUZZ_EXTRA_DONE)
  if(done)
    return()
  endif()
  set_property(GLOBAL PROPERTY TENTACLE_FUZZ_EXTRA_DONE TRUE)
  foreach(dir IN LISTS TENTACLE_FUZZ_EXTRA_DIRS)
    get_filename_component(absolute "${dir}" ABSOLUTE BASE_DIR "${PROJECT_SOURCE_DIR}")
    file(RELATIVE_PATH relative "${PROJECT_SOURCE_DIR}" "${absolute}")
    message(STATUS "TENTACLE_FUZZ_EXTRA_DIRS: adding ${relative}")
    add_subdirectory("${absolute}" "${CMAKE_BINARY_DIR}/fuzz-extra/${relative}")
  endforeach()
endfunction()

function(tentacle_fuzz_target)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS;CORPUS_SRCS" ${ARGN})
  _tentacle_fuzz_add_extra_dirs()
  get_property(names GLOBAL PROPERTY TENTACLE_FUZZ_NAMES)
  if(ARG_NAME IN_LIST names)
    # Its directory was added twice (TENTACLE_FUZZ_EXTRA_DIRS and its own CMakeLists): once is it.
    message(STATUS "tentacle_fuzz_target: ${ARG_NAME} is already defined, skipped")
    return()
  endif()
  set_property(GLOBAL APPEND PROPERTY TENTACLE_FUZZ_NAMES ${ARG_NAME})

  if(TENTACLE_BUILD_TESTS AND ARG_CORPUS_SRCS)
    tentacle_cc_test(NAME ${ARG_NAME}_replay SRCS ${ARG_SRCS} ${ARG_CORPUS_SRCS}
      DEPS ${ARG_DEPS} tentacle::fuzz_corpus LABELS unit TIMEOUT 300)
  endif()

  if(NOT TENTACLE_FUZZ OR NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    return()
  endif()
  set(deps)
  foreach(dep IN LISTS ARG_DEPS)
    _tentacle_fuzz_twin(${dep} twin)
    list(APPEND deps ${twin})
  endforeach()
  _tentacle_fuzz_flags(flags)
  add_executable(${ARG_NAME} ${ARG_SRCS})
  target_compile_options(${ARG_NAME} PRIVATE ${TENTACLE_WARNINGS} -fsanitize=fuzzer ${flags})
  target_link_options(${ARG_NAME} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${ARG_NAME} PRIVATE ${deps})
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  if(TARGET ${ARG_NAME}_replay)
    add_custom_target(${ARG_NAME}_seed_corpus
      COMMAND ${CMAKE_COMMAND} -E rm -rf ${CMAKE_CURRENT_BINARY_DIR}/${ARG_NAME}_corpus
      COMMAND ${CMAKE_COMMAND} -E env
          TENTACLE_FUZZ_CORPUS_OUT=${CMAKE_CURRENT_BINARY_DIR}/${ARG_NAME}_corpus
          $<TARGET_FILE:${ARG_NAME}_replay> --gtest_brief=1
      DEPENDS ${ARG_NAME}_replay
      COMMENT "Writing the seed corpus of ${ARG_NAME}"
      VERBATIM)
  endif()
endfunction()
