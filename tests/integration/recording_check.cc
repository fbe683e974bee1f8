// The checks of a recording read back (recording_check.h).
#include "recording_check.h"

#include <gtest/gtest.h>

#include <cstring>
#include <functional>
#include <memory>
#include <set>
#include <tuple>

#include <nlohmann/json.hpp>

#include "mcap_core_check.h"
#include "tentacle/mcap/reader.h"
#include "tentacle/msg/topic_catalog.h"
#include "tentacle/transport/msg_traits.h"

namespace tentacle::testing {
namespace {

// Deserializes a payload of the named type with its generated PubSubType; false when it cannot.
using Decoder = std::function<bool(const std::uint8_t*, std::size_t, msg::Header*)>;

template <class T>
std::pair<std::string, Decoder> DecoderOf() {
  using PubSub = typename transport::MsgTraits<T>::PubSubType;
  auto type = std::make_shared<PubSub>();
  auto sample = std::make_shared<T>();
  Decoder decode = [type, sample](const std::uint8_t* data, std::size_t size, msg::Header* header) {
    eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
    std::memcpy(payload.data, data, size);
    payload.length = static_cast<std::uint32_t>(size);
    if (!type->deserialize(&payload, sample.get())) return false;
    *header = sample->header();
    return true;
  };
  return {type->getName(), decode};
}

template <class... T>
std::map<std::string, Decoder> Decoders(const std::tuple<T...>*) {
  return {DecoderOf<T>()...};
}

}  // namespace

std::vector<std::string> AllTopics() {
  std::vector<std::string> topics;
  for (const auto& entry : msg::kTopicCatalog) topics.emplace_back(entry.topic);
  return topics;
}

namespace {

// The official reader, independent of ours: the file is valid (magic, CRCs, summary) and holds,
// per channel, read by streaming and through the indexes, the messages our Reader counted.
void ExpectMcapCoreAgrees(const std::string& path,
                          const std::map<std::uint16_t, std::string>& topic_of,
                          const std::map<std::uint16_t, std::uint64_t>& count) {
  const auto check = RunMcapCoreCheck(TENTACLE_NPM_DIR, TENTACLE_MCAP_CHECK, path);
  ASSERT_EQ(check.status, 0) << "@mcap/core refuses " << path << ": " << check.output;
  const auto json = nlohmann::json::parse(check.output, nullptr, /*allow_exceptions=*/false);
  ASSERT_TRUE(json.is_object()) << check.output;
  std::uint64_t total = 0;
  for (const auto& [id, topic] : topic_of) {
    const auto it = count.find(id);
    const std::uint64_t n = it == count.end() ? 0 : it->second;
    total += n;
    const auto& channel = json["channels"][std::to_string(id)];
    EXPECT_EQ(channel["topic"], topic);
    EXPECT_EQ(channel["stream_count"], n) << topic << ": @mcap/core streaming";
    EXPECT_EQ(channel["indexed_count"], n) << topic << ": @mcap/core through the indexes";
  }
  EXPECT_EQ(json["statistics"]["message_count"], total) << "@mcap/core: the summary's count";
}

}  // namespace

RecordingFacts ExpectGoodRecording(const std::string& path, const std::vector<std::string>& topics,
                                   bool closed) {
  RecordingFacts facts;
  std::unique_ptr<mcap::Reader> reader;
  try {
    reader = std::make_unique<mcap::Reader>(path);
  } catch (const std::exception& error) {
    ADD_FAILURE() << "cannot read the recording: " << error.what();
    return facts;
  }
  EXPECT_TRUE(reader->has_summary()) << path;
  const auto decoders = Decoders(static_cast<const transport::TopicTypes*>(nullptr));

  std::map<std::uint16_t, std::string> topic_of;
  std::map<std::uint16_t, const Decoder*> decoder_of;
  for (const auto& [id, channel] : reader->channels()) {
    topic_of[id] = channel.topic;
    EXPECT_EQ(channel.message_encoding, "cdr") << channel.topic;
    const auto schema = reader->schemas().find(channel.schema_id);
    if (schema == reader->schemas().end()) {
      ADD_FAILURE() << channel.topic << ": no schema " << channel.schema_id;
      continue;
    }
    EXPECT_EQ(schema->second.encoding, "omgidl");
    EXPECT_EQ(channel.metadata.count("type_name") ? channel.metadata.at("type_name") : "",
              schema->second.name);
    for (const auto& entry : msg::kTopicCatalog) {
      if (entry.topic != channel.topic) continue;
      EXPECT_EQ(schema->second.name, entry.type_name) << channel.topic;
      EXPECT_EQ(schema->second.data, entry.idl) << channel.topic;
    }
    const auto decoder = decoders.find(schema->second.name);
    if (decoder != decoders.end()) decoder_of[id] = &decoder->second;
  }
  EXPECT_EQ(reader->channels().size(), topics.size()) << "one channel per topic";
  for (const auto& topic : topics) {
    bool found = false;
    for (const auto& [id, name] : topic_of) found |= name == topic;
    EXPECT_TRUE(found) << "no channel for " << topic;
  }
  std::set<std::string> type_names;
  for (const auto& [id, schema] : reader->schemas()) {
    EXPECT_TRUE(type_names.insert(schema.name).second) << "one schema per type: " << schema.name;
  }

  std::map<std::uint16_t, std::uint64_t> count, first_log, last_log;
  std::map<std::pair<std::uint16_t, std::string>, std::uint64_t> last_sequence;
  std::uint64_t undecodable = 0, wrong_publish_time = 0, out_of_order = 0;
  msg::Header header;
  reader->ForEachMessage([&](const mcap::MessageView& m) {
    const auto decoder = decoder_of.find(m.channel_id);
    if (decoder == decoder_of.end() || !(*decoder->second)(m.data, m.size, &header)) {
      ++undecodable;
      return true;
    }
    if (m.publish_time != static_cast<std::uint64_t>(header.source_time_ns())) {
      ++wrong_publish_time;
    }
    if (count[m.channel_id]++ == 0) first_log[m.channel_id] = m.log_time;
    if (m.log_time < last_log[m.channel_id]) ++out_of_order;
    last_log[m.channel_id] = m.log_time;
    auto& last = last_sequence[{m.channel_id, header.source_id().to_string()}];
    if (last != 0 && header.sequence_number() > last + 1) {
      facts.sequence_gaps += header.sequence_number() - last - 1;
      facts.gaps[topic_of[m.channel_id]] += header.sequence_number() - last - 1;
    }
    last = header.sequence_number();
    return true;
  });
  EXPECT_EQ(undecodable, 0u) << "payloads the generated type does not read";
  EXPECT_EQ(wrong_publish_time, 0u) << "publish_time is not the header's source time";
  EXPECT_EQ(out_of_order, 0u) << "log times going back within a channel";
  for (const auto& [id, topic] : topic_of) {
    facts.messages[topic] = count[id];
    facts.span_s[topic] = static_cast<double>(last_log[id] - first_log[id]) / 1e9;
  }
  if (const auto* stats = reader->statistics()) {
    for (const auto& [id, topic] : topic_of) {
      const auto it = stats->channel_message_counts.find(id);
      EXPECT_EQ(it != stats->channel_message_counts.end() ? it->second : 0, count[id]) << topic;
    }
  }
  for (const auto& [name, values] : reader->metadata()) {
    if (name == "session") facts.session = values;
    if (name == "recording") facts.counts = values;
  }
  EXPECT_FALSE(facts.session.empty()) << "no session metadata";
  if (closed) {
    EXPECT_FALSE(facts.counts.empty()) << "no recording metadata at close";
    for (const auto& [id, topic] : topic_of) {
      const auto written = facts.counts.find(topic + ".written");
      EXPECT_EQ(written != facts.counts.end() ? written->second : "(none)",
                std::to_string(count[id]))
          << topic << ": the file against the recorder's own count";
    }
  }
  ExpectMcapCoreAgrees(path, topic_of, count);
  return facts;
}

}  // namespace tentacle::testing
