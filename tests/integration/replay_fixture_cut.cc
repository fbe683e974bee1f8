// Cuts the replay fixture (tests/data/replay_grasp.mcap, made by tests/data/make-replay-fixture.sh)
// out of a whole-rig recording of tentacle-record: the given topics, from BEFORE_S seconds before
// the coiling servo's first move to AFTER_S seconds after the recorded contact, every message with
// its payload, times and channel as recorded, and the source's session and config metadata. It
// knows the header of the motor state, the velocity command and the contact (what the fixture
// keeps), and refuses a source with no contact or with a gap in a kept writer's sequence numbers (a
// sample the recorder lost would change what detection makes of the replay). A test tool, not part
// of the rig.
//
//   replay_fixture_cut IN OUT TOPICS BEFORE_S AFTER_S     (TOPICS: comma list)
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "tentacle/mcap/reader.h"
#include "tentacle/mcap/writer.h"
#include "tentacle/transport/msg_traits.h"

namespace {

namespace mcap = tentacle::mcap;
namespace msg = tentacle::msg;

template <class T>
bool Decode(const mcap::MessageView& m, T& sample) {
  typename tentacle::transport::MsgTraits<T>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(m.size));
  std::memcpy(payload.data, m.data, m.size);
  payload.length = static_cast<std::uint32_t>(m.size);
  return type.deserialize(&payload, &sample);
}

// The header of a sample of T; an empty one when the payload does not read.
template <class T>
msg::Header HeaderOf(const mcap::MessageView& m) {
  T sample;
  return Decode(m, sample) ? sample.header() : msg::Header();
}

int Fail(const std::string& what) {
  std::fprintf(stderr, "replay_fixture_cut: %s\n", what.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 6) return Fail("usage: replay_fixture_cut IN OUT TOPICS BEFORE_S AFTER_S");
  const std::string in = argv[1], out = argv[2];
  std::set<std::string> topics;
  std::stringstream list(argv[3]);
  for (std::string t; std::getline(list, t, ',');) topics.insert(t);
  const auto before_ns = static_cast<std::uint64_t>(std::stod(argv[4]) * 1e9);
  const auto after_ns = static_cast<std::uint64_t>(std::stod(argv[5]) * 1e9);
  try {
    const mcap::Reader reader(in);
    std::map<std::string, std::uint16_t> channel_of;
    for (const auto& [id, c] : reader.channels()) channel_of[c.topic] = id;
    for (const auto& t : topics) {
      if (channel_of.count(t) == 0) return Fail(in + " has no channel " + t);
    }
    // The window: the coiling servo's (1) first nonzero goal and the first detected contact.
    std::uint64_t first_move = 0, contact = 0;
    reader.ForEachMessage([&](const mcap::MessageView& m) {
      const std::string& topic = reader.channels().at(m.channel_id).topic;
      if (topic == "tentacle/actuation/motor_state" && first_move == 0) {
        msg::MotorState s;
        if (Decode(m, s) && s.motor_id() == 1 && s.goal_velocity_rad_s() != 0.0F) {
          first_move = m.publish_time;
        }
      } else if (topic == "tentacle/detection/contact" && contact == 0) {
        msg::ContactEvent e;
        if (Decode(m, e) && e.kind() == msg::CONTACT_DETECTED) contact = m.publish_time;
      }
      return true;
    });
    if (first_move == 0 || contact == 0) return Fail(in + ": no motion or no contact recorded");
    const std::uint64_t from = first_move - before_ns, to = contact + after_ns;

    mcap::WriterOptions options;
    options.library = "tentacle replay_fixture_cut (from " + reader.library() + ")";
    options.chunk_size = 256 * 1024;
    mcap::Writer writer(out, options);
    std::map<std::uint16_t, std::uint16_t> new_id;
    for (const auto& t : topics) {
      const auto& c = reader.channels().at(channel_of[t]);
      const auto& s = reader.schemas().at(c.schema_id);
      new_id[c.id] = writer.AddChannel(writer.AddSchema(s.name, s.encoding, s.data), c.topic,
                                       c.message_encoding, c.metadata);
    }
    // The session and its configs as recorded; the recorder's counts were of the whole run, so
    // the cut's own description replaces them.
    for (const auto& [name, values] : reader.metadata()) {
      if (name != "recording") writer.AddMetadata(name, values);
    }
    writer.AddMetadata("replay_fixture", {{"source", std::filesystem::path(in).filename().string()},
                                          {"source_library", reader.library()},
                                          {"topics", argv[3]},
                                          {"from_publish_time_ns", std::to_string(from)},
                                          {"to_publish_time_ns", std::to_string(to)}});
    std::map<std::string, std::uint64_t> last_sequence;  // per writer and topic
    std::uint64_t gaps = 0, kept = 0;
    reader.ForEachMessage([&](const mcap::MessageView& m) {
      auto id = new_id.find(m.channel_id);
      if (id == new_id.end() || m.publish_time < from || m.publish_time > to) return true;
      const std::string& topic = reader.channels().at(m.channel_id).topic;
      msg::Header h;
      if (topic == "tentacle/detection/contact") {
        h = HeaderOf<msg::ContactEvent>(m);
      } else if (topic == "tentacle/actuation/motor_state") {
        h = HeaderOf<msg::MotorState>(m);
      } else if (topic == "tentacle/control/velocity_command") {
        h = HeaderOf<msg::VelocityCommand>(m);
      }
      std::uint64_t& last =
          last_sequence[h.source_id().to_string() + " " + std::to_string(m.channel_id)];
      if (last != 0 && h.sequence_number() != last + 1) gaps += h.sequence_number() - last - 1;
      last = h.sequence_number();
      writer.Write(id->second, m.sequence, m.log_time, m.publish_time, m.data, m.size);
      ++kept;
      return true;
    });
    writer.Close();
    if (gaps != 0) return Fail(in + ": " + std::to_string(gaps) + " sample(s) lost in the window");
    std::printf("%s: %llu message(s), %.3f s before the first move to %.3f s after the contact\n",
                out.c_str(), static_cast<unsigned long long>(kept),
                static_cast<double>(before_ns) / 1e9, static_cast<double>(after_ns) / 1e9);
  } catch (const std::exception& error) {
    return Fail(error.what());
  }
  return 0;
}
