# The Foxglove WebSocket protocol and the one-port HTTP + WebSocket server of tentacle-web
# (docs/web.md): Debian's websocketpp (header-only) over the standalone Asio that Fast DDS
# already brings, JSON through nlohmann-json.
# Debian's websocketpp-config.cmake declares itself unsuitable (a header-only package, built
# 32-bit), so the headers are found directly.
find_path(WEBSOCKETPP_INCLUDE_DIR websocketpp/version.hpp REQUIRED)

tentacle_cc_library(NAME web_protocol SRCS src/protocol.cc src/http_files.cc
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
tentacle_cc_library(NAME web SRCS src/server.cc
  DEPS tentacle::web_protocol PRIVATE_DEPS spdlog::spdlog Threads::Threads)
target_include_directories(tentacle_web SYSTEM PRIVATE ${WEBSOCKETPP_INCLUDE_DIR})
# One HTTP stack, Asio without Boost; websocketpp's own headers trip our warnings.
target_compile_definitions(tentacle_web PRIVATE ASIO_STANDALONE _WEBSOCKETPP_CPP11_STL_)
# GCC 12 sees a "potential null pointer dereference" in Asio's scheduler (this_thread, never null
# on the thread that runs it), inlined into our file: Asio's, not ours.
target_compile_options(tentacle_web PRIVATE -Wno-null-dereference)
if(TENTACLE_SANITIZE_THREAD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(tentacle_web PRIVATE -Wno-tsan)  # Asio's fences (ecosystem notes)
endif()

tentacle_cc_test(NAME web_protocol_test SRCS test/protocol_test.cc test/http_files_test.cc
  DEPS tentacle::web_protocol nlohmann_json::nlohmann_json LABELS unit)
tentacle_cc_test(NAME web_server_test SRCS test/server_test.cc
  DEPS tentacle::web nlohmann_json::nlohmann_json Threads::Threads LABELS unit TIMEOUT 120)
if(TARGET web_server_test)
  target_include_directories(web_server_test SYSTEM PRIVATE ${WEBSOCKETPP_INCLUDE_DIR})
  target_compile_definitions(web_server_test PRIVATE ASIO_STANDALONE _WEBSOCKETPP_CPP11_STL_)
  target_compile_options(web_server_test PRIVATE -Wno-null-dereference)
endif()

add_subdirectory(fuzz)
