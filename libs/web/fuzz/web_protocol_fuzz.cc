// libFuzzer entry for what a WebSocket client can send tentacle-web (libs/web/protocol.h). Byte 0
// picks the frame type (bit 0 set: binary, else text); the rest is the frame's payload.
// Invariants: a text frame either parses into a subscribe or unsubscribe that keeps the limits
// (at most kMaxSubscriptionsPerMessage entries, a subscription id at most once per subscribe) or
// throws ParseError with a non-empty message, never anything else; the same bytes parse the same
// way again; the error's status message is valid JSON whatever bytes the error quotes; a binary
// frame is always refused with a reason. A broken invariant aborts.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>
#include <string_view>
#include <variant>

#include <nlohmann/json.hpp>

#include "tentacle/web/protocol.h"

namespace {

using namespace tentacle::web;

void Require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "web protocol fuzz invariant broken: %s\n", what);
  std::abort();
}

// The request as text, to compare two parses.
std::string Describe(const ClientRequest& request) {
  std::string out;
  if (const auto* s = std::get_if<SubscribeRequest>(&request)) {
    out = "s";
    for (const auto& e : s->subscriptions) {
      out += ' ' + std::to_string(e.id) + ':' + std::to_string(e.channel_id);
    }
  } else {
    out = "u";
    for (const auto id : std::get<UnsubscribeRequest>(request).subscription_ids) {
      out += ' ' + std::to_string(id);
    }
  }
  return out;
}

std::string Parse(std::string_view text, bool* ok) {
  try {
    const ClientRequest request = ParseClientText(text);
    *ok = true;
    if (const auto* s = std::get_if<SubscribeRequest>(&request)) {
      Require(s->subscriptions.size() <= kMaxSubscriptionsPerMessage, "subscribe within limit");
      std::set<std::uint32_t> ids;
      for (const auto& e : s->subscriptions) {
        Require(ids.insert(e.id).second, "subscription ids unique");
      }
    } else {
      Require(std::get<UnsubscribeRequest>(request).subscription_ids.size() <=
                  kMaxSubscriptionsPerMessage,
              "unsubscribe within limit");
    }
    return Describe(request);
  } catch (const ParseError& error) {
    *ok = false;
    const std::string what = error.what();
    Require(!what.empty(), "a ParseError names the problem");
    const auto status = nlohmann::json::parse(StatusJson(StatusLevel::kError, what), nullptr,
                                              /*allow_exceptions=*/false);
    Require(!status.is_discarded() && status.at("op") == "status", "the status is valid JSON");
    return "error: " + what;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const bool binary = (data[0] & 1) != 0;
  const std::string_view payload(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (binary) {
    const std::string why = BinaryClientMessageError(data + 1, size - 1);
    Require(why.find("refused") != std::string::npos || why == "empty binary message",
            "a binary frame is refused");
    return 0;
  }
  bool first_ok = false, second_ok = false;
  const std::string first = Parse(payload, &first_ok);
  const std::string second = Parse(payload, &second_ok);
  Require(first_ok == second_ok && first == second, "the same bytes parse the same way");
  return 0;
}
