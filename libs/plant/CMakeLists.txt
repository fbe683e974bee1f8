# The physical model behind the simulated servos (docs/simulator-dynamixel.md): pure, stepped.
tentacle_cc_library(NAME plant SRCS src/plant.cc DEPS tentacle::random)

tentacle_cc_test(NAME plant_test SRCS test/plant_test.cc DEPS tentacle::plant LABELS unit)
