tentacle_cc_library(NAME geometry SRCS src/design.cc src/shape.cc src/svg.cc
  DEPS Eigen3::Eigen)

tentacle_cc_test(NAME geometry_test SRCS test/geometry_test.cc DEPS tentacle::geometry
  LABELS unit)
tentacle_cc_benchmark(NAME geometry_bench SRCS bench/geometry_bench.cc DEPS tentacle::geometry)
