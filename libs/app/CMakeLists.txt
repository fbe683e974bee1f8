# The executable skeleton. cli/: the command line, logging, stop signals and real time, with no
# middleware (the offline tools and the simulators). Here: the services' DDS flags and
# RunService, the one sequence every service runs (service.h).
add_subdirectory(cli)

tentacle_cc_library(NAME app SRCS src/app.cc src/service.cc
  DEPS tentacle::cli tentacle::transport tentacle::config spdlog::spdlog)

# RunService's exit statuses; one test creates DDS participants (domain 96, loopback).
tentacle_cc_test(NAME service_skeleton_test SRCS test/service_test.cc DEPS tentacle::app
  LABELS dds TIMEOUT 60)
