// A recording for the export tests, written with tentacle::mcap::Writer from real samples
// serialized by the generated PubSubTypes, laid out as tentacle-record lays its files out (one
// cdr channel per topic, one omgidl schema per type: the IDL with header.idl inlined, named by the
// fully qualified type). It plays a 3 s grasp: the EMG envelope of channel 0 rises at 0.5 s, the
// activation crosses its threshold, the coiling motor (id 1) turns and its current climbs, a
// contact is detected at 1.8 s and released at 2.7 s, the zones follow the rotation; Health
// carries sequences of endpoints.
#pragma once

#include <cstdint>
#include <map>
#include <string>

namespace tentacle::exporter::testing {

/// Start of the recording, ns since the epoch.
inline constexpr std::int64_t kStartNs = 1765000000123456789;
/// When the contact is detected, ns after kStartNs.
inline constexpr std::int64_t kContactAfterNs = 1800000000;

struct Recording {
  std::map<std::string, std::uint64_t> messages_per_topic;
};

/// Writes the grasp to `path` (zstd chunks unless `compress` is false).
Recording WriteGraspRecording(const std::string& path, bool compress = true);

}  // namespace tentacle::exporter::testing
