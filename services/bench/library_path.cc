// The library path: the transport library's Node, Writer and Reader, with every figure measured
// and the health reporter running, as a service uses them.
#include <atomic>
#include <memory>

#include "paths.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/node.h"

namespace tentacle::bench {

namespace {

transport::EndpointOptions LibraryEndpoint(const Config& config) {
  transport::EndpointOptions options;
  options.use_table = false;
  options.qos = BenchQos(TopicOf(kLibraryPath, config));
  return options;
}

transport::NodeOptions LibraryNode(const Config& config) {
  transport::NodeOptions options;
  options.name = config.name;
  options.domain_id = config.domain;
  options.transport = std::string(transport::TransportName(config.transport));
  options.profiles_file = config.profiles_file;
  if (config.secured) {
    options.security_dir = config.security_dir;
    options.security_identity = kBenchIdentity;
  }
  return options;
}

// The receive time is taken where the application gets the sample: in the user callback for
// the library (after its own bookkeeping), right after take for the bare program.
class LibrarySubscriber final : public SubscriberPath {
 public:
  LibrarySubscriber(const Config& config, Collector* collector)
      : collector_(collector),
        node_(LibraryNode(config)),
        reader_(node_.CreateReader<EmgFrame>(
            TopicOf(kLibraryPath, config),
            [this](const EmgFrame& frame, const transport::ReceiveInfo& info) {
              const std::int64_t now = transport::RealtimeNs();
              collector_->Add(frame.board_sequence(), frame.header().source_time_ns(), now);
              if (frame.board_sequence() != 0) reported_lost_ += info.lost_before;
            },
            LibraryEndpoint(config))) {}

  bool matched() const override { return reader_->matched() > 0; }
  // The library's own loss count, to cross-check it against ours.
  json Extra() const override { return {{"reported_lost", reported_lost_.load()}}; }

 private:
  Collector* collector_;
  std::atomic<std::uint64_t> reported_lost_{0};
  transport::Node node_;
  std::unique_ptr<transport::Reader<EmgFrame>> reader_;  // after node_: destroyed first
};

class LibraryPublisher final : public PublisherPath {
 public:
  explicit LibraryPublisher(const Config& config)
      : node_(LibraryNode(config)),
        writer_(
            node_.CreateWriter<EmgFrame>(TopicOf(kLibraryPath, config), LibraryEndpoint(config))) {}

  bool matched() const override { return writer_->matched() > 0; }
  bool Write(EmgFrame& frame) override { return writer_->Write(frame); }

 private:
  transport::Node node_;
  std::unique_ptr<transport::Writer<EmgFrame>> writer_;  // after node_: destroyed first
};

}  // namespace

std::unique_ptr<SubscriberPath> MakeLibrarySubscriber(const Config& config, Collector* collector) {
  return std::make_unique<LibrarySubscriber>(config, collector);
}

std::unique_ptr<PublisherPath> MakeLibraryPublisher(const Config& config) {
  return std::make_unique<LibraryPublisher>(config);
}

}  // namespace tentacle::bench
