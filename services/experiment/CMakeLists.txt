# tentacle-experiment: the paper's experiments on the simulated rig, as a report
# (docs/experiments.md).
tentacle_cc_binary(NAME tentacle-experiment SRCS experiment_main.cc
  DEPS tentacle::cli tentacle::experiment tentacle::config tentacle::process tentacle::textio
  nlohmann_json::nlohmann_json spdlog::spdlog)
target_compile_definitions(tentacle-experiment PRIVATE
  TENTACLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
