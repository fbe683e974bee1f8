// Per-writer sequence-gap counting.
#include "tentacle/telemetry/sequence_tracker.h"

namespace tentacle::telemetry {

std::uint64_t SequenceTracker::Observe(std::uint64_t source, std::uint64_t seq) noexcept {
  ++tick_;
  ++received_total_;
  Entry* slot = nullptr;
  Entry* oldest = &entries_[0];
  for (auto& entry : entries_) {
    if (entry.used && entry.source == source) {
      slot = &entry;
      break;
    }
    if (!entry.used || (oldest->used && entry.last_use < oldest->last_use)) oldest = &entry;
  }
  if (slot == nullptr) {
    // First sample heard from this writer: nothing to compare with, so nothing counted lost.
    *oldest = Entry{source, seq, tick_, true};
    return 0;
  }
  slot->last_use = tick_;
  std::uint64_t lost = 0;
  if (seq > slot->last_seq) {
    lost = seq - slot->last_seq - 1;
  } else {
    ++out_of_order_total_;
  }
  slot->last_seq = seq;
  lost_total_ += lost;
  return lost;
}

void SequenceTracker::Forget(std::uint64_t source) noexcept {
  for (auto& entry : entries_) {
    if (entry.used && entry.source == source) entry.used = false;
  }
}

}  // namespace tentacle::telemetry
