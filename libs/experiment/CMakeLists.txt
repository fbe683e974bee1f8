# The paper's experiments on the simulated rig (docs/experiments.md): the trials' plans, the
# intervals read off the recordings, statistics and the report. tentacle-experiment runs them.
tentacle_cc_library(NAME experiment SRCS src/stats.cc src/response.cc src/svg.cc src/report.cc src/zones.cc
  DEPS tentacle::proto nlohmann_json::nlohmann_json tentacle::textio
  PRIVATE_DEPS tentacle::msgs tentacle::mcap tentacle::random tentacle::transport)

tentacle_cc_test(NAME experiment_test SRCS test/stats_test.cc test/response_test.cc test/zones_test.cc
  DEPS tentacle::experiment LABELS unit)
