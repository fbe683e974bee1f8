# Every executable of the rig (simulators, services, monitor, session, launcher).
# Whole-rig tests take RESOURCE_LOCK rig: never two at a time, whatever else runs beside them.
set(TENTACLE_RIG_EXECUTABLES tentacle-launch tentacle-sim-emg tentacle-sim-dynamixel
  tentacle-sim-band tentacle-sensing tentacle-control tentacle-actuation tentacle-detection
  tentacle-haptics tentacle-monitor tentacle-session tentacle-record tentacle-web)

# Reads a recording back and checks what every recording must hold (recording_check.h).
add_library(tentacle_recording_check STATIC recording_check.cc)
target_compile_options(tentacle_recording_check PRIVATE ${TENTACLE_WARNINGS})
target_link_libraries(tentacle_recording_check PUBLIC tentacle::mcap tentacle::msgs GTest::gtest
  tentacle::mcap_core_check nlohmann_json::nlohmann_json)
# ... and with Foxglove's @mcap/core: the tests that use it need the npm_install fixture.
target_compile_definitions(tentacle_recording_check PRIVATE
  TENTACLE_NPM_DIR="${TENTACLE_NPM_DIR}"
  TENTACLE_MCAP_CHECK="${PROJECT_SOURCE_DIR}/libs/mcap/tools/mcap_core_check.cjs")

tentacle_cc_test(NAME record_test SRCS record_test.cc
  DEPS tentacle::test_support tentacle_recording_check tentacle::textio LABELS multiprocess
  TIMEOUT 180)
add_dependencies(record_test tentacle-record tentacle-demo-source)
set_tests_properties(record_test PROPERTIES FIXTURES_REQUIRED npm_modules)

tentacle_cc_test(NAME transport_multiprocess_test SRCS transport_multiprocess_test.cc
  DEPS tentacle::test_support LABELS multiprocess TIMEOUT 180)
add_dependencies(transport_multiprocess_test tentacle-demo-source tentacle-demo-relay
  tentacle-monitor)

tentacle_cc_test(NAME geometry_tool_test SRCS geometry_tool_test.cc
  DEPS tentacle::test_support nlohmann_json::nlohmann_json LABELS tool TIMEOUT 120)
add_dependencies(geometry_tool_test tentacle-geometry)

# It judges every stream's deadline, so it runs alone (RUN_SERIAL): with other tests' processes
# starting and ending beside it the kernel stalled the whole machine 9-20 ms in three runs in a
# row (a fresh-clone CI run, docs/realtime.md), and the misses were the machine's.
tentacle_cc_test(NAME sim_rig_test SRCS sim_rig_test.cc
  DEPS tentacle::test_support tentacle_recording_check nlohmann_json::nlohmann_json
  LABELS multiprocess TIMEOUT 400 RESOURCE_LOCK rig RUN_SERIAL)
add_dependencies(sim_rig_test ${TENTACLE_RIG_EXECUTABLES})
set_tests_properties(sim_rig_test PROPERTIES FIXTURES_REQUIRED npm_modules)

tentacle_cc_test(NAME actuation_safety_test SRCS actuation_safety_test.cc
  DEPS tentacle::test_support tentacle::transport nlohmann_json::nlohmann_json
  LABELS multiprocess TIMEOUT 120 RESOURCE_LOCK rig)
add_dependencies(actuation_safety_test tentacle-sim-dynamixel tentacle-actuation
  tentacle-demo-commander tentacle-monitor tentacle-demo-envelope tentacle-control)

tentacle_cc_test(NAME manifests_test SRCS manifests_test.cc DEPS tentacle::test_support
  LABELS tool TIMEOUT 60)
add_dependencies(manifests_test tentacle-launch tentacle-session tentacle-sensing
  tentacle-control tentacle-actuation tentacle-detection tentacle-haptics tentacle-monitor
  tentacle-sim-emg tentacle-sim-dynamixel tentacle-sim-band tentacle-demo-source
  tentacle-demo-relay tentacle-record tentacle-web)

# Three hosts in three network namespaces (needs root; skipped with the reason otherwise). Alone
# (RUN_SERIAL), as sim_rig_test: its secured run's crypto beside other tests' processes (a
# fresh-clone CI run, the browser tests in the other lane) left the secured rig 4 042 misses and
# an unfinished calibration; alone it passed.
tentacle_cc_test(NAME three_host_netns_test SRCS three_host_netns_test.cc
  DEPS tentacle::test_support nlohmann_json::nlohmann_json LABELS multiprocess TIMEOUT 320
  RESOURCE_LOCK rig RUN_SERIAL)
set_tests_properties(three_host_netns_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
add_dependencies(three_host_netns_test ${TENTACLE_RIG_EXECUTABLES} tentaclectl
  tentacle-test-intruder)

# The contact-detection experiment: 20 seeded runs of the whole rig.
tentacle_cc_test(NAME detection_trials_test SRCS detection_trials_test.cc
  DEPS tentacle::test_support nlohmann_json::nlohmann_json LABELS multiprocess TIMEOUT 600
  RESOURCE_LOCK rig)
add_dependencies(detection_trials_test ${TENTACLE_RIG_EXECUTABLES})

# The operator's calibration flow: tentaclectl against the real sensing and control.
tentacle_cc_test(NAME tentaclectl_test SRCS tentaclectl_test.cc
  DEPS tentacle::test_support tentacle::transport LABELS multiprocess TIMEOUT 120
  RESOURCE_LOCK rig)
add_dependencies(tentaclectl_test tentaclectl tentacle-sim-emg tentacle-sensing tentacle-control)

tentacle_cc_test(NAME service_cli_test SRCS service_cli_test.cc DEPS tentacle::test_support
  LABELS tool TIMEOUT 120)
add_dependencies(service_cli_test tentacle-sensing tentacle-control tentacle-actuation
  tentacle-detection tentacle-haptics)

# Replay: tentacle-replay into a live tentacle-detection (the recorded contact within one bus
# sample) and tentacle-monitor (the recorded rates, at --rate 1 and 2), on the fixture
# tests/data/replay_grasp.mcap; replay_fixture_cut makes that fixture out of a rig recording
# (tests/data/make-replay-fixture.sh), and is not a test.
if(TENTACLE_BUILD_TESTS)
  add_executable(replay_fixture_cut replay_fixture_cut.cc)
  target_compile_options(replay_fixture_cut PRIVATE ${TENTACLE_WARNINGS})
  target_link_libraries(replay_fixture_cut PRIVATE tentacle::mcap tentacle::msgs)
endif()
tentacle_cc_test(NAME replay_test SRCS replay_test.cc
  DEPS tentacle::test_support tentacle::transport tentacle::mcap nlohmann_json::nlohmann_json
  LABELS multiprocess TIMEOUT 120 RESOURCE_LOCK rig)
add_dependencies(replay_test tentacle-replay tentacle-detection tentacle-monitor)

# tentacle-web beside two stand-in streams, read by Foxglove's own WebSocket client under node
# (foxglove_ws_check.cjs): every topic advertised, two received at their rates, and decoded.
tentacle_cc_test(NAME foxglove_ws_test SRCS foxglove_ws_test.cc
  DEPS tentacle::test_support tentacle::topic_catalog tentacle::textio
  nlohmann_json::nlohmann_json LABELS multiprocess TIMEOUT 120)
if(TARGET foxglove_ws_test)
  add_dependencies(foxglove_ws_test tentacle-web tentacle-demo-source tentacle-demo-envelope)
  target_compile_definitions(foxglove_ws_test PRIVATE TENTACLE_NPM_DIR="${TENTACLE_NPM_DIR}"
      TENTACLE_FOXGLOVE_CHECK="${CMAKE_CURRENT_SOURCE_DIR}/foxglove_ws_check.cjs")
  set_tests_properties(foxglove_ws_test PROPERTIES FIXTURES_REQUIRED npm_modules)
endif()

# The dashboard in a real browser (dashboard_check.cjs: Debian's chromium, headless, through
# playwright-core): a recording played with its controls, and the live rig.
foreach(test web_recording_test web_dashboard_test)
  if(test STREQUAL "web_dashboard_test")
    tentacle_cc_test(NAME ${test} SRCS ${test}.cc
      DEPS tentacle::test_support tentacle::textio nlohmann_json::nlohmann_json
      LABELS multiprocess TIMEOUT 180 RESOURCE_LOCK rig)
  else()
    tentacle_cc_test(NAME ${test} SRCS ${test}.cc
      DEPS tentacle::test_support tentacle::textio nlohmann_json::nlohmann_json
      LABELS multiprocess TIMEOUT 120)
  endif()
  if(TARGET ${test})
    target_compile_definitions(${test} PRIVATE TENTACLE_NPM_DIR="${TENTACLE_NPM_DIR}"
        TENTACLE_BINARY_DIR="${CMAKE_BINARY_DIR}"
        TENTACLE_DASHBOARD_CHECK="${CMAKE_CURRENT_SOURCE_DIR}/dashboard_check.cjs")
    set_tests_properties(${test} PROPERTIES FIXTURES_REQUIRED npm_modules)
  endif()
endforeach()
if(TARGET web_dashboard_test)
  add_dependencies(web_dashboard_test ${TENTACLE_RIG_EXECUTABLES})
  add_dependencies(web_recording_test tentacle-web)
endif()

# A small /dev/shm holding a killed process's leftovers: UDP instead of SIGBUS (needs root for
# its mount namespace; skipped otherwise).
tentacle_cc_test(NAME shared_memory_room_test SRCS shared_memory_room_test.cc
  DEPS tentacle::test_support nlohmann_json::nlohmann_json LABELS multiprocess TIMEOUT 120)
set_tests_properties(shared_memory_room_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
add_dependencies(shared_memory_room_test tentacle-demo-source tentacle-demo-relay
  tentacle-monitor)

# tentacle-experiment response (two trials per configuration) and zones (three), and tentaclectl
# study zones against the zone run's recording (docs/experiments.md).
tentacle_cc_test(NAME experiment_tool_test SRCS experiment_test.cc
  DEPS tentacle::test_support nlohmann_json::nlohmann_json LABELS multiprocess TIMEOUT 480
  RESOURCE_LOCK rig)
add_dependencies(experiment_tool_test ${TENTACLE_RIG_EXECUTABLES} tentacle-experiment tentaclectl
  tentacle-replay)
