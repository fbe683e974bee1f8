# Compiles the acquisition-board sketch for an Arduino Uno (ATmega328P, 16 MHz) when a toolchain
# for it is installed: arduino-cli with the arduino:avr core, else avr-gcc with Debian's
# arduino-core-avr. Without either it is skipped with a message; nothing fails. The result is
# build/.../firmware/acquisition_board.hex (README.md: flashing).
option(TENTACLE_BUILD_FIRMWARE "Compile the acquisition-board sketch when an AVR toolchain is found"
  ON)
set(BOARD_SKETCH_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(BOARD_SKETCH_SOURCES ${BOARD_SKETCH_DIR}/acquisition_board.ino
    ${BOARD_SKETCH_DIR}/board_frame.h)
set(BOARD_FIRMWARE_OUT ${CMAKE_CURRENT_BINARY_DIR})

if(NOT TENTACLE_BUILD_FIRMWARE)
  message(STATUS "acquisition_board firmware: TENTACLE_BUILD_FIRMWARE is OFF; skipped")
  return()
endif()

find_program(ARDUINO_CLI arduino-cli)
find_program(AVR_GCC avr-gcc)
find_program(AVR_GXX avr-g++)
find_program(AVR_AR avr-ar)
find_program(AVR_OBJCOPY avr-objcopy)
find_program(AVR_SIZE avr-size)
find_path(ARDUINO_AVR_CORE_DIR Arduino.h
  PATHS /usr/share/arduino/hardware/arduino/avr/cores/arduino NO_DEFAULT_PATH)

set(ARDUINO_CLI_HAS_AVR FALSE)
if(ARDUINO_CLI)
  execute_process(COMMAND ${ARDUINO_CLI} core list OUTPUT_VARIABLE _cores ERROR_QUIET
    RESULT_VARIABLE _result TIMEOUT 30)
  if(_result EQUAL 0 AND _cores MATCHES "arduino:avr")
    set(ARDUINO_CLI_HAS_AVR TRUE)
  endif()
endif()

if(ARDUINO_CLI_HAS_AVR)
  add_custom_command(OUTPUT ${BOARD_FIRMWARE_OUT}/acquisition_board.ino.hex
    COMMAND ${ARDUINO_CLI} compile --fqbn arduino:avr:uno --output-dir ${BOARD_FIRMWARE_OUT}
            ${BOARD_SKETCH_DIR}
    DEPENDS ${BOARD_SKETCH_SOURCES}
    COMMENT "Compiling the acquisition-board sketch with arduino-cli (arduino:avr:uno)")
  add_custom_target(acquisition_board_firmware ALL
    DEPENDS ${BOARD_FIRMWARE_OUT}/acquisition_board.ino.hex)
  message(STATUS "acquisition_board firmware: arduino-cli ${ARDUINO_CLI}")
elseif(AVR_GCC AND AVR_GXX AND AVR_AR AND AVR_OBJCOPY AND ARDUINO_AVR_CORE_DIR)
  get_filename_component(_avr_dir ${ARDUINO_AVR_CORE_DIR}/../.. ABSOLUTE)
  add_custom_command(OUTPUT ${BOARD_FIRMWARE_OUT}/acquisition_board.hex
    COMMAND ${CMAKE_COMMAND}
            -DAVR_GCC=${AVR_GCC} -DAVR_GXX=${AVR_GXX} -DAVR_AR=${AVR_AR}
            -DAVR_OBJCOPY=${AVR_OBJCOPY} -DAVR_SIZE=${AVR_SIZE}
            -DCORE_DIR=${ARDUINO_AVR_CORE_DIR} -DVARIANT_DIR=${_avr_dir}/variants/standard
            -DSKETCH=${BOARD_SKETCH_DIR}/acquisition_board.ino -DOUT_DIR=${BOARD_FIRMWARE_OUT}
            -P ${BOARD_SKETCH_DIR}/build_avr.cmake
    DEPENDS ${BOARD_SKETCH_SOURCES} ${BOARD_SKETCH_DIR}/build_avr.cmake
    COMMENT "Compiling the acquisition-board sketch with avr-gcc (ATmega328P, Arduino core)")
  add_custom_target(acquisition_board_firmware ALL
    DEPENDS ${BOARD_FIRMWARE_OUT}/acquisition_board.hex)
  message(STATUS "acquisition_board firmware: avr-gcc with the Arduino core in "
                 "${ARDUINO_AVR_CORE_DIR}")
else()
  message(STATUS "acquisition_board firmware: no arduino-cli with arduino:avr and no avr-gcc "
                 "with arduino-core-avr; the sketch is not compiled (firmware/acquisition_board/"
                 "README.md)")
endif()
