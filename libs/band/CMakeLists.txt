# Tactor band: protocol (the C frame code shared with firmware/tactor_band), host driver, and
# their tests; docs/tactor-band.md.
tentacle_cc_library(NAME band SRCS src/protocol.cc src/driver.cc DEPS tentacle::serial)
# band_frame.h and band_device.h live beside the Arduino sketch, which can only include files in
# its own folder; the host compiles the very same headers from there.
target_include_directories(tentacle_band PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/firmware/tactor_band>)

tentacle_cc_test(NAME band_protocol_test SRCS test/protocol_test.cc DEPS tentacle::band
  LABELS unit)
tentacle_cc_test(NAME band_device_test SRCS test/device_test.cc DEPS tentacle::band LABELS unit)
tentacle_cc_test(NAME band_firmware_test SRCS test/firmware_test.cc DEPS tentacle::band
  LABELS unit)
if(TARGET band_firmware_test)
  # The sketch, compiled on the host against a fake Arduino core.
  target_include_directories(band_firmware_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test/arduino)
endif()
tentacle_cc_test(NAME band_robustness_test SRCS test/robustness_test.cc test/fake_band.cc
  DEPS tentacle::band Threads::Threads LABELS unit)
tentacle_cc_test(NAME band_driver_test SRCS test/driver_test.cc test/fake_band.cc
  DEPS tentacle::band Threads::Threads LABELS unit)

# The frame header must stay plain C99 for the firmware: compile and run a C test of it.
if(TENTACLE_BUILD_TESTS)
  include(CheckLanguage)
  check_language(C)
  if(CMAKE_C_COMPILER)
    enable_language(C)
    add_executable(band_frame_c_test test/band_frame_c_test.c)
    set_target_properties(band_frame_c_test PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
        C_EXTENSIONS OFF RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
    target_include_directories(band_frame_c_test PRIVATE ${PROJECT_SOURCE_DIR}/firmware/tactor_band)
    target_compile_options(band_frame_c_test PRIVATE -Wall -Wextra -Wpedantic -Wshadow
        -Wconversion -Wcast-align -Wstrict-prototypes -Wmissing-prototypes -Wdouble-promotion
        $<$<BOOL:${TENTACLE_WERROR}>:-Werror>)
    add_test(NAME band_frame_c_test COMMAND band_frame_c_test)
    set_tests_properties(band_frame_c_test PROPERTIES TIMEOUT 30 LABELS unit)
  else()
    message(STATUS "band: no C compiler, band_frame_c_test not built")
  endif()
endif()

add_subdirectory(fuzz)
