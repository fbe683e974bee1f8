// FoxgloveServer (server.h) in-process on an ephemeral port of 127.0.0.1, against websocketpp
// clients (as a browser speaks) and raw sockets (for what no well-behaved client does: a
// client that stops reading, an oversized frame): advertise to early and late clients,
// subscribe and receive, bad requests answered with error statuses, a client that stops
// reading closed while another goes on, a handshake without the subprotocol refused with the
// reason, and the HTTP files.
#include "tentacle/web/server.h"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>
#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

#include "tentacle/web/protocol.h"

namespace tentacle::web {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;
using WsClient = websocketpp::client<websocketpp::config::asio_client>;

// websocketpp 0.8.2's _htonll finds the byte order once, in a function-local static written
// unguarded: with the clients and the server in one process (only here: tentacle-web calls
// websocketpp on its loop thread alone) two threads would race to write it. Found before any.
[[maybe_unused]] const std::uint64_t kByteOrderFound = websocketpp::lib::net::_htonll(1);

// Polls `done` every 5 ms until it holds or `timeout` passes (for server-side state).
template <typename Predicate>
bool Eventually(Predicate done, std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

ServerOptions Options() {
  ServerOptions options;
  options.port = 0;
  return options;
}

// One websocketpp client on its own thread; every message it receives is queued.
class TestClient {
 public:
  explicit TestClient(std::uint16_t port, bool foxglove = true) {
    client_.clear_access_channels(websocketpp::log::alevel::all);
    client_.clear_error_channels(websocketpp::log::elevel::all);
    client_.init_asio();
    client_.set_open_handler(
        [this](websocketpp::connection_hdl) { Set([this] { open_ = true; }); });
    client_.set_fail_handler([this](websocketpp::connection_hdl hdl) {
      const auto con = client_.get_con_from_hdl(hdl);
      Set([&] {
        failed_ = true;
        http_status_ = con->get_response().get_status_code();
        http_body_ = con->get_response().get_body();
      });
    });
    client_.set_close_handler([this](websocketpp::connection_hdl hdl) {
      const auto con = client_.get_con_from_hdl(hdl);
      Set([&] {
        closed_ = true;
        close_code_ = con->get_remote_close_code();
        close_reason_ = con->get_remote_close_reason();
      });
    });
    client_.set_message_handler([this](websocketpp::connection_hdl, WsClient::message_ptr m) {
      Set([&] {
        if (m->get_opcode() == websocketpp::frame::opcode::text) {
          texts_.push_back(json::parse(m->get_payload()));
        } else {
          binaries_.push_back(m->get_payload());
        }
      });
    });
    std::error_code ec;
    const auto con = client_.get_connection("ws://127.0.0.1:" + std::to_string(port) + "/", ec);
    if (foxglove) con->add_subprotocol(std::string(kSubprotocol));
    hdl_ = con->get_handle();
    client_.connect(con);
    thread_ = std::thread([this] { client_.run(); });
  }
  ~TestClient() {
    std::error_code ec;
    client_.close(hdl_, websocketpp::close::status::normal, "done", ec);
    client_.stop();
    thread_.join();
  }

  // Sends once the connection is open (websocketpp refuses a send before).
  void SendText(const std::string& text) {
    WaitFor([this] { return open_; });
    std::error_code ec;
    client_.send(hdl_, text, websocketpp::frame::opcode::text, ec);
  }
  void SendBinary(const std::string& bytes) {
    WaitFor([this] { return open_; });
    std::error_code ec;
    client_.send(hdl_, bytes, websocketpp::frame::opcode::binary, ec);
  }
  // Waits until `done` holds (under the lock) or the timeout passes.
  template <typename Predicate>
  bool WaitFor(Predicate done, std::chrono::milliseconds timeout = 5s) {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_for(lock, timeout, done);
  }
  // The first text message of `op` not taken yet, within the timeout (null when none).
  json Take(const std::string& op, std::chrono::milliseconds timeout = 5s) {
    json found;
    WaitFor(
        [&] {
          for (auto it = texts_.begin(); it != texts_.end(); ++it) {
            if ((*it)["op"] == op) {
              found = *it;
              texts_.erase(it);
              return true;
            }
          }
          return false;
        },
        timeout);
    return found;
  }
  std::size_t binary_count() {
    std::lock_guard<std::mutex> lock(mutex_);
    return binaries_.size();
  }
  std::string binary(std::size_t i) {
    std::lock_guard<std::mutex> lock(mutex_);
    return binaries_.at(i);
  }

  bool open_ = false, failed_ = false, closed_ = false;
  int http_status_ = 0;
  std::string http_body_;
  int close_code_ = 0;
  std::string close_reason_;
  std::deque<json> texts_;
  std::vector<std::string> binaries_;

 private:
  template <typename F>
  void Set(F f) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      f();
    }
    cv_.notify_all();
  }

  WsClient client_;
  websocketpp::connection_hdl hdl_;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable cv_;
};

std::string Subscribe(std::uint32_t id, std::uint32_t channel) {
  return json{{"op", "subscribe"}, {"subscriptions", {{{"id", id}, {"channelId", channel}}}}}
      .dump();
}

// A blocking TCP connection to the server, for requests no WebSocket library would send.
class RawSocket {
 public:
  explicit RawSocket(std::uint16_t port, int receive_buffer = 0) : socket_(io_) {
    socket_.open(asio::ip::tcp::v4());
    if (receive_buffer > 0) {
      socket_.set_option(asio::socket_base::receive_buffer_size(receive_buffer));
    }
    socket_.connect({asio::ip::make_address("127.0.0.1"), port});
    timeval timeout{5, 0};
    ::setsockopt(socket_.native_handle(), SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  }
  void Write(const std::string& bytes) { asio::write(socket_, asio::buffer(bytes)); }
  // Everything until the peer closes (or 5 s of silence).
  std::string ReadAll() {
    std::string out;
    char buffer[65536];
    for (;;) {
      std::error_code ec;
      const std::size_t n = socket_.read_some(asio::buffer(buffer), ec);
      if (ec || n == 0) return out;
      out.append(buffer, n);
    }
  }
  // The HTTP response head of the upgrade, byte by byte so no frame is consumed.
  std::string ReadHead() {
    std::string head;
    char c;
    while (head.find("\r\n\r\n") == std::string::npos) {
      std::error_code ec;
      if (socket_.read_some(asio::buffer(&c, 1), ec) != 1) break;
      head += c;
    }
    return head;
  }
  void Upgrade() {
    Write(
        "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
        "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
        "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n");
    const std::string head = ReadHead();
    ASSERT_NE(head.find("101"), std::string::npos) << head;
  }

 private:
  asio::io_context io_;
  asio::ip::tcp::socket socket_;
};

// A masked client frame (RFC 6455) announcing `length` bytes, with `payload` after the header.
std::string ClientFrame(std::uint8_t opcode, const std::string& payload, std::uint64_t length) {
  std::string frame(1, static_cast<char>(0x80 | opcode));
  if (length < 126) {
    frame += static_cast<char>(0x80 | length);
  } else if (length < 65536) {
    frame += static_cast<char>(0x80 | 126);
    frame += static_cast<char>(length >> 8);
    frame += static_cast<char>(length & 0xFF);
  } else {
    frame += static_cast<char>(0x80 | 127);
    for (int i = 7; i >= 0; --i) frame += static_cast<char>((length >> (8 * i)) & 0xFF);
  }
  const char mask[4] = {0x12, 0x34, 0x56, 0x78};
  frame.append(mask, 4);
  for (std::size_t i = 0; i < payload.size(); ++i)
    frame += static_cast<char>(payload[i] ^ mask[i % 4]);
  return frame;
}

// The close code of the first close frame in a server's byte stream (0 when none).
int CloseCodeIn(const std::string& bytes) {
  std::size_t at = 0;
  while (at + 2 <= bytes.size()) {
    const auto op = static_cast<std::uint8_t>(bytes[at]) & 0x0F;
    std::uint64_t length = static_cast<std::uint8_t>(bytes[at + 1]) & 0x7F;
    std::size_t header = 2;
    if (length == 126 && at + 4 <= bytes.size()) {
      length = (static_cast<std::uint8_t>(bytes[at + 2]) << 8) |
               static_cast<std::uint8_t>(bytes[at + 3]);
      header = 4;
    } else if (length == 127 && at + 10 <= bytes.size()) {
      length = 0;
      for (int i = 0; i < 8; ++i)
        length = (length << 8) | static_cast<std::uint8_t>(bytes[at + 2 + i]);
      header = 10;
    }
    if (op == 0x8 && at + header + 2 <= bytes.size()) {
      return (static_cast<std::uint8_t>(bytes[at + header]) << 8) |
             static_cast<std::uint8_t>(bytes[at + header + 1]);
    }
    at += header + length;
  }
  return 0;
}

TEST(FoxgloveServer, AdvertisesToEarlyAndLateClientsAndDeliversToSubscribers) {
  std::mutex demand_mutex;
  std::vector<std::pair<std::uint32_t, bool>> demand;  // on_demand's calls
  ServerOptions options = Options();
  options.on_demand = [&](std::uint32_t channel, bool watched) {
    std::lock_guard<std::mutex> lock(demand_mutex);
    demand.emplace_back(channel, watched);
  };
  FoxgloveServer server(options);
  const auto emg = server.AddChannel("tentacle/emg/raw", "cdr", "tentacle::msg::EmgFrame",
                                     "module tentacle {};", "omgidl");
  TestClient client(server.port());
  const json info = client.Take("serverInfo");
  ASSERT_FALSE(info.is_null());
  EXPECT_TRUE(info["capabilities"].empty());
  const json first = client.Take("advertise");
  ASSERT_EQ(first["channels"].size(), 1u);
  EXPECT_EQ(first["channels"][0]["id"], emg);
  EXPECT_EQ(first["channels"][0]["schemaEncoding"], "omgidl");

  // A JSON channel added while the client is connected is advertised to it.
  const auto dashboard =
      server.AddChannel("tentacle/dashboard", "json", "Dashboard", "{}", "jsonschema");
  const json second = client.Take("advertise");
  ASSERT_EQ(second["channels"].size(), 1u);
  EXPECT_EQ(second["channels"][0]["id"], dashboard);
  EXPECT_EQ(second["channels"][0]["encoding"], "json");

  const std::uint8_t payload[] = {1, 2, 3, 4};
  EXPECT_FALSE(server.Publish(emg, 5, payload, 4)) << "nobody subscribed";
  client.SendText(Subscribe(7, emg));
  client.SendText(Subscribe(8, dashboard));
  ASSERT_TRUE(Eventually([&] { return server.HasSubscribers(dashboard); }, 5s));
  EXPECT_TRUE(server.Publish(emg, 0x0102030405060708ull, payload, 4));
  const std::string text = R"({"activation":0.4})";
  EXPECT_TRUE(server.Publish(dashboard, 9, reinterpret_cast<const std::uint8_t*>(text.data()),
                             text.size()));
  ASSERT_TRUE(client.WaitFor([&] { return client.binaries_.size() >= 2; }));
  EXPECT_EQ(client.binary(0), MessageDataFrame(7, 0x0102030405060708ull, payload, 4));
  EXPECT_EQ(client.binary(1).substr(kMessageDataHeaderBytes), text);
  EXPECT_EQ(client.binary(1).substr(1, 4), std::string("\x08\0\0\0", 4));

  // After an unsubscribe nothing more arrives on that channel.
  client.SendText(R"({"op":"unsubscribe","subscriptionIds":[7]})");
  ASSERT_TRUE(Eventually([&] { return !server.HasSubscribers(emg); }, 5s));
  EXPECT_FALSE(server.Publish(emg, 10, payload, 4));
  EXPECT_EQ(server.counts().messages_sent, 2u);
  EXPECT_EQ(server.client_count(), 1u);
  {
    std::lock_guard<std::mutex> lock(demand_mutex);
    EXPECT_EQ(demand, (std::vector<std::pair<std::uint32_t, bool>>{
                          {emg, true}, {dashboard, true}, {emg, false}}));
  }
  // A second client on a watched channel asks for nothing more; the last one leaving does.
  {
    TestClient other(server.port());
    other.SendText(Subscribe(1, dashboard));
    ASSERT_TRUE(Eventually([&] { return server.client_count() == 2; }, 5s));
    std::this_thread::sleep_for(100ms);
  }
  client.SendText(R"({"op":"unsubscribe","subscriptionIds":[8]})");
  ASSERT_TRUE(Eventually([&] { return !server.HasSubscribers(dashboard); }, 5s));
  std::lock_guard<std::mutex> lock(demand_mutex);
  EXPECT_EQ(demand.back(), std::make_pair(dashboard, false));
  EXPECT_EQ(demand.size(), 4u);
}

TEST(FoxgloveServer, BadRequestsGetAnErrorStatusAndTheConnectionGoesOn) {
  ServerOptions options = Options();
  options.max_client_errors = 8;
  FoxgloveServer server(options);
  const auto channel = server.AddChannel("t", "cdr", "T", "struct T {};", "omgidl");
  TestClient client(server.port());
  ASSERT_FALSE(client.Take("advertise").is_null());
  const auto expect_error = [&](const std::string& contains) {
    const json status = client.Take("status");
    ASSERT_FALSE(status.is_null()) << "no status for: " << contains;
    EXPECT_EQ(status["level"], 2);
    EXPECT_NE(status["message"].get<std::string>().find(contains), std::string::npos)
        << status.dump();
  };
  client.SendText("{not json");
  expect_error("not valid JSON");
  client.SendText(Subscribe(1, 99));
  expect_error("channel 99 is not advertised");
  client.SendText(R"({"op":"unsubscribe","subscriptionIds":[5]})");
  expect_error("no subscription 5");
  client.SendText(R"({"op":"advertise","channels":[]})");
  expect_error("read-only");
  client.SendBinary(std::string("\x01\x01\0\0\0cmd", 8));
  expect_error("read-only");
  client.SendText(Subscribe(1, channel));
  client.SendText(Subscribe(1, channel));
  expect_error("subscription id 1 is in use already");
  // Still subscribed and served after six bad requests.
  ASSERT_TRUE(Eventually([&] { return server.HasSubscribers(channel); }, 5s));
  const std::uint8_t byte = 42;
  server.Publish(channel, 1, &byte, 1);
  EXPECT_TRUE(client.WaitFor([&] { return client.binaries_.size() == 1; }));
  EXPECT_FALSE(client.closed_);
  // The eighth closes it, with the reason.
  client.SendText("[]");
  client.SendText("[]");
  ASSERT_TRUE(client.WaitFor([&] { return client.closed_; }));
  EXPECT_EQ(client.close_code_, 1008);
  EXPECT_NE(client.close_reason_.find("8 bad requests"), std::string::npos) << client.close_reason_;
  EXPECT_EQ(server.counts().clients_closed_bad_input, 1u);
}

TEST(FoxgloveServer, RefusesAHandshakeWithoutTheSubprotocol) {
  FoxgloveServer server(Options());
  TestClient client(server.port(), /*foxglove=*/false);
  ASSERT_TRUE(client.WaitFor([&] { return client.failed_ || client.open_; }));
  EXPECT_TRUE(client.failed_);
  EXPECT_EQ(client.http_status_, 400);
  EXPECT_NE(client.http_body_.find("foxglove.websocket.v1"), std::string::npos)
      << client.http_body_;
  EXPECT_EQ(server.counts().clients_refused, 1u);
}

TEST(FoxgloveServer, AnOversizedFrameClosesOnlyThatClient) {
  FoxgloveServer server(Options());
  const auto channel = server.AddChannel("t", "cdr", "T", "struct T {};", "omgidl");
  TestClient good(server.port());
  good.SendText(Subscribe(1, channel));
  RawSocket raw(server.port());
  raw.Upgrade();
  raw.Write(ClientFrame(0x1, std::string(1024, ' '), 1u << 20));  // announces 1 MiB
  EXPECT_EQ(CloseCodeIn(raw.ReadAll()), 1009) << "message too big";
  ASSERT_TRUE(Eventually([&] { return server.HasSubscribers(channel); }, 5s));
  const std::uint8_t byte = 1;
  EXPECT_TRUE(server.Publish(channel, 1, &byte, 1));
  EXPECT_TRUE(good.WaitFor([&] { return good.binaries_.size() == 1; }));
  EXPECT_FALSE(good.closed_);
}

TEST(FoxgloveServer, AClientThatStopsReadingIsClosedAndTheOtherGoesOn) {
  ServerOptions options = Options();
  options.client_budget_bytes = 512 * 1024;
  FoxgloveServer server(options);
  const auto channel = server.AddChannel("t", "cdr", "T", "struct T {};", "omgidl");
  TestClient good(server.port());
  good.SendText(Subscribe(1, channel));
  RawSocket slow(server.port(), /*receive_buffer=*/4096);
  slow.Upgrade();
  slow.Write(ClientFrame(0x1, Subscribe(5, channel), Subscribe(5, channel).size()));
  // Never reads again. 16 KiB every 5 ms (3.2 MB/s): a small load the good client takes in its
  // stride even under a sanitizer, while the slow one's queue fills past its budget once the
  // kernel's socket buffers are full (a few MB).
  const std::vector<std::uint8_t> payload(16 * 1024, 0x5A);
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  std::size_t published = 0;
  while (server.counts().clients_closed_slow == 0 && std::chrono::steady_clock::now() < deadline) {
    if (server.Publish(channel, published, payload.data(), payload.size())) ++published;
    std::this_thread::sleep_for(5ms);
  }
  ASSERT_EQ(server.counts().clients_closed_slow, 1u) << "published " << published;
  // The good client has every message published so far and is still served.
  EXPECT_TRUE(good.WaitFor([&] { return good.binaries_.size() == published; }, 10s))
      << good.binary_count() << " of " << published;
  EXPECT_TRUE(server.Publish(channel, 0, payload.data(), 16));
  EXPECT_TRUE(good.WaitFor([&] { return good.binaries_.size() == published + 1; }));
  EXPECT_FALSE(good.closed_);
  // The slow client's socket is shut after the grace even though it never read the close.
  EXPECT_TRUE(Eventually([&] { return server.client_count() == 1; }, 10s)) << server.client_count();
}

TEST(FoxgloveServer, ServesFilesOverHttpOnTheSamePort) {
  const std::string dir = ::testing::TempDir() + "/web_server_" + std::to_string(getpid());
  std::filesystem::create_directories(dir + "/assets");
  std::ofstream(dir + "/assets/index.html") << "<p>dashboard</p>";
  std::ofstream(dir + "/secret.txt") << "secret";
  ServerOptions options = Options();
  options.assets_dir = dir + "/assets";
  FoxgloveServer server(options);
  const auto get = [&](const std::string& target) {
    RawSocket socket(server.port());
    socket.Write("GET " + target + " HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
    return socket.ReadAll();
  };
  const std::string index = get("/");
  EXPECT_EQ(index.rfind("HTTP/1.1 200", 0), 0u) << index;
  EXPECT_NE(index.find("Content-Type: text/html; charset=utf-8"), std::string::npos) << index;
  EXPECT_NE(index.find("<p>dashboard</p>"), std::string::npos);
  EXPECT_EQ(get("/nope.js").rfind("HTTP/1.1 404", 0), 0u);
  const std::string traversal = get("/../secret.txt");
  EXPECT_EQ(traversal.find("secret\n"), std::string::npos);
  EXPECT_EQ(traversal.rfind("HTTP/1.1 404", 0), 0u) << traversal;
  EXPECT_EQ(get("/%2e%2e/secret.txt").rfind("HTTP/1.1 404", 0), 0u);
  std::filesystem::remove_all(dir);
}

TEST(FoxgloveServer, AnswersApiPathsWithTheHookAndEverythingElseWithFiles) {
  const std::string dir = ::testing::TempDir() + "/web_api_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/index.html") << "<p>files</p>";
  ServerOptions options = Options();
  options.assets_dir = dir;
  std::string seen;
  options.http_api = [&](std::string_view method, std::string_view resource,
                         const std::string& body) {
    seen = std::string(method) + " " + std::string(resource) + " " + body;
    HttpReply reply;
    reply.status = 200;
    reply.headers = {{"Content-Type", "application/json"}};
    reply.body = "{\"ok\":true}";
    return reply;
  };
  FoxgloveServer server(options);
  const auto request = [&](const std::string& text) {
    RawSocket socket(server.port());
    socket.Write(text);
    return socket.ReadAll();
  };
  const std::string api = request(
      "POST /api/playback HTTP/1.1\r\nHost: x\r\nConnection: close\r\nContent-Length: 13\r\n\r\n"
      "{\"play\":true}");
  EXPECT_EQ(api.rfind("HTTP/1.1 200", 0), 0u) << api;
  EXPECT_NE(api.find("{\"ok\":true}"), std::string::npos) << api;
  EXPECT_EQ(seen, "POST /api/playback {\"play\":true}");
  const std::string file = request("GET / HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  EXPECT_NE(file.find("<p>files</p>"), std::string::npos) << file;
  std::filesystem::remove_all(dir);
}

TEST(FoxgloveServer, ListeningOnABusyPortNamesTheAddress) {
  FoxgloveServer first(Options());
  ServerOptions options = Options();
  options.port = first.port();
  try {
    FoxgloveServer second(options);
    FAIL() << "listened twice on " << options.port;
  } catch (const ServerError& error) {
    EXPECT_NE(std::string(error.what()).find("127.0.0.1:" + std::to_string(options.port)),
              std::string::npos)
        << error.what();
  }
  options.bind_address = "not-an-address";
  EXPECT_THROW(FoxgloveServer bad(options), ServerError);
}

}  // namespace
}  // namespace tentacle::web
