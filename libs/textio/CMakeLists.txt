# Lines and fields of the text files a lab hands us (CSV, Simple Text Format): pure code, shared by
# every recording and log reader so all of them split, trim, number and quote alike.
tentacle_cc_library(NAME textio SRCS src/lines.cc)

tentacle_cc_test(NAME textio_test SRCS test/lines_test.cc DEPS tentacle::textio LABELS unit)
