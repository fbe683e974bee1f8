// FoxgloveServer: one port that serves files over plain HTTP (an assets folder: the dashboard)
// and the Foxglove WebSocket protocol (protocol.h) to any number of clients, on websocketpp
// with the standalone Asio Fast DDS brings (docs/web.md). It runs its Asio loop on one thread of
// its own at the default scheduler: every connection's state lives on that thread alone.
// Publish() is called on DDS threads and never blocks them on a client: with no subscriber it
// returns after one atomic load; otherwise it copies the payload and posts it to the loop, which
// sends a frame to each subscribed client. A client that stops reading is closed when the bytes
// queued for it pass its budget, and the others go on; what waits for the loop itself is
// bounded too (samples past that bound are dropped and counted). Read-only: no capability is
// advertised, and nothing a client sends but subscribe/unsubscribe is accepted.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>

#include "tentacle/web/http_files.h"

namespace tentacle::web {

struct ServerOptions {
  std::string bind_address = "127.0.0.1";  ///< loopback: --bind exposes it on purpose
  std::uint16_t port = 8765;               ///< Foxglove's default; 0: an ephemeral port
  std::string assets_dir;                  ///< files served over HTTP; "": HTTP answers 404
  std::string name = "tentacle-web";       ///< serverInfo's name
  /// A client's frame larger than this closes it (1009, message too big). A subscribe to every
  /// channel is < 8 KiB.
  std::size_t max_client_message_bytes = 64 * 1024;
  /// Bytes queued for one client beyond which it is closed (1008): the EMG stream is ~0.3 MB/s,
  /// so 8 MiB is tens of seconds of everything, well past a browser's hiccup.
  std::size_t client_budget_bytes = 8u << 20;
  /// Payload bytes waiting for the loop thread beyond which Publish drops samples.
  std::size_t pending_budget_bytes = 16u << 20;
  /// Bad text messages (each answered with an error status) after which a client is closed.
  int max_client_errors = 16;
  /// Called on the server's thread when a channel gets its first subscriber (true) and when it
  /// loses its last (false), so that a source may run only while someone watches. Must not
  /// block for long (it holds up every client).
  std::function<void(std::uint32_t channel_id, bool watched)> on_demand;
  /// Answers the HTTP requests whose path starts with /api/ instead of the files (the recording
  /// player's controls); empty: those paths are files like any other. On the server's thread;
  /// the body is at most max_client_message_bytes.
  std::function<HttpReply(std::string_view method, std::string_view resource,
                          const std::string& body)>
      http_api;
};

/// Figures of the server since it started (thread-safe reads).
struct ServerCounts {
  std::uint64_t clients_connected = 0;  ///< WebSocket connections opened
  std::uint64_t clients_refused = 0;    ///< handshakes refused (no foxglove.websocket.v1)
  std::uint64_t clients_closed_slow = 0;
  std::uint64_t clients_closed_bad_input = 0;
  std::uint64_t messages_sent = 0;    ///< Message Data frames queued to clients
  std::uint64_t samples_dropped = 0;  ///< Publish over pending_budget_bytes
  std::uint64_t http_requests = 0;
};

class ServerError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class FoxgloveServer {
 public:
  /// Listens on options.bind_address:options.port and starts the loop thread. Throws ServerError
  /// naming the address when it cannot listen (in use, not an address of this host).
  explicit FoxgloveServer(ServerOptions options);
  /// Closes every connection (going away) and joins the loop thread.
  ~FoxgloveServer();
  FoxgloveServer(const FoxgloveServer&) = delete;
  FoxgloveServer& operator=(const FoxgloveServer&) = delete;

  /// The port it listens on (the ephemeral one when options.port was 0).
  std::uint16_t port() const;

  /// Adds a channel and advertises it to every client, now and to those that connect later.
  /// Returns its id (1, 2, ...). Thread-safe. Throws ServerError past kMaxChannels.
  std::uint32_t AddChannel(std::string_view topic, std::string_view encoding,
                           std::string_view schema_name, std::string_view schema,
                           std::string_view schema_encoding);
  static constexpr std::uint32_t kMaxChannels = 256;

  /// Sends `size` bytes as one message of `channel_id` received at `receive_time_ns` (ns since
  /// the Unix epoch) to every client subscribed to it. Thread-safe, never waits for a client;
  /// false when nobody is subscribed, the id is unknown, or the sample was dropped.
  bool Publish(std::uint32_t channel_id, std::uint64_t receive_time_ns, const std::uint8_t* data,
               std::size_t size);

  /// True when at least one client is subscribed to `channel_id` (a publisher may skip work).
  bool HasSubscribers(std::uint32_t channel_id) const;
  /// WebSocket clients connected now.
  std::size_t client_count() const;
  ServerCounts counts() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tentacle::web
