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

std::unique_ptr<SubscriberPath> MakeSubscriber(const std::string& path, const Config& config,
                                               Collector* collector) {
  if (path == kLibraryPath) return MakeLibrarySubscriber(config, collector);
  if (path == kBarePath) return MakeBareSubscriber(config, collector);
  throw BenchError("unknown path '" + path + "'");
}

std::unique_ptr<PublisherPath> MakePublisher(const std::string& path, const Config& config) {
  if (path == kLibraryPath) return MakeLibraryPublisher(config);
  return MakeBarePublisher(config);
}

}  // namespace tentacle::bench
