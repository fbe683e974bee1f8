# MCAP writer, reader and recovery (docs/recording.md): our own implementation of the spec, zstd
# chunks (Debian's libzstd) and zlib's CRC-32 (docs/dependencies.md).
find_package(PkgConfig REQUIRED)
# GLOBAL: the fuzz build compiles this library again from the top directory (cmake/Fuzzing.cmake).
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET GLOBAL libzstd)
find_package(ZLIB REQUIRED)
set_target_properties(ZLIB::ZLIB PROPERTIES IMPORTED_GLOBAL TRUE)

tentacle_cc_library(NAME mcap
  SRCS src/format.cc src/writer.cc src/reader.cc src/recover.cc
  PRIVATE_DEPS PkgConfig::ZSTD ZLIB::ZLIB)

tentacle_cc_test(NAME mcap_test SRCS test/mcap_test.cc DEPS tentacle::mcap LABELS unit)
# Its own binary: tentacle::alloc_counter replaces the global operator new/delete.
tentacle_cc_test(NAME mcap_no_alloc_test SRCS test/mcap_no_alloc_test.cc
  DEPS tentacle::mcap tentacle::alloc_counter LABELS unit)

# The independent reader: Foxglove's @mcap/core under Node reads what our Writer made. The npm
# packages go into the build tree (deploy/npm-install.sh), installed by the fixture test.
if(TENTACLE_BUILD_TESTS)
  add_test(NAME npm_install
    COMMAND bash ${PROJECT_SOURCE_DIR}/deploy/npm-install.sh ${TENTACLE_NPM_DIR})
  set_tests_properties(npm_install PROPERTIES FIXTURES_SETUP npm_modules LABELS unit TIMEOUT 300
      RESOURCE_LOCK npm)
endif()
tentacle_cc_test(NAME mcap_core_reader_test SRCS test/mcap_core_reader_test.cc
  DEPS tentacle::mcap tentacle::mcap_core_check nlohmann_json::nlohmann_json LABELS unit)
if(TARGET mcap_core_reader_test)
  target_compile_definitions(mcap_core_reader_test PRIVATE
      TENTACLE_NPM_DIR="${TENTACLE_NPM_DIR}"
      TENTACLE_MCAP_CHECK="${CMAKE_CURRENT_SOURCE_DIR}/tools/mcap_core_check.cjs")
  set_tests_properties(mcap_core_reader_test PROPERTIES FIXTURES_REQUIRED npm_modules)
endif()

foreach(test mcap_test mcap_no_alloc_test mcap_core_reader_test)
  if(TARGET ${test})
    target_include_directories(${test} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)  # sample_file.h
  endif()
endforeach()

tentacle_cc_benchmark(NAME mcap_bench SRCS bench/mcap_bench.cc DEPS tentacle::mcap tentacle::msgs)
if(TARGET mcap_bench)
  target_include_directories(mcap_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
endif()

add_subdirectory(fuzz)
