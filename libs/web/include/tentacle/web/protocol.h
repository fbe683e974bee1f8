// The subset of the Foxglove WebSocket protocol (foxglove.websocket.v1) that tentacle-web speaks,
// as pure functions: no sockets, no threads, no DDS (docs/web.md). The server's messages are
// encoded here (serverInfo, advertise, unadvertise, status as JSON text; messageData as the
// binary frame: opcode 0x01, subscription id u32 LE, receive time u64 LE ns, payload), and the
// client's text messages are parsed here into subscribe/unsubscribe requests. Everything else a
// client may send (its own channels, parameters, services, malformed JSON, wrong types, unknown
// ops, oversized text) is a ParseError naming what was wrong: the server is read-only, so nothing
// a client sends can reach the rig.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace tentacle::web {

/// The WebSocket subprotocol a client must ask for.
inline constexpr std::string_view kSubprotocol = "foxglove.websocket.v1";
/// Binary opcode of a server's Message Data frame.
inline constexpr std::uint8_t kMessageDataOpcode = 0x01;
/// Opcode + subscription id + receive time in front of every Message Data payload.
inline constexpr std::size_t kMessageDataHeaderBytes = 1 + 4 + 8;
/// A client's text message longer than this is refused: a subscribe to every channel is < 8 KiB.
inline constexpr std::size_t kMaxClientTextBytes = 64 * 1024;
/// Subscriptions (or subscription ids) one client message may carry.
inline constexpr std::size_t kMaxSubscriptionsPerMessage = 1024;

/// One advertised channel (a topic with its encoding and schema).
struct Channel {
  std::uint32_t id = 0;
  std::string topic;            ///< e.g. "tentacle/emg/raw"
  std::string encoding;         ///< message encoding: "cdr", "json"
  std::string schema_name;      ///< e.g. "tentacle::msg::EmgFrame"
  std::string schema;           ///< text of the schema (omgidl IDL, a JSON schema)
  std::string schema_encoding;  ///< "omgidl", "jsonschema"; "" leaves the field out
};

/// Status levels of the spec.
enum class StatusLevel : int { kInfo = 0, kWarning = 1, kError = 2 };

/// serverInfo: `name`, no capabilities (read-only: no clientPublish, parameters or services).
std::string ServerInfoJson(std::string_view name, std::string_view session_id);
/// advertise of `channels`.
std::string AdvertiseJson(const std::vector<Channel>& channels);
/// unadvertise of `channel_ids`.
std::string UnadvertiseJson(const std::vector<std::uint32_t>& channel_ids);
/// status with `level` and `message`.
std::string StatusJson(StatusLevel level, std::string_view message);

/// Writes the Message Data header (kMessageDataHeaderBytes) to `out`; the payload follows it.
void WriteMessageDataHeader(std::uint8_t* out, std::uint32_t subscription_id,
                            std::uint64_t receive_time_ns) noexcept;
/// The whole Message Data frame of `size` payload bytes.
std::string MessageDataFrame(std::uint32_t subscription_id, std::uint64_t receive_time_ns,
                             const std::uint8_t* data, std::size_t size);

/// A client's text message that is no valid subscribe or unsubscribe; what() names the problem.
class ParseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Subscription {
  std::uint32_t id = 0;          ///< chosen by the client, unique per connection
  std::uint32_t channel_id = 0;  ///< an advertised channel
};
struct SubscribeRequest {
  std::vector<Subscription> subscriptions;
};
struct UnsubscribeRequest {
  std::vector<std::uint32_t> subscription_ids;
};
using ClientRequest = std::variant<SubscribeRequest, UnsubscribeRequest>;

/// Parses one client text message. Throws ParseError for: more than kMaxClientTextBytes, not
/// JSON, not an object, no string `op`, an op of the spec this read-only server refuses (client
/// advertise/unadvertise, parameters, services, connection graph, assets), an unknown op, a field
/// missing or of the wrong type, an id outside u32, more than kMaxSubscriptionsPerMessage entries,
/// a subscription id twice in one message.
ClientRequest ParseClientText(std::string_view text);

/// Why a binary client message is refused (client message data, service calls: never accepted).
std::string BinaryClientMessageError(const std::uint8_t* data, std::size_t size);

}  // namespace tentacle::web
