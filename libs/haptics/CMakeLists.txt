# Haptics: vibrotactile zones from the motor rotation (cumulative tactors, border hysteresis,
# onset pulses) and their text-format settings.
tentacle_cc_library(NAME haptics SRCS src/zones.cc src/zones_settings.cc
  DEPS tentacle::config tentacle::proto)

tentacle_cc_test(NAME zones_test SRCS test/zones_test.cc DEPS tentacle::haptics LABELS unit)
