# The acquisition board: frame codec (layout shared with the firmware), host reader, synthetic
# sEMG, recording parser, scenario translator; the firmware sketch and the fuzz target hang here
# too (docs/acquisition-board.md).
set(TENTACLE_BOARD_FIRMWARE_DIR ${PROJECT_SOURCE_DIR}/firmware/acquisition_board)

tentacle_cc_library(NAME board
  SRCS src/frame.cc src/frame_fuzz.cc src/board_reader.cc src/random.cc src/emg_synth.cc
       src/adc_recording.cc
  DEPS tentacle::serial tentacle::dsp tentacle::random PRIVATE_DEPS tentacle::textio)
# board_frame.h is the firmware's: one copy of the layout and CRCs for both sides.
target_include_directories(tentacle_board PUBLIC $<BUILD_INTERFACE:${TENTACLE_BOARD_FIRMWARE_DIR}>)

tentacle_cc_library(NAME board_scenario SRCS src/scenario_settings.cc
  DEPS tentacle::board tentacle::config)

tentacle_cc_test(NAME board_test
  SRCS test/frame_test.cc test/frame_fuzz_corpus_test.cc test/board_reader_test.cc
       test/adc_recording_test.cc test/scenario_settings_test.cc
       test/synthetic_vs_real_test.cc
  DEPS tentacle::board tentacle::board_scenario LABELS unit)
tentacle_cc_test(NAME board_synth_test SRCS test/emg_synth_test.cc test/rng_test.cc
  DEPS tentacle::board LABELS unit)
# Its own binary: tentacle::alloc_counter replaces the global operator new/delete.
tentacle_cc_test(NAME board_alloc_test SRCS test/board_alloc_test.cc
  DEPS tentacle::board tentacle::alloc_counter LABELS unit)

# The shared header must stay C99: compile it as C, strictly, and check the worked example there.
if(TENTACLE_BUILD_TESTS)
  include(CheckLanguage)
  check_language(C)
  if(CMAKE_C_COMPILER)
    enable_language(C)
    add_executable(board_frame_c99_test test/board_frame_c99_test.c)
    target_include_directories(board_frame_c99_test PRIVATE ${TENTACLE_BOARD_FIRMWARE_DIR})
    set_target_properties(board_frame_c99_test PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
        C_EXTENSIONS OFF RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
    target_compile_options(board_frame_c99_test PRIVATE -Wall -Wextra -Wpedantic -Wshadow
        -Wconversion -Wcast-align -Wstrict-prototypes -Wmissing-prototypes -Wdouble-promotion
        $<$<BOOL:${TENTACLE_WERROR}>:-Werror>)
    add_test(NAME board_frame_c99_test COMMAND board_frame_c99_test)
    set_tests_properties(board_frame_c99_test PROPERTIES TIMEOUT 30 LABELS unit)
  else()
    message(STATUS "board: no C compiler, board_frame_c99_test not built")
  endif()
endif()

# libFuzzer target: on by default with Clang, impossible without it.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  set(TENTACLE_BOARD_FUZZ_DEFAULT ON)
else()
  set(TENTACLE_BOARD_FUZZ_DEFAULT OFF)
endif()
option(TENTACLE_BOARD_FUZZ "Build board_frame_fuzz (libFuzzer; needs Clang)"
  ${TENTACLE_BOARD_FUZZ_DEFAULT})
if(TENTACLE_BOARD_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(STATUS "board_frame_fuzz: needs Clang's libFuzzer; not built with "
                 "${CMAKE_CXX_COMPILER_ID}")
elseif(TENTACLE_BOARD_FUZZ)
  # The decoder's sources are compiled into the target so libFuzzer instruments them.
  add_executable(board_frame_fuzz fuzz/frame_decoder_fuzz.cc src/frame.cc src/frame_fuzz.cc)
  target_include_directories(board_frame_fuzz PRIVATE include ${TENTACLE_BOARD_FIRMWARE_DIR})
  target_compile_options(board_frame_fuzz PRIVATE ${TENTACLE_WARNINGS}
      -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(board_frame_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  set_target_properties(board_frame_fuzz PROPERTIES
      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endif()

# The Arduino sketch: compiled when an AVR toolchain is installed, skipped with a message if not.
add_subdirectory(${TENTACLE_BOARD_FIRMWARE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/firmware)
