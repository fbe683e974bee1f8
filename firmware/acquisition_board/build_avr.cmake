# cmake -P script: builds the sketch as arduino-cli would for an Uno, from Debian's avr-gcc and
# arduino-core-avr: the core into core.a, the .ino as C++, linked with --gc-sections, to .hex.
# Inputs: AVR_GCC AVR_GXX AVR_AR AVR_OBJCOPY AVR_SIZE CORE_DIR VARIANT_DIR SKETCH OUT_DIR.
set(MCU atmega328p)
set(COMMON_FLAGS -mmcu=${MCU} -DF_CPU=16000000L -DARDUINO=10807 -DARDUINO_AVR_UNO
    -DARDUINO_ARCH_AVR -Os -g -ffunction-sections -fdata-sections -I${CORE_DIR} -I${VARIANT_DIR})
set(CXX_FLAGS -std=gnu++11 -fno-exceptions -fno-threadsafe-statics -fpermissive)
# avr-gcc 5.4's <float.h> defines DECIMAL_DIG for C99 only, not for C++11, and the core's
# WString.cpp needs it: give it the value <float.h> would.
set(CORE_CXX_FLAGS -DDECIMAL_DIG=__DECIMAL_DIG__)
set(OBJ_DIR ${OUT_DIR}/avr-obj)
file(REMOVE_RECURSE ${OBJ_DIR})
file(MAKE_DIRECTORY ${OBJ_DIR})

function(compile source object language)
  if(language STREQUAL "CXX")
    set(cmd ${AVR_GXX} ${COMMON_FLAGS} ${CXX_FLAGS})
  elseif(language STREQUAL "ASM")
    set(cmd ${AVR_GCC} ${COMMON_FLAGS} -x assembler-with-cpp)
  else()
    set(cmd ${AVR_GCC} ${COMMON_FLAGS} -std=gnu11)
  endif()
  execute_process(COMMAND ${cmd} ${ARGN} -c ${source} -o ${object}
    RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "avr compile failed: ${source}\n${out}${err}")
  endif()
endfunction()

# The Arduino core, as an archive so only what the sketch uses is linked (not HardwareSerial).
file(GLOB core_c ${CORE_DIR}/*.c)
file(GLOB core_cpp ${CORE_DIR}/*.cpp)
file(GLOB core_asm ${CORE_DIR}/*.S)
set(core_objects)
foreach(src IN LISTS core_c core_cpp core_asm)
  get_filename_component(name ${src} NAME)
  set(obj ${OBJ_DIR}/core_${name}.o)
  get_filename_component(ext ${src} EXT)
  if(ext STREQUAL ".cpp")
    compile(${src} ${obj} CXX ${CORE_CXX_FLAGS})
  elseif(ext STREQUAL ".S")
    compile(${src} ${obj} ASM)
  else()
    compile(${src} ${obj} C)
  endif()
  list(APPEND core_objects ${obj})
endforeach()
execute_process(COMMAND ${AVR_AR} rcs ${OBJ_DIR}/core.a ${core_objects} RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "avr-ar failed")
endif()

# The sketch itself, with every warning on: it is ours.
compile(${SKETCH} ${OBJ_DIR}/sketch.o CXX -x c++ -Wall -Wextra -Werror)

set(ELF ${OUT_DIR}/acquisition_board.elf)
execute_process(COMMAND ${AVR_GCC} -mmcu=${MCU} -Os -Wl,--gc-sections -o ${ELF}
    ${OBJ_DIR}/sketch.o ${OBJ_DIR}/core.a -lm
  RESULT_VARIABLE result ERROR_VARIABLE err)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "avr link failed:\n${err}")
endif()
execute_process(COMMAND ${AVR_OBJCOPY} -O ihex -R .eeprom ${ELF} ${OUT_DIR}/acquisition_board.hex
  RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "avr-objcopy failed")
endif()
if(AVR_SIZE)
  execute_process(COMMAND ${AVR_SIZE} ${ELF} OUTPUT_VARIABLE size_text)
  message(STATUS "acquisition_board.elf (ATmega328P: 32256 bytes flash, 2048 RAM):\n${size_text}")
endif()
