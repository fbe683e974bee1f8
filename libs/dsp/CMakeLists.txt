# Filters, their design and the smoothers of the EMG chain: pure code, no middleware.
tentacle_cc_library(NAME dsp
  SRCS src/sos_cascade.cc src/filter_design.cc src/smoothers.cc src/sine_fit.cc)

tentacle_cc_test(NAME dsp_test SRCS test/dsp_test.cc DEPS tentacle::dsp LABELS unit)
