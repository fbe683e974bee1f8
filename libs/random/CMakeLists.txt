# The seeded generator behind every simulator's noise (board sEMG, plant), so one seed gives the
# same stream wherever it is built.
tentacle_cc_library(NAME random SRCS src/xoshiro256.cc)

tentacle_cc_test(NAME random_test SRCS test/random_test.cc DEPS tentacle::random LABELS unit)
