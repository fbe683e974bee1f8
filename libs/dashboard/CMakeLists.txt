# The live dashboard's model (docs/web.md): the rig's samples in, decimated JSON frames out. No
# DDS participant: tentacle-web feeds it from its readers or from a recording.
tentacle_cc_library(NAME dashboard SRCS src/series.cc src/model.cc src/payload_feed.cc
  DEPS tentacle::msgs tentacle::detection tentacle::monitor nlohmann_json::nlohmann_json
  PRIVATE_DEPS tentacle::transport)

tentacle_cc_test(NAME dashboard_test
  SRCS test/series_test.cc test/model_test.cc test/payload_feed_test.cc
  DEPS tentacle::dashboard tentacle::transport LABELS unit)
