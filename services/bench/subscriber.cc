// The subscriber process (--role subscriber): sets up the readers of each round the parent
// starts, collects every sample, and replies with the figures when the parent ends the round.
#include <unistd.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "bench.h"
#include "collector.h"
#include "paths.h"
#include "pipe_lines.h"

namespace tentacle::bench {

namespace {

struct SubscriberStream {
  std::string path;
  std::unique_ptr<Collector> collector;
  std::unique_ptr<SubscriberPath> subscriber;  // after collector: destroyed first
};

}  // namespace

// The child: a small state machine driven by the parent's commands on stdin ("start" a round of
// one or more paths, "end" it after N samples of each, "quit"), replying with events on the
// pipe ("matched", "result", "error"). EOF on stdin means the parent is gone.
int RunSubscriber(const Config& config, const tentacle::app::App& app) {
  // The pipe carries our JSON lines only; anything else printing to stdout (Fast DDS's default
  // log consumer, when no Node has routed it to spdlog yet) goes to stderr with the logs.
  const int reply_fd = ::dup(STDOUT_FILENO);
  ::dup2(STDERR_FILENO, STDOUT_FILENO);
  auto reply = [reply_fd](const json& message) { WriteLine(reply_fd, message); };

  LineReader commands(STDIN_FILENO);
  std::vector<SubscriberStream> streams;
  bool announced = false;
  auto all_matched = [&streams] {
    return std::all_of(streams.begin(), streams.end(),
                       [](const SubscriberStream& s) { return s.subscriber->matched(); });
  };
  try {
    while (!app.StopRequested()) {
      if (!streams.empty() && !announced && all_matched()) {
        reply({{"event", "matched"}});
        announced = true;
      }
      std::string line;
      const auto status =
          commands.Read(std::chrono::milliseconds(!streams.empty() && !announced ? 5 : 100), &line);
      if (status == LineReader::Status::kEof) {
        spdlog::error("the publisher process went away");
        return kError;
      }
      if (status == LineReader::Status::kTimeout) continue;
      const json command = json::parse(line, nullptr, false);
      if (command.is_discarded() || !command.is_object()) {
        spdlog::warn("ignoring malformed command '{}'", line);
        continue;
      }
      const std::string what = StringField(command, "cmd");
      if (what == "start") {
        streams.clear();
        announced = false;
        for (const auto& path : command.at("paths")) {
          SubscriberStream stream;
          stream.path = path.get<std::string>();
          stream.collector = std::make_unique<Collector>(config.samples());
          stream.subscriber = MakeSubscriber(stream.path, config, stream.collector.get());
          streams.push_back(std::move(stream));
          spdlog::debug("{}: reader created", streams.back().path);
        }
      } else if (what == "end") {
        if (streams.empty()) throw BenchError("'end' without a running round");
        const json& sent = command.at("sent");
        auto complete = [&] {
          return std::all_of(streams.begin(), streams.end(), [&](const SubscriberStream& s) {
            return s.collector->last() >= sent.at(s.path).get<std::uint64_t>();
          });
        };
        const auto drain_end = Clock::now() + kDrainTimeout;
        while (!complete() && Clock::now() < drain_end &&
               !app.WaitFor(std::chrono::milliseconds(2))) {
        }
        json results = json::object();
        for (const auto& stream : streams) {
          results[stream.path] =
              stream.collector->Result(sent.at(stream.path).get<std::uint64_t>());
          results[stream.path].update(stream.subscriber->Extra());
        }
        // Torn down before replying, so the next round starts on a quiet host.
        streams.clear();
        reply({{"event", "result"}, {"results", results}});
      } else if (what == "quit") {
        return kOk;
      } else {
        spdlog::warn("ignoring unknown command '{}'", what);
      }
    }
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    reply({{"event", "error"}, {"message", error.what()}});
    return kError;
  }
  return kError;  // stopped by a signal
}

}  // namespace tentacle::bench
