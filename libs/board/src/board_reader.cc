// Serial port + frame decoder + silence watchdog.
#include "tentacle/board/board_reader.h"

#include <algorithm>

namespace tentacle::board {

namespace {

std::string Counts(const DecoderStats& stats) {
  return std::to_string(stats.frames) + " frames, " + std::to_string(stats.bytes_discarded) +
         " bytes discarded, " + std::to_string(stats.rejected_frames()) + " frames rejected, " +
         std::to_string(stats.frames_lost) + " lost";
}

}  // namespace

BoardReader::BoardReader(const std::string& path, BoardReaderOptions options) : options_(options) {
  try {
    port_ = serial::SerialPort(path, options.baud);
  } catch (const serial::SerialError& error) {
    throw BoardError(BoardError::Kind::kOpenFailed,
                     std::string("acquisition board: ") + error.what());
  }
  last_frame_time_ = std::chrono::steady_clock::now();
}

bool BoardReader::FeedPending() {
  if (pending_size_ > 0) {
    const std::size_t taken = decoder_.Feed(pending_.data() + pending_offset_, pending_size_);
    pending_offset_ += taken;
    pending_size_ -= taken;
  }
  return pending_size_ == 0;
}

void BoardReader::ThrowDisappeared() {
  throw BoardError(BoardError::Kind::kDisappeared,
                   "acquisition board on " + port_.path() + " disappeared (" + gone_cause_ + "; " +
                       Counts(decoder_.stats()) +
                       (partial_dropped_ ? "; the partial frame at the end was dropped" : "") +
                       ")");
}

bool BoardReader::Read(Frame& frame, std::chrono::microseconds timeout) {
  using std::chrono::steady_clock;
  const auto deadline = steady_clock::now() + timeout;
  bool polled = false;  // look at the port at least once per call, even when already late
  if (gone_) {
    // Hand out what was complete behind the partial frame, then keep saying the board is gone.
    if (decoder_.Flush(frame)) return true;
    ThrowDisappeared();
  }
  while (true) {
    const bool all_fed = FeedPending();
    if (decoder_.Next(frame)) {
      last_frame_time_ = steady_clock::now();
      return true;
    }
    if (!all_fed) continue;  // Next() made room

    const auto now = steady_clock::now();
    const auto silent_for = now - last_frame_time_;
    const auto limit = decoder_.stats().frames == 0 && !reported_silence_
                           ? options_.startup_timeout
                           : options_.silence_timeout;
    if (polled && silent_for > limit) {
      const std::size_t partial = decoder_.buffered();
      // A frame still incomplete after this long is not coming; any frame behind it is.
      if (decoder_.Flush(frame)) {
        last_frame_time_ = now;
        return true;
      }
      const auto silent_ms =
          std::chrono::duration_cast<std::chrono::milliseconds>(silent_for).count();
      std::string detail = Counts(decoder_.stats());
      if (decoder_.last_issue() != DecodeIssue::kNone) {
        detail += std::string("; last issue: ") + DecodeIssueName(decoder_.last_issue());
      }
      if (partial > 0) detail += "; " + std::to_string(partial) + " bytes of a partial frame";
      last_frame_time_ = now;  // one report per silence period, not one per call
      reported_silence_ = true;
      throw BoardError(BoardError::Kind::kSilent,
                       "acquisition board on " + port_.path() + " is silent: no valid frame for " +
                           std::to_string(silent_ms) + " ms (" + detail + ")");
    }
    if (polled && now >= deadline) return false;

    // Wake at the caller's deadline or just after the silence limit, whichever comes first.
    const auto silence_deadline = last_frame_time_ + limit + std::chrono::milliseconds(1);
    const auto wake = std::min(deadline, silence_deadline);
    const auto wait = std::max(std::chrono::microseconds(0),
                               std::chrono::duration_cast<std::chrono::microseconds>(wake - now));
    std::size_t received = 0;
    try {
      received = port_.Read(pending_.data(), pending_.size(), wait);
    } catch (const serial::SerialError& error) {
      gone_ = true;
      gone_cause_ = error.what();
      partial_dropped_ = decoder_.buffered() > 0;
      if (decoder_.Flush(frame)) return true;
      ThrowDisappeared();
    }
    polled = true;
    pending_offset_ = 0;
    pending_size_ = received;
  }
}

}  // namespace tentacle::board
