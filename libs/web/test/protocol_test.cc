// The Foxglove protocol's messages (protocol.h), each encoded and read back as a client would,
// and every kind of client text the parser refuses, with the field named.
#include "tentacle/web/protocol.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace tentacle::web {
namespace {

using nlohmann::json;

std::string ErrorOf(std::string_view text) {
  try {
    ParseClientText(text);
  } catch (const ParseError& error) {
    return error.what();
  }
  return "(accepted)";
}

TEST(Protocol, ServerInfoAdvertisesNoCapability) {
  const json info = json::parse(ServerInfoJson("tentacle-web", "42"));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["name"], "tentacle-web");
  EXPECT_EQ(info["sessionId"], "42");
  EXPECT_TRUE(info["capabilities"].is_array());
  EXPECT_TRUE(info["capabilities"].empty()) << "read-only: no clientPublish, no parameters";
}

TEST(Protocol, AdvertiseCarriesEveryChannelField) {
  Channel cdr{3, "tentacle/emg/raw", "cdr", "tentacle::msg::EmgFrame", "module x {};", "omgidl"};
  Channel plain{4, "tentacle/dashboard", "json", "Dashboard", "{}", ""};
  const json a = json::parse(AdvertiseJson({cdr, plain}));
  EXPECT_EQ(a["op"], "advertise");
  ASSERT_EQ(a["channels"].size(), 2u);
  EXPECT_EQ(a["channels"][0], (json{{"id", 3},
                                    {"topic", "tentacle/emg/raw"},
                                    {"encoding", "cdr"},
                                    {"schemaName", "tentacle::msg::EmgFrame"},
                                    {"schema", "module x {};"},
                                    {"schemaEncoding", "omgidl"}}));
  EXPECT_FALSE(a["channels"][1].contains("schemaEncoding")) << "left out when empty";
}

TEST(Protocol, UnadvertiseAndStatus) {
  EXPECT_EQ(json::parse(UnadvertiseJson({1, 7})),
            (json{{"op", "unadvertise"}, {"channelIds", {1, 7}}}));
  const json s = json::parse(StatusJson(StatusLevel::kError, "bad \xff bytes"));
  EXPECT_EQ(s["op"], "status");
  EXPECT_EQ(s["level"], 2);
  EXPECT_NE(s["message"].get<std::string>().find("bad"), std::string::npos);
  EXPECT_EQ(json::parse(StatusJson(StatusLevel::kWarning, "w"))["level"], 1);
  EXPECT_EQ(json::parse(StatusJson(StatusLevel::kInfo, "i"))["level"], 0);
}

TEST(Protocol, MessageDataIsOpcodeSubscriptionTimeAndPayload) {
  const std::uint8_t payload[] = {0xAA, 0xBB, 0xCC};
  const std::string f = MessageDataFrame(0x01020304u, 0x1122334455667788ull, payload, 3);
  ASSERT_EQ(f.size(), kMessageDataHeaderBytes + 3);
  const std::string expected("\x01\x04\x03\x02\x01\x88\x77\x66\x55\x44\x33\x22\x11\xAA\xBB\xCC",
                             16);
  EXPECT_EQ(f, expected);
  EXPECT_EQ(MessageDataFrame(1, 2, nullptr, 0).size(), kMessageDataHeaderBytes);
}

TEST(Protocol, ParsesSubscribe) {
  const auto request = ParseClientText(
      R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":1},{"id":4294967295,"channelId":9}]})");
  const auto& s = std::get<SubscribeRequest>(request);
  ASSERT_EQ(s.subscriptions.size(), 2u);
  EXPECT_EQ(s.subscriptions[0].id, 0u);
  EXPECT_EQ(s.subscriptions[0].channel_id, 1u);
  EXPECT_EQ(s.subscriptions[1].id, 4294967295u);
  EXPECT_EQ(s.subscriptions[1].channel_id, 9u);
}

TEST(Protocol, ParsesUnsubscribe) {
  const auto request = ParseClientText(R"({"op":"unsubscribe","subscriptionIds":[3,5]})");
  EXPECT_EQ(std::get<UnsubscribeRequest>(request).subscription_ids,
            (std::vector<std::uint32_t>{3, 5}));
}

TEST(Protocol, RefusesMalformedTextNamingTheProblem) {
  EXPECT_EQ(ErrorOf("{\"op\":"), "not valid JSON");
  EXPECT_EQ(ErrorOf("[1]"), "a JSON array, not an object");
  EXPECT_EQ(ErrorOf("{}"), "no 'op'");
  EXPECT_EQ(ErrorOf(R"({"op":3})"), "'op' is number, not text");
  EXPECT_EQ(ErrorOf(R"({"op":"launch"})"), "unknown op 'launch'");
  EXPECT_EQ(ErrorOf(R"({"op":"subscribe"})"), "subscribe: no 'subscriptions'");
  EXPECT_EQ(ErrorOf(R"({"op":"subscribe","subscriptions":{}})"),
            "subscribe: 'subscriptions' is object, not an array");
  EXPECT_EQ(ErrorOf(R"({"op":"subscribe","subscriptions":[1]})"),
            "subscribe: subscriptions[0] is number, not an object");
  EXPECT_EQ(ErrorOf(R"({"op":"subscribe","subscriptions":[{"id":1}]})"),
            "subscribe: subscriptions[0]: no 'channelId'");
  EXPECT_EQ(ErrorOf(R"({"op":"subscribe","subscriptions":[{"id":"1","channelId":1}]})"),
            "subscribe: subscriptions[0]: 'id' is string, not an integer");
  EXPECT_EQ(ErrorOf(R"({"op":"subscribe","subscriptions":[{"id":1.5,"channelId":1}]})"),
            "subscribe: subscriptions[0]: 'id' is number, not an integer");
  EXPECT_EQ(ErrorOf(R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})"),
            "subscribe: subscriptions[0]: 'id' is outside 0..4294967295");
  EXPECT_EQ(ErrorOf(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":4294967296}]})"),
            "subscribe: subscriptions[0]: 'channelId' is outside 0..4294967295");
  EXPECT_EQ(
      ErrorOf(
          R"({"op":"subscribe","subscriptions":[{"id":2,"channelId":1},{"id":2,"channelId":3}]})"),
      "subscribe: subscriptions[1]: subscription id 2 appears twice");
  EXPECT_EQ(ErrorOf(R"({"op":"unsubscribe","subscriptionIds":[1,"x"]})"),
            "unsubscribe: subscriptionIds[1]: 'id' is string, not an integer");
}

TEST(Protocol, RefusesOversizedText) {
  EXPECT_EQ(ErrorOf(std::string(kMaxClientTextBytes + 1, ' ')),
            "message of 65537 bytes, more than 65536");
  json many = json::array();
  for (std::size_t i = 0; i <= kMaxSubscriptionsPerMessage; ++i) many.push_back(i);
  EXPECT_EQ(ErrorOf(json{{"op", "unsubscribe"}, {"subscriptionIds", many}}.dump()),
            "unsubscribe: 'subscriptionIds' has 1025 entries, more than 1024");
}

TEST(Protocol, RefusesEveryWritingOpAsReadOnly) {
  for (const char* op : {"advertise", "unadvertise", "setParameters", "getParameters",
                         "subscribeParameterUpdates", "fetchAsset", "subscribeConnectionGraph"}) {
    const std::string error = ErrorOf(json{{"op", op}}.dump());
    EXPECT_NE(error.find("read-only"), std::string::npos) << op << ": " << error;
  }
  const std::uint8_t publish[] = {0x01, 1, 0, 0, 0, 'x'};
  EXPECT_EQ(BinaryClientMessageError(publish, sizeof(publish)),
            "binary 0x01 (client message data) refused: this server is read-only (no "
            "'clientPublish' or 'services' capability)");
  EXPECT_EQ(BinaryClientMessageError(nullptr, 0), "empty binary message");
}

}  // namespace
}  // namespace tentacle::web
