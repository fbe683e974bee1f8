# tentacle-bench-transport: one-way latency and loss between two processes, through the transport
# library and through the bare Fast DDS API with identical QoS and transports (see
# bench_transport.cc).
tentacle_cc_binary(NAME tentacle-bench-transport
  SRCS bench_transport.cc publisher.cc round.cc subscriber.cc paths.cc library_path.cc
       bare_path.cc pipe_lines.cc
  DEPS tentacle::app tentacle::process nlohmann_json::nlohmann_json fastrtps)
# tentacle-bench-wakeup: how late a periodic thread wakes on this machine (the floor under the
# deadlines of streams published from such loops; docs/transport.md).
tentacle_cc_binary(NAME tentacle-bench-wakeup SRCS bench_wakeup.cc
  DEPS tentacle::cli nlohmann_json::nlohmann_json)
