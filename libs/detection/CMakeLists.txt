# Contact detection on motor current (docs/detection.md): pure C++, no middleware.
tentacle_cc_library(NAME detection
  SRCS src/low_pass.cc src/contact_detector.cc src/motor_log.cc
  DEPS tentacle::dsp PRIVATE_DEPS tentacle::textio)

tentacle_cc_test(NAME detection_test
  SRCS test/low_pass_test.cc test/contact_detector_test.cc test/irregular_sampling_test.cc
       test/motor_log_test.cc
  DEPS tentacle::detection LABELS unit)
# Its own binary: tentacle::alloc_counter replaces the global operator new/delete to count
# allocations.
tentacle_cc_test(NAME detection_no_alloc_test SRCS test/no_alloc_test.cc
  DEPS tentacle::detection tentacle::alloc_counter LABELS unit)
foreach(target detection_test detection_no_alloc_test)
  if(TARGET ${target})
    target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
  endif()
endforeach()

# The text-format settings (protobuf), a target of their own so tentacle::detection stays free of
# it.
add_subdirectory(settings)

tentacle_cc_benchmark(NAME detection_bench SRCS bench/contact_detector_bench.cc
  DEPS tentacle::detection)
if(TARGET detection_bench)
  target_include_directories(detection_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
endif()
