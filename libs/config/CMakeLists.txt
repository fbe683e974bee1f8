# Configuration schemas (.proto, text format) and their strict loader.
add_subdirectory(proto)

tentacle_cc_library(NAME config SRCS src/text_config.cc DEPS tentacle::proto protobuf::libprotobuf)

tentacle_cc_test(NAME text_config_test SRCS test/text_config_test.cc DEPS tentacle::config
  LABELS unit)
