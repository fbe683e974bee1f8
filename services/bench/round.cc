// One measured round of the publisher process (round.h): the pacing, the command and reply
// exchange with the subscriber process, and the publication schedule of the paths.
#include "round.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <thread>

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include "paths.h"
#include "pipe_lines.h"

namespace tentacle::bench {

namespace {

// Absolute schedule on the monotonic clock, so the time spent writing does not slow the rate.
class Pacer {
 public:
  explicit Pacer(std::chrono::nanoseconds period) : period_(period), next_(Clock::now()) {}

  void Wait() {
    next_ += period_;
    std::this_thread::sleep_until(next_);
    // After a stall (a preempted process) resume the cadence instead of bursting to catch up.
    const auto now = Clock::now();
    if (now > next_ + 10 * period_) {
      next_ = now;
      ++stalls_;
    }
  }
  int stalls() const { return stalls_; }

 private:
  std::chrono::nanoseconds period_;
  Clock::time_point next_;
  int stalls_ = 0;
};

// Reads the child's replies until event `want`; an "error" reply, EOF or the deadline throw.
json AwaitEvent(ChildProcess& child, const std::string& want, Clock::time_point deadline,
                const tentacle::app::App& app) {
  for (;;) {
    if (app.StopRequested()) throw BenchError("interrupted");
    const auto now = Clock::now();
    if (now >= deadline) throw BenchError("no '" + want + "' from the subscriber process in time");
    std::string line;
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - now);
    const auto status = child.out().Read(std::min(left, std::chrono::milliseconds(100)), &line);
    if (status == LineReader::Status::kEof) {
      throw BenchError("the subscriber process ended unexpectedly");
    }
    if (status == LineReader::Status::kTimeout) continue;
    json message = json::parse(line, nullptr, false);
    if (message.is_discarded() || !message.is_object()) {
      spdlog::debug("subscriber printed: {}", line);
      continue;
    }
    const std::string event = StringField(message, "event");
    if (event == "error") throw BenchError("subscriber: " + StringField(message, "message"));
    if (event == want) return message;
  }
}

void SendOrThrow(ChildProcess& child, const json& command) {
  if (child.Send(command)) return;
  if (child.Exited()) {
    throw BenchError("the subscriber process ended (" + child.StatusText() + ")");
  }
  throw BenchError("cannot reach the subscriber process");
}

struct PublisherStream {
  std::string path;
  std::unique_ptr<PublisherPath> publisher;
  std::uint32_t sent = 0;
  std::uint64_t refused = 0;
  double match_ms = 0.0;  // participant made -> its writer matched (DDS Security's handshake)
};

}  // namespace

json RunRound(const std::vector<std::string>& round, std::chrono::nanoseconds slice,
              const Config& config, ChildProcess& child, const tentacle::app::App& app) {
  SendOrThrow(child, {{"cmd", "start"}, {"paths", round}});
  std::vector<PublisherStream> streams;
  const auto made = Clock::now();
  for (const auto& path : round) streams.push_back({path, MakePublisher(path, config)});
  // Reliable volatile delivery starts once both sides know each other.
  const auto match_deadline = Clock::now() + kMatchTimeout;
  AwaitEvent(child, "matched", match_deadline, app);
  for (auto& stream : streams) {
    while (!stream.publisher->matched()) {
      if (Clock::now() >= match_deadline) {
        throw BenchError(stream.path + ": the writer did not match the reader");
      }
      if (app.WaitFor(std::chrono::milliseconds(5))) throw BenchError("interrupted");
    }
    // The start-up of a path (discovery, and with security the authentication handshake),
    // reported apart from its latency: it delays only the start.
    stream.match_ms =
        Round(std::chrono::duration<double, std::milli>(Clock::now() - made).count(), 10.0);
  }
  const std::uint32_t samples = config.samples();
  auto samples_in = [&config](std::chrono::nanoseconds span) {
    return std::max<long long>(
        1, std::llround(config.rate_hz * std::chrono::duration<double>(span).count()));
  };
  const long long slice_samples = streams.size() > 1 ? samples_in(slice) : samples;
  spdlog::info("{}: matched; {} samples each at {} Hz{}", fmt::join(round, " + "), samples,
               config.rate_hz,
               streams.size() > 1 ? fmt::format(", alternating every {} samples", slice_samples)
                                  : std::string());

  EmgFrame frame = MakeFrame(config);
  Pacer pacer(config.period());
  std::uint64_t ticks = 0;
  // Between samples: a stop request or a dead subscriber ends the round now, not at its end.
  auto tick = [&] {
    pacer.Wait();
    if (app.StopRequested()) throw BenchError("interrupted");
    if (++ticks % 100 == 0 && child.Exited()) {
      throw BenchError("the subscriber process ended (" + child.StatusText() + ")");
    }
  };
  auto warm_up = [&](PublisherStream& stream, long long count) {
    frame.board_sequence(0);
    for (long long i = 0; i < count; ++i) {
      stream.publisher->Write(frame);
      tick();
    }
  };
  for (auto& stream : streams) warm_up(stream, samples_in(kWarmUp));
  for (std::size_t turn = 0;; ++turn) {
    const bool left = std::any_of(streams.begin(), streams.end(),
                                  [samples](const PublisherStream& s) { return s.sent < samples; });
    if (!left) break;
    PublisherStream& stream = streams[turn % streams.size()];
    if (stream.sent >= samples) continue;
    if (streams.size() > 1) warm_up(stream, samples_in(kSliceWarmUp));
    const auto end = static_cast<std::uint32_t>(
        std::min<long long>(samples, static_cast<long long>(stream.sent) + slice_samples));
    while (stream.sent < end) {
      frame.board_sequence(++stream.sent);
      // A refused write is not retried: the subscriber will count that sample as lost.
      if (!stream.publisher->Write(frame)) ++stream.refused;
      tick();
    }
  }
  if (pacer.stalls() > 0) spdlog::warn("the publisher stalled {} times", pacer.stalls());

  json sent = json::object();
  for (const auto& stream : streams) sent[stream.path] = stream.sent;
  SendOrThrow(child, {{"cmd", "end"}, {"sent", sent}});
  json reply = AwaitEvent(child, "result", Clock::now() + kDrainTimeout + kReplyTimeout, app);
  json results = json::object();
  for (const auto& stream : streams) {
    json result = reply.at("results").at(stream.path);
    result["sent"] = stream.sent;
    result["match_ms"] = stream.match_ms;
    if (stream.refused > 0) {
      spdlog::warn("{}: DDS refused {} writes", stream.path, stream.refused);
      result["write_refused"] = stream.refused;
    }
    results[stream.path] = std::move(result);
  }
  return results;
}

}  // namespace tentacle::bench
