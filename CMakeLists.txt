# Tentacle: the open real-time control stack for a myoelectric tentacle prosthesis.
cmake_minimum_required(VERSION 3.25)
project(tentacle VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
# RelWithDebInfo with line tables only (-g1): backtraces, perf and gdb keep every function and
# line; full debug info (-g) cost 10-25 % more compile time per file, and the whole suite must
# build and run within 20 minutes on 2 cores. -DCMAKE_BUILD_TYPE=Debug gives gdb the variables.
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g1 -DNDEBUG")

option(TENTACLE_SANITIZE_ADDRESS "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TENTACLE_SANITIZE_THREAD "Build with ThreadSanitizer" OFF)
option(TENTACLE_BUILD_TESTS "Build the tests" ON)
option(TENTACLE_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(TENTACLE_WERROR "Treat warnings as errors" OFF)

if(TENTACLE_SANITIZE_ADDRESS AND TENTACLE_SANITIZE_THREAD)
  message(FATAL_ERROR "TENTACLE_SANITIZE_ADDRESS and TENTACLE_SANITIZE_THREAD exclude each other")
endif()
if(TENTACLE_SANITIZE_ADDRESS)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(TENTACLE_SANITIZE_THREAD)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(TentacleHelpers)
include(Fuzzing)

find_package(Threads REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Protobuf REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_program(FASTDDSGEN fastddsgen REQUIRED)

if(TENTACLE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()
if(TENTACLE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# npm packages, installed into the build tree by deploy/npm-install.sh: uPlot for the dashboard
# (bundled at build time, services/web) and the tests' readers and browser driver.
set(TENTACLE_NPM_DIR ${CMAKE_BINARY_DIR}/npm CACHE INTERNAL "npm packages of the build and tests")

add_subdirectory(idl)
add_subdirectory(libs)
add_subdirectory(services)
if(TENTACLE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
