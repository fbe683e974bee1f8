# DDS Security judged by what the motors did (security_attack_test.cc); the attacker is a bare Fast DDS
# participant of its own (intruder.cc), built with the tests only. Its secured participants' crypto
# beside a whole rig's (a fresh-clone CI run) starved the secured three-host rig: the rig lock.
if(TENTACLE_BUILD_TESTS)
  add_executable(tentacle-test-intruder intruder.cc)
  target_compile_options(tentacle-test-intruder PRIVATE ${TENTACLE_WARNINGS})
  target_link_libraries(tentacle-test-intruder PRIVATE tentacle::transport tentacle::cli
    nlohmann_json::nlohmann_json)
  set_target_properties(tentacle-test-intruder PROPERTIES RUNTIME_OUTPUT_DIRECTORY
    ${CMAKE_BINARY_DIR}/bin)
endif()
tentacle_cc_test(NAME security_attack_test SRCS security_attack_test.cc
  DEPS tentacle::test_support tentacle::security nlohmann_json::nlohmann_json
  LABELS multiprocess TIMEOUT 180 RESOURCE_LOCK rig)
if(TARGET security_attack_test)
  add_dependencies(security_attack_test tentacle-test-intruder tentaclectl tentacle-sim-dynamixel
    tentacle-actuation tentacle-monitor)
endif()
