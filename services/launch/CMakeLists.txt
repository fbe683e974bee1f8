tentacle_cc_binary(NAME tentacle-launch SRCS launch_main.cc DEPS tentacle::launch tentacle::app)
