tentacle_cc_binary(NAME tentacle-monitor SRCS monitor_main.cc DEPS tentacle::app tentacle::monitor)
