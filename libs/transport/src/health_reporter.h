// The health reporter of a Node: one thread that asserts the health writer's liveliness at the
// topic's assert rate and publishes the figures of every endpoint once per period. Private to
// the library.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>

#include "healthPubSubTypes.h"
#include "tentacle/transport/node.h"

namespace tentacle::transport::detail {

class HealthReporter {
 public:
  /// Creates the health writer on `node` and starts the thread.
  HealthReporter(Node& node, std::chrono::milliseconds period);
  /// Stops and joins the thread, then destroys the writer (which unregisters the instance).
  ~HealthReporter();
  HealthReporter(const HealthReporter&) = delete;
  HealthReporter& operator=(const HealthReporter&) = delete;

 private:
  void Run();
  void Publish(std::int64_t mono_ns);

  Node& node_;
  const std::chrono::milliseconds period_;
  const std::int64_t start_mono_ns_;
  std::unique_ptr<Writer<msg::Health>> writer_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;   // under mutex_
  std::thread thread_;  // last: starts once the members it uses exist
};

}  // namespace tentacle::transport::detail
