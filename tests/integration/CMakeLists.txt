tentacle_cc_test(NAME transport_multiprocess_test SRCS transport_multiprocess_test.cc
  DEPS tentacle::test_support LABELS multiprocess TIMEOUT 180)
add_dependencies(transport_multiprocess_test tentacle-demo-source tentacle-demo-relay
  tentacle-monitor)
