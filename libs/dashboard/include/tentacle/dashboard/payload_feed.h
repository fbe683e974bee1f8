// A sample's CDR payload (as a DDS reader receives it, or as the recorder wrote it to MCAP) into
// the dashboard: decoded by the topic's generated type and handed to the model, or, for the
// health topic, to the health board. The live view and the recording player share it, so a
// recording shows exactly what the rig showed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "tentacle/dashboard/model.h"
#include "tentacle/monitor/health_board.h"

namespace tentacle::dashboard {

/// The topics the dashboard draws (the health topic among them).
const std::vector<std::string_view>& DrawnTopics();

enum class FeedResult {
  kFed,
  kNotDrawn,    ///< a topic the dashboard does not draw
  kUndecodable  ///< not a sample of the topic's type: ignored
};

/// Feeds one payload of `topic`. A health report goes to `board` (if given) at `now_ns` (the
/// board's clock: monotonic live, the recording's time in playback) from writer `publication_id`.
FeedResult FeedPayload(DashboardModel& model, monitor::HealthBoard* board, std::string_view topic,
                       const std::uint8_t* data, std::size_t size, std::int64_t now_ns,
                       std::uint64_t publication_id);

}  // namespace tentacle::dashboard
