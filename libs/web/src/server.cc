// FoxgloveServer (server.h) on websocketpp's Asio transport (standalone Asio, ASIO_STANDALONE).
// Every websocketpp call but the thread-safe stop() happens on the loop thread: handlers run
// there, and Publish/AddChannel post their work to it. The only state shared with other threads
// is the channel table and the queue of published samples (mutexes), the per-channel subscriber
// counts and the counters (atomics).
#include "tentacle/web/server.h"

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

#include <spdlog/spdlog.h>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include "tentacle/web/http_files.h"
#include "tentacle/web/protocol.h"

namespace tentacle::web {

namespace {

using WsServer = websocketpp::server<websocketpp::config::asio>;
using websocketpp::connection_hdl;
namespace close_code = websocketpp::close::status;

// A close frame's reason holds at most 123 bytes (RFC 6455, 5.5).
std::string CloseReason(std::string reason) {
  if (reason.size() > 123) reason.resize(123);
  return reason;
}

// After a close, a client that reads nothing never takes the close frame either: its socket is
// shut this long after the close was queued.
constexpr long kCloseGraceMs = 2000;

}  // namespace

class FoxgloveServer::Impl {
 public:
  explicit Impl(ServerOptions options) : options_(std::move(options)) {
    for (auto& count : subscribers_) count.store(0);
    server_.clear_access_channels(websocketpp::log::alevel::all);
    server_.clear_error_channels(websocketpp::log::elevel::all);
    std::error_code ec;
    server_.init_asio(ec);
    if (ec) throw ServerError("cannot start Asio: " + ec.message());
    server_.set_reuse_addr(true);
    server_.set_max_message_size(options_.max_client_message_bytes);
    server_.set_max_http_body_size(options_.max_client_message_bytes);
    server_.set_close_handshake_timeout(kCloseGraceMs);
    server_.set_validate_handler([this](connection_hdl hdl) { return Validate(hdl); });
    server_.set_open_handler([this](connection_hdl hdl) { OnOpen(hdl); });
    server_.set_close_handler([this](connection_hdl hdl) { OnClose(hdl); });
    server_.set_fail_handler([this](connection_hdl hdl) { OnClose(hdl); });
    server_.set_http_handler([this](connection_hdl hdl) { OnHttp(hdl); });
    server_.set_message_handler(
        [this](connection_hdl hdl, WsServer::message_ptr message) { OnMessage(hdl, message); });

    const std::string where = options_.bind_address + ":" + std::to_string(options_.port);
    const auto address = asio::ip::make_address(options_.bind_address, ec);
    if (ec) throw ServerError("--bind '" + options_.bind_address + "': not an IP address");
    server_.listen(asio::ip::tcp::endpoint(address, options_.port), ec);
    if (ec) throw ServerError("cannot listen on " + where + ": " + ec.message());
    server_.start_accept(ec);
    if (ec) throw ServerError("cannot accept on " + where + ": " + ec.message());
    port_ = server_.get_local_endpoint(ec).port();
    session_id_ = std::to_string(std::chrono::system_clock::now().time_since_epoch().count());
    thread_ = std::thread([this] { RunLoop(); });
  }

  ~Impl() {
    stopping_.store(true);
    asio::post(server_.get_io_service(), [this] {
      std::error_code ec;
      server_.stop_listening(ec);
      for (const auto& entry : clients_) {
        if (auto con = server_.get_con_from_hdl(entry.first, ec)) {
          con->close(close_code::going_away, "tentacle-web is stopping", ec);
        }
      }
    });
    {
      std::unique_lock<std::mutex> lock(loop_mutex_);
      loop_cv_.wait_for(lock, std::chrono::milliseconds(kCloseGraceMs + 1000),
                        [this] { return loop_done_; });
    }
    server_.stop();  // whatever is left (a client that never answered the close)
    thread_.join();
  }

  std::uint16_t port() const { return port_; }

  std::uint32_t AddChannel(Channel channel) {
    std::uint32_t id = 0;
    {
      std::lock_guard<std::mutex> lock(channels_mutex_);
      if (channels_.size() >= kMaxChannels) {
        throw ServerError("AddChannel('" + channel.topic + "'): more than " +
                          std::to_string(kMaxChannels) + " channels");
      }
      id = static_cast<std::uint32_t>(channels_.size() + 1);
      channel.id = id;
      channels_.push_back(std::move(channel));
      channel_count_.store(id, std::memory_order_release);
    }
    asio::post(server_.get_io_service(), [this] {
      for (auto& entry : clients_) AdvertiseNew(entry.first, entry.second);
    });
    return id;
  }

  bool Publish(std::uint32_t channel_id, std::uint64_t receive_time_ns, const std::uint8_t* data,
               std::size_t size) {
    if (!HasSubscribers(channel_id) || stopping_.load(std::memory_order_relaxed)) return false;
    const std::size_t before = pending_bytes_.fetch_add(size);
    if (before + size > options_.pending_budget_bytes) {
      pending_bytes_.fetch_sub(size);
      samples_dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    bool first = false;
    {
      std::lock_guard<std::mutex> lock(pending_mutex_);
      first = pending_.empty();
      pending_.push_back({channel_id, receive_time_ns, {data, data + size}});
    }
    // One wake-up of the loop per batch: the samples a DDS thread delivers in a burst (the
    // receive threads' batching) go out together.
    if (first) asio::post(server_.get_io_service(), [this] { Flush(); });
    return true;
  }

  bool HasSubscribers(std::uint32_t channel_id) const {
    return channel_id >= 1 && channel_id <= channel_count_.load(std::memory_order_acquire) &&
           subscribers_[channel_id - 1].load(std::memory_order_relaxed) > 0;
  }

  std::size_t client_count() const { return client_count_.load(); }

  ServerCounts counts() const {
    ServerCounts c;
    c.clients_connected = clients_connected_.load();
    c.clients_refused = clients_refused_.load();
    c.clients_closed_slow = clients_closed_slow_.load();
    c.clients_closed_bad_input = clients_closed_bad_input_.load();
    c.messages_sent = messages_sent_.load();
    c.samples_dropped = samples_dropped_.load();
    c.http_requests = http_requests_.load();
    return c;
  }

 private:
  struct Client {
    std::map<std::uint32_t, std::uint32_t> channel_of;       // subscription id -> channel id
    std::map<std::uint32_t, std::uint32_t> subscription_of;  // channel id -> subscription id
    std::size_t advertised = 0;                              // channels_[0..advertised) sent
    int errors = 0;
    bool closing = false;
  };
  using Clients = std::map<connection_hdl, Client, std::owner_less<connection_hdl>>;

  void RunLoop() {
    for (;;) {
      try {
        server_.run();
        break;
      } catch (const std::exception& error) {
        // A handler's exception must not end the server: log it and go on serving.
        spdlog::error("tentacle-web: {}", error.what());
      }
    }
    std::lock_guard<std::mutex> lock(loop_mutex_);
    loop_done_ = true;
    loop_cv_.notify_all();
  }

  bool Validate(connection_hdl hdl) {
    const auto con = server_.get_con_from_hdl(hdl);
    for (const auto& protocol : con->get_requested_subprotocols()) {
      if (protocol == kSubprotocol) {
        con->select_subprotocol(protocol);
        return true;
      }
    }
    clients_refused_.fetch_add(1);
    con->set_status(websocketpp::http::status_code::bad_request);
    con->set_body(
        "tentacle-web speaks the Foxglove WebSocket protocol only: ask for the "
        "subprotocol " +
        std::string(kSubprotocol) + "\n");
    return false;
  }

  void OnOpen(connection_hdl hdl) {
    auto& client = clients_[hdl];
    clients_connected_.fetch_add(1);
    client_count_.store(clients_.size());
    Send(hdl, ServerInfoJson(options_.name, session_id_));
    AdvertiseNew(hdl, client);
  }

  void OnClose(connection_hdl hdl) {
    const auto it = clients_.find(hdl);
    if (it == clients_.end()) return;  // a failed handshake or plain HTTP
    const auto subscriptions = std::move(it->second.subscription_of);
    clients_.erase(it);
    for (const auto& entry : subscriptions) Unwatch(entry.first);
    client_count_.store(clients_.size());
  }

  void AdvertiseNew(connection_hdl hdl, Client& client) {
    std::vector<Channel> fresh;
    {
      std::lock_guard<std::mutex> lock(channels_mutex_);
      fresh.assign(channels_.begin() + static_cast<std::ptrdiff_t>(client.advertised),
                   channels_.end());
      client.advertised = channels_.size();
    }
    if (!fresh.empty() && !client.closing) Send(hdl, AdvertiseJson(fresh));
  }

  void OnMessage(connection_hdl hdl, const WsServer::message_ptr& message) {
    const auto it = clients_.find(hdl);
    if (it == clients_.end() || it->second.closing) return;
    Client& client = it->second;
    if (message->get_opcode() != websocketpp::frame::opcode::text) {
      const auto& bytes = message->get_payload();
      Refuse(hdl, client,
             BinaryClientMessageError(reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                      bytes.size()));
      return;
    }
    try {
      const ClientRequest request = ParseClientText(message->get_payload());
      if (const auto* subscribe = std::get_if<SubscribeRequest>(&request)) {
        Subscribe(hdl, client, *subscribe);
      } else {
        Unsubscribe(hdl, client, std::get<UnsubscribeRequest>(request));
      }
    } catch (const ParseError& error) {
      Refuse(hdl, client, error.what());
    }
  }

  void Subscribe(connection_hdl hdl, Client& client, const SubscribeRequest& request) {
    const std::uint32_t channels = channel_count_.load(std::memory_order_acquire);
    for (const auto& s : request.subscriptions) {
      if (s.channel_id < 1 || s.channel_id > channels) {
        Refuse(hdl, client,
               "subscribe: channel " + std::to_string(s.channel_id) + " is not advertised");
      } else if (client.channel_of.count(s.id) != 0) {
        Refuse(hdl, client,
               "subscribe: subscription id " + std::to_string(s.id) + " is in use already");
      } else if (client.subscription_of.count(s.channel_id) != 0) {
        Refuse(hdl, client,
               "subscribe: channel " + std::to_string(s.channel_id) +
                   " is subscribed already (subscription " +
                   std::to_string(client.subscription_of[s.channel_id]) + ")");
      } else {
        client.channel_of[s.id] = s.channel_id;
        client.subscription_of[s.channel_id] = s.id;
        if (subscribers_[s.channel_id - 1].fetch_add(1) == 0 && options_.on_demand) {
          options_.on_demand(s.channel_id, true);
        }
      }
      if (client.closing) return;
    }
  }

  void Unsubscribe(connection_hdl hdl, Client& client, const UnsubscribeRequest& request) {
    for (const std::uint32_t id : request.subscription_ids) {
      const auto it = client.channel_of.find(id);
      if (it == client.channel_of.end()) {
        Refuse(hdl, client, "unsubscribe: no subscription " + std::to_string(id));
        if (client.closing) return;
        continue;
      }
      const std::uint32_t channel = it->second;
      client.subscription_of.erase(channel);
      client.channel_of.erase(it);
      Unwatch(channel);
    }
  }

  void Unwatch(std::uint32_t channel) {
    if (subscribers_[channel - 1].fetch_sub(1) == 1 && options_.on_demand) {
      options_.on_demand(channel, false);
    }
  }

  // An error status for one bad request; past max_client_errors the client is closed.
  void Refuse(connection_hdl hdl, Client& client, const std::string& why) {
    Send(hdl, StatusJson(StatusLevel::kError, why));
    if (++client.errors >= options_.max_client_errors) {
      clients_closed_bad_input_.fetch_add(1);
      Close(hdl, client, close_code::policy_violation,
            std::to_string(client.errors) + " bad requests, the last: " + why);
    }
  }

  void Flush() {
    {
      std::lock_guard<std::mutex> lock(pending_mutex_);
      batch_.swap(pending_);
    }
    for (const auto& sample : batch_) {
      pending_bytes_.fetch_sub(sample.payload.size());
      Deliver(sample.channel_id, sample.receive_time_ns, sample.payload);
    }
    batch_.clear();  // keeps its capacity for the next swap
  }

  void Deliver(std::uint32_t channel_id, std::uint64_t receive_time_ns,
               const std::vector<std::uint8_t>& payload) {
    const std::size_t frame_size = kMessageDataHeaderBytes + payload.size();
    for (auto& [hdl, client] : clients_) {
      const auto sub = client.subscription_of.find(channel_id);
      if (sub == client.subscription_of.end() || client.closing) continue;
      std::error_code ec;
      const auto con = server_.get_con_from_hdl(hdl, ec);
      if (!con) continue;
      const std::size_t queued = con->get_buffered_amount();
      if (queued + frame_size > options_.client_budget_bytes) {
        clients_closed_slow_.fetch_add(1);
        const std::string why = "not reading: " + std::to_string(queued) +
                                " bytes queued, over the budget of " +
                                std::to_string(options_.client_budget_bytes);
        Send(hdl, StatusJson(StatusLevel::kError, why));
        Close(hdl, client, close_code::policy_violation, why);
        continue;
      }
      frame_.resize(frame_size);
      auto* out = reinterpret_cast<std::uint8_t*>(frame_.data());
      WriteMessageDataHeader(out, sub->second, receive_time_ns);
      if (!payload.empty()) {
        std::memcpy(out + kMessageDataHeaderBytes, payload.data(), payload.size());
      }
      con->send(frame_.data(), frame_.size(), websocketpp::frame::opcode::binary);
      messages_sent_.fetch_add(1, std::memory_order_relaxed);
    }
  }

  void Send(connection_hdl hdl, const std::string& text) {
    std::error_code ec;
    server_.send(hdl, text, websocketpp::frame::opcode::text, ec);
  }

  void Close(connection_hdl hdl, Client& client, close_code::value code, const std::string& why) {
    client.closing = true;
    spdlog::warn("tentacle-web: closing a client: {}", why);
    std::error_code ec;
    server_.close(hdl, code, CloseReason(why), ec);
    // A client that reads nothing never takes the close frame: shut its socket after a grace.
    server_.set_timer(kCloseGraceMs, [this, hdl](const std::error_code& timer_error) {
      if (timer_error) return;
      std::error_code ignored;
      if (clients_.count(hdl) == 0) return;
      if (auto con = server_.get_con_from_hdl(hdl, ignored)) {
        con->get_raw_socket().shutdown(asio::ip::tcp::socket::shutdown_both, ignored);
        con->get_raw_socket().close(ignored);
      }
    });
  }

  void OnHttp(connection_hdl hdl) {
    http_requests_.fetch_add(1, std::memory_order_relaxed);
    const auto con = server_.get_con_from_hdl(hdl);
    const std::string& resource = con->get_resource();
    const HttpReply reply =
        options_.http_api && resource.rfind("/api/", 0) == 0
            ? options_.http_api(con->get_request().get_method(), resource, con->get_request_body())
            : ServeFile(options_.assets_dir, con->get_request().get_method(), resource);
    con->set_status(static_cast<websocketpp::http::status_code::value>(reply.status));
    for (const auto& [name, value] : reply.headers) con->replace_header(name, value);
    con->set_body(reply.body);
  }

  const ServerOptions options_;
  WsServer server_;
  std::uint16_t port_ = 0;
  std::string session_id_;
  std::thread thread_;

  std::mutex channels_mutex_;
  std::vector<Channel> channels_;  // id = index + 1
  std::atomic<std::uint32_t> channel_count_{0};
  std::array<std::atomic<std::uint32_t>, kMaxChannels> subscribers_;

  Clients clients_;    // loop thread only
  std::string frame_;  // loop thread only: reused for every frame
  struct Sample {
    std::uint32_t channel_id;
    std::uint64_t receive_time_ns;
    std::vector<std::uint8_t> payload;
  };
  std::mutex pending_mutex_;
  std::vector<Sample> pending_;  // published, not taken by the loop yet
  std::vector<Sample> batch_;    // loop thread only: the batch being sent
  std::atomic<std::size_t> pending_bytes_{0};
  std::atomic<bool> stopping_{false};

  std::mutex loop_mutex_;
  std::condition_variable loop_cv_;
  bool loop_done_ = false;

  std::atomic<std::size_t> client_count_{0};
  std::atomic<std::uint64_t> clients_connected_{0}, clients_refused_{0}, clients_closed_slow_{0},
      clients_closed_bad_input_{0}, messages_sent_{0}, samples_dropped_{0}, http_requests_{0};
};

FoxgloveServer::FoxgloveServer(ServerOptions options)
    : impl_(std::make_unique<Impl>(std::move(options))) {}
FoxgloveServer::~FoxgloveServer() = default;
std::uint16_t FoxgloveServer::port() const { return impl_->port(); }

std::uint32_t FoxgloveServer::AddChannel(std::string_view topic, std::string_view encoding,
                                         std::string_view schema_name, std::string_view schema,
                                         std::string_view schema_encoding) {
  Channel channel;
  channel.topic = topic;
  channel.encoding = encoding;
  channel.schema_name = schema_name;
  channel.schema = schema;
  channel.schema_encoding = schema_encoding;
  return impl_->AddChannel(std::move(channel));
}

bool FoxgloveServer::Publish(std::uint32_t channel_id, std::uint64_t receive_time_ns,
                             const std::uint8_t* data, std::size_t size) {
  return impl_->Publish(channel_id, receive_time_ns, data, size);
}
bool FoxgloveServer::HasSubscribers(std::uint32_t channel_id) const {
  return impl_->HasSubscribers(channel_id);
}
std::size_t FoxgloveServer::client_count() const { return impl_->client_count(); }
ServerCounts FoxgloveServer::counts() const { return impl_->counts(); }

}  // namespace tentacle::web
