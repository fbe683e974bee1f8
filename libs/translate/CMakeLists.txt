# IDL type <-> plain struct, one header and source per message (family): every service reads and
# writes its topics through these, never the IDL fields inline. Links the generated types and the
# pure libraries whose structs are the plain side, never the transport.
tentacle_cc_library(NAME translate
  SRCS src/motor_state.cc src/velocity_command.cc src/activation.cc src/calibration.cc
       src/contact.cc src/tactor.cc src/emg.cc src/tentacle_state.cc
  DEPS tentacle::msgs tentacle::actuation tentacle::control tentacle::calibration)

tentacle_cc_test(NAME translate_test SRCS test/translate_test.cc DEPS tentacle::translate
  LABELS unit)
