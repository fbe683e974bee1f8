// The Foxglove protocol's messages (protocol.h): JSON through nlohmann::json, parsed with
// exceptions off (an invalid document is a discarded value, not a throw) and checked field by
// field so that every refusal names the field.
#include "tentacle/web/protocol.h"

#include <cstdio>
#include <cstring>
#include <limits>
#include <set>

#include <nlohmann/json.hpp>

namespace tentacle::web {

namespace {

using nlohmann::json;

// Ops of the spec that a client may send but a read-only server without those capabilities
// refuses, with the capability the client would have needed.
struct RefusedOp {
  std::string_view op, capability;
};
constexpr RefusedOp kRefusedOps[] = {
    {"advertise", "clientPublish"},
    {"unadvertise", "clientPublish"},
    {"getParameters", "parameters"},
    {"setParameters", "parameters"},
    {"subscribeParameterUpdates", "parametersSubscribe"},
    {"unsubscribeParameterUpdates", "parametersSubscribe"},
    {"subscribeConnectionGraph", "connectionGraph"},
    {"unsubscribeConnectionGraph", "connectionGraph"},
    {"fetchAsset", "assets"},
};

std::uint32_t U32Field(const json& object, const char* field, const std::string& where) {
  const auto it = object.find(field);
  if (it == object.end()) throw ParseError(where + ": no '" + field + "'");
  if (!it->is_number_integer()) {
    throw ParseError(where + ": '" + field + "' is " + it->type_name() + ", not an integer");
  }
  const bool in_range =
      it->is_number_unsigned()
          ? it->get<std::uint64_t>() <= std::numeric_limits<std::uint32_t>::max()
          : it->get<std::int64_t>() >= 0 &&
                it->get<std::int64_t>() <= std::numeric_limits<std::uint32_t>::max();
  if (!in_range) throw ParseError(where + ": '" + field + "' is outside 0..4294967295");
  return static_cast<std::uint32_t>(it->get<std::uint64_t>());
}

const json& ArrayField(const json& object, const char* field, const std::string& where) {
  const auto it = object.find(field);
  if (it == object.end()) throw ParseError(where + ": no '" + field + "'");
  if (!it->is_array()) {
    throw ParseError(where + ": '" + field + "' is " + it->type_name() + ", not an array");
  }
  if (it->size() > kMaxSubscriptionsPerMessage) {
    throw ParseError(where + ": '" + field + "' has " + std::to_string(it->size()) +
                     " entries, more than " + std::to_string(kMaxSubscriptionsPerMessage));
  }
  return *it;
}

SubscribeRequest ParseSubscribe(const json& message) {
  SubscribeRequest request;
  const json& list = ArrayField(message, "subscriptions", "subscribe");
  std::set<std::uint32_t> ids;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string where = "subscribe: subscriptions[" + std::to_string(i) + "]";
    if (!list[i].is_object()) {
      throw ParseError(where + " is " + list[i].type_name() + ", not an object");
    }
    Subscription s;
    s.id = U32Field(list[i], "id", where);
    s.channel_id = U32Field(list[i], "channelId", where);
    if (!ids.insert(s.id).second) {
      throw ParseError(where + ": subscription id " + std::to_string(s.id) + " appears twice");
    }
    request.subscriptions.push_back(s);
  }
  return request;
}

UnsubscribeRequest ParseUnsubscribe(const json& message) {
  UnsubscribeRequest request;
  const json& list = ArrayField(message, "subscriptionIds", "unsubscribe");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const json holder = {{"id", list[i]}};
    request.subscription_ids.push_back(
        U32Field(holder, "id", "unsubscribe: subscriptionIds[" + std::to_string(i) + "]"));
  }
  return request;
}

void PutLe(std::uint8_t* out, std::uint64_t value, int bytes) noexcept {
  for (int i = 0; i < bytes; ++i) out[i] = static_cast<std::uint8_t>(value >> (8 * i));
}

}  // namespace

std::string ServerInfoJson(std::string_view name, std::string_view session_id) {
  return json{{"op", "serverInfo"},
              {"name", name},
              {"capabilities", json::array()},
              {"supportedEncodings", json::array()},
              {"metadata", json::object()},
              {"sessionId", session_id}}
      .dump();
}

std::string AdvertiseJson(const std::vector<Channel>& channels) {
  json list = json::array();
  for (const auto& c : channels) {
    json entry = {{"id", c.id},
                  {"topic", c.topic},
                  {"encoding", c.encoding},
                  {"schemaName", c.schema_name},
                  {"schema", c.schema}};
    if (!c.schema_encoding.empty()) entry["schemaEncoding"] = c.schema_encoding;
    list.push_back(std::move(entry));
  }
  return json{{"op", "advertise"}, {"channels", std::move(list)}}.dump();
}

std::string UnadvertiseJson(const std::vector<std::uint32_t>& channel_ids) {
  return json{{"op", "unadvertise"}, {"channelIds", channel_ids}}.dump();
}

std::string StatusJson(StatusLevel level, std::string_view message) {
  // Replace, not throw, on invalid UTF-8: the message may quote a client's bytes.
  return json{{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}}.dump(
      -1, ' ', false, json::error_handler_t::replace);
}

void WriteMessageDataHeader(std::uint8_t* out, std::uint32_t subscription_id,
                            std::uint64_t receive_time_ns) noexcept {
  out[0] = kMessageDataOpcode;
  PutLe(out + 1, subscription_id, 4);
  PutLe(out + 5, receive_time_ns, 8);
}

std::string MessageDataFrame(std::uint32_t subscription_id, std::uint64_t receive_time_ns,
                             const std::uint8_t* data, std::size_t size) {
  std::string frame(kMessageDataHeaderBytes + size, '\0');
  auto* out = reinterpret_cast<std::uint8_t*>(frame.data());
  WriteMessageDataHeader(out, subscription_id, receive_time_ns);
  if (size > 0) std::memcpy(out + kMessageDataHeaderBytes, data, size);
  return frame;
}

ClientRequest ParseClientText(std::string_view text) {
  if (text.size() > kMaxClientTextBytes) {
    throw ParseError("message of " + std::to_string(text.size()) + " bytes, more than " +
                     std::to_string(kMaxClientTextBytes));
  }
  const json message = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (message.is_discarded()) throw ParseError("not valid JSON");
  if (!message.is_object()) {
    throw ParseError(std::string("a JSON ") + message.type_name() + ", not an object");
  }
  const auto op = message.find("op");
  if (op == message.end()) throw ParseError("no 'op'");
  if (!op->is_string()) throw ParseError(std::string("'op' is ") + op->type_name() + ", not text");
  const auto& name = op->get_ref<const std::string&>();
  if (name == "subscribe") return ParseSubscribe(message);
  if (name == "unsubscribe") return ParseUnsubscribe(message);
  for (const auto& refused : kRefusedOps) {
    if (name == refused.op) {
      throw ParseError("op '" + name + "' refused: this server is read-only (no '" +
                       std::string(refused.capability) + "' capability)");
    }
  }
  // Quote at most 64 bytes of a client's op: the status message goes back to it.
  throw ParseError("unknown op '" + name.substr(0, 64) + "'");
}

std::string BinaryClientMessageError(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return "empty binary message";
  const unsigned opcode = data[0];
  const char* what = opcode == 0x01   ? "client message data"
                     : opcode == 0x02 ? "service call request"
                                      : "unknown binary opcode";
  char hex[8];
  std::snprintf(hex, sizeof(hex), "0x%02x", opcode);
  return std::string("binary ") + hex + " (" + what +
         ") refused: this server is read-only (no 'clientPublish' or 'services' capability)";
}

}  // namespace tentacle::web
