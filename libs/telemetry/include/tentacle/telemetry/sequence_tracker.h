// Counts samples lost from per-writer sequence numbers.
//
// A reader can hear several writers on one topic (a replaced service, two motors); each writer
// numbers its samples 1, 2, 3, ... A jump forward is a loss of (jump - 1) samples; a repeat or a
// step back (a restarted writer that reuses its id) restarts the count without counting a loss.
#pragma once

#include <array>
#include <cstdint>

namespace tentacle::telemetry {

class SequenceTracker {
 public:
  static constexpr int kMaxSources = 16;

  /// Records sequence number `seq` from the writer identified by `source`. Returns the samples
  /// lost just before this one (0 normally). With more than kMaxSources writers, the least
  /// recently heard is forgotten.
  std::uint64_t Observe(std::uint64_t source, std::uint64_t seq) noexcept;

  std::uint64_t lost_total() const { return lost_total_; }
  std::uint64_t received_total() const { return received_total_; }
  /// Samples that arrived with a sequence number not above the last one (duplicates, restarts).
  std::uint64_t out_of_order_total() const { return out_of_order_total_; }

  /// Forgets a writer (it unmatched); its next sample starts a new count.
  void Forget(std::uint64_t source) noexcept;

 private:
  struct Entry {
    std::uint64_t source = 0;
    std::uint64_t last_seq = 0;
    std::uint64_t last_use = 0;
    bool used = false;
  };
  std::array<Entry, kMaxSources> entries_{};
  std::uint64_t tick_ = 0;
  std::uint64_t lost_total_ = 0;
  std::uint64_t received_total_ = 0;
  std::uint64_t out_of_order_total_ = 0;
};

}  // namespace tentacle::telemetry
