// The two measured paths, behind one interface per side: the transport library (Node, Writer,
// Reader) and a hand-written program on the bare Fast DDS DDS-layer API with the same QoS and
// the same participant transports.
#pragma once

#include <memory>
#include <string>

#include "bench.h"
#include "collector.h"
#include "emg.h"

namespace tentacle::bench {

using msg::EmgFrame;

class SubscriberPath {
 public:
  virtual ~SubscriberPath() = default;
  virtual bool matched() const = 0;
  /// Figures of this path besides the collector's.
  virtual json Extra() const { return json::object(); }
};

class PublisherPath {
 public:
  virtual ~PublisherPath() = default;
  virtual bool matched() const = 0;
  virtual bool Write(EmgFrame& frame) = 0;
};

/// The topic of path `base` (kLibraryPath or kBarePath) under `config` (secured or not).
std::string TopicOf(const std::string& base, const Config& config);
/// The sample both paths publish.
EmgFrame MakeFrame(const Config& config);

/// The subscriber or the publisher of `path` (kLibraryPath or kBarePath).
std::unique_ptr<SubscriberPath> MakeSubscriber(const std::string& path, const Config& config,
                                               Collector* collector);
std::unique_ptr<PublisherPath> MakePublisher(const std::string& path, const Config& config);

// Each path's own file (library_path.cc, bare_path.cc).
std::unique_ptr<SubscriberPath> MakeLibrarySubscriber(const Config& config, Collector* collector);
std::unique_ptr<PublisherPath> MakeLibraryPublisher(const Config& config);
std::unique_ptr<SubscriberPath> MakeBareSubscriber(const Config& config, Collector* collector);
std::unique_ptr<PublisherPath> MakeBarePublisher(const Config& config);

}  // namespace tentacle::bench
