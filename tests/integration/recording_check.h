// What every recording tentacle-record closed must hold, checked with gtest expectations after
// reading it back with tentacle::mcap::Reader and with Foxglove's @mcap/core (shared by
// record_test and sim_rig_test): one channel per recorded topic (`cdr`, its type named) with the
// catalog's schema (`omgidl`), the summary's counts equal to the recorder's own ("recording"
// metadata), every payload read by the generated PubSubType with publish_time = its header's source
// time, log times ascending per channel, and no gap in any writer's sequence numbers.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace tentacle::testing {

struct RecordingFacts {
  std::map<std::string, std::uint64_t> messages;  ///< per topic
  std::map<std::string, double> span_s;           ///< first to last log time, per topic
  std::map<std::string, std::string> session;     ///< the "session" metadata
  std::map<std::string, std::string> counts;      ///< the "recording" metadata ({} when absent)
  std::uint64_t sequence_gaps = 0;                ///< samples missing in the writers' sequences
  std::map<std::string, std::uint64_t> gaps;      ///< the same, per topic
};

/// Reads `path` and checks it (EXPECT_*); `topics` are those it must have a channel for.
/// `closed`: the recorder closed the file (counts metadata present); false for a recovered one.
RecordingFacts ExpectGoodRecording(const std::string& path, const std::vector<std::string>& topics,
                                   bool closed);

/// Every topic of the catalog.
std::vector<std::string> AllTopics();

}  // namespace tentacle::testing
