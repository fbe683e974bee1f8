// What both paths share: the sample, its QoS, and the choice of path.
#include "paths.h"

#include <algorithm>
#include <cmath>

namespace tentacle::bench {

transport::TopicQos BenchQos(const std::string& topic) {
  transport::TopicQos qos = transport::QosFor(transport::topic::kEmgRaw);
  qos.topic = topic;
  return qos;
}

EmgFrame MakeFrame(const Config& config) {
  EmgFrame frame;
  frame.sample_rate_hz(static_cast<std::uint16_t>(std::min(65535.0, std::round(config.rate_hz))));
  frame.channel_count(8);
  frame.samples_per_channel(1);
  frame.adc_bits(12);
  for (std::size_t c = 0; c < 8; ++c) frame.samples_raw()[c] = static_cast<std::uint16_t>(2048 + c);
  return frame;
}

namespace {

// "library" or "bare", and whether `path` is its secured variant.
std::string BaseOf(const std::string& path, const Config& config, Config* path_config) {
  *path_config = config;
  path_config->secured = false;
  std::string base = path;
  if (base.size() > kSecuredSuffix.size() &&
      base.compare(base.size() - kSecuredSuffix.size(), kSecuredSuffix.size(), kSecuredSuffix) ==
          0) {
    base.resize(base.size() - kSecuredSuffix.size());
    if (config.security_dir.empty()) throw BenchError(path + ": no --security folder");
    path_config->secured = true;
  }
  if (base != kLibraryPath && base != kBarePath) throw BenchError("unknown path '" + path + "'");
  return base;
}

}  // namespace

std::string TopicOf(const std::string& base, const Config& config) {
  return (base == kLibraryPath ? kLibraryTopic : kBareTopic) + (config.secured ? "_secured" : "");
}

std::unique_ptr<SubscriberPath> MakeSubscriber(const std::string& path, const Config& config,
                                               Collector* collector) {
  Config c;
  if (BaseOf(path, config, &c) == kLibraryPath) return MakeLibrarySubscriber(c, collector);
  return MakeBareSubscriber(c, collector);
}

std::unique_ptr<PublisherPath> MakePublisher(const std::string& path, const Config& config) {
  Config c;
  if (BaseOf(path, config, &c) == kLibraryPath) return MakeLibraryPublisher(c);
  return MakeBarePublisher(c);
}

}  // namespace tentacle::bench
