tentacle_cc_binary(NAME tentacle-demo-source SRCS demo_source.cc DEPS tentacle::app tentacle::translate)
tentacle_cc_binary(NAME tentacle-demo-relay SRCS demo_relay.cc DEPS tentacle::app tentacle::translate)
tentacle_cc_binary(NAME tentacle-demo-commander SRCS demo_commander.cc DEPS tentacle::app tentacle::translate)
tentacle_cc_binary(NAME tentacle-demo-envelope SRCS demo_envelope.cc DEPS tentacle::app tentacle::translate)
