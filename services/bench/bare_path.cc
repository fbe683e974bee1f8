// The bare path: what a user would write on the bare Fast DDS DDS-layer API without the
// library, with the same QoS (transport::ToWriterQos/ToReaderQos of the same table entry) and
// the same participant transports (transport::ApplyTransport); the header is filled by hand.
#include <atomic>
#include <memory>
#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "emgPubSubTypes.h"
#include "paths.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/participant.h"
#include "tentacle/transport/qos_convert.h"

namespace tentacle::bench {

namespace {

namespace dds = eprosima::fastdds::dds;

// A bare participant with the EmgFrame type and one topic; owns everything created in it.
class BareParticipant {
 public:
  BareParticipant(const Config& config, const std::string& topic_name) {
    auto* factory = dds::DomainParticipantFactory::get_instance();
    factory->load_profiles();
    dds::DomainParticipantQos qos = factory->get_default_participant_qos();
    // The library's own transports of --transport (those of a Node without an XML participant
    // profile), so both paths always run on identical transports.
    transport::ApplyTransport(qos, config.transport);
    qos.name(config.name);
    // The secured variant: the same builtin plugins and files a secured Node uses.
    if (config.secured) transport::ApplySecurity(qos, {config.security_dir, kBenchIdentity});
    participant_ = factory->create_participant(static_cast<dds::DomainId_t>(config.domain), qos);
    if (participant_ == nullptr) {
      throw BenchError("bare: cannot create a participant on domain " +
                       std::to_string(config.domain));
    }
    try {
      dds::TypeSupport type(new tentacle::msg::EmgFramePubSubType());
      if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
        throw BenchError("bare: cannot register the EmgFrame type");
      }
      topic_ = participant_->create_topic(topic_name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
      if (topic_ == nullptr) throw BenchError("bare: cannot create topic " + topic_name);
    } catch (...) {
      Destroy();
      throw;
    }
  }
  ~BareParticipant() { Destroy(); }
  BareParticipant(const BareParticipant&) = delete;
  BareParticipant& operator=(const BareParticipant&) = delete;

  dds::DomainParticipant* participant() const { return participant_; }
  dds::Topic* topic() const { return topic_; }

 private:
  void Destroy() {
    if (participant_ == nullptr) return;
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    participant_ = nullptr;
  }

  dds::DomainParticipant* participant_ = nullptr;
  dds::Topic* topic_ = nullptr;
};

class BareSubscriber final : public SubscriberPath, private dds::DataReaderListener {
 public:
  BareSubscriber(const Config& config, Collector* collector)
      : collector_(collector), bare_(config, TopicOf(kBarePath, config)) {
    subscriber_ = bare_.participant()->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    if (subscriber_ == nullptr) throw BenchError("bare: cannot create a subscriber");
    // Same listener mask as the library's readers, so both take samples on the same thread.
    reader_ = subscriber_->create_datareader(
        bare_.topic(), transport::ToReaderQos(BenchQos(TopicOf(kBarePath, config))), this,
        dds::StatusMask::all());
    if (reader_ == nullptr)
      throw BenchError("bare: cannot create a reader on " + TopicOf(kBarePath, config));
  }
  ~BareSubscriber() override {
    // Before the listener (this object) goes away; the participant deletes the rest.
    reader_->set_listener(nullptr);
    subscriber_->delete_datareader(reader_);
  }

  bool matched() const override { return matched_.load() > 0; }

 private:
  void on_data_available(dds::DataReader* reader) override {
    dds::SampleInfo info;
    while (reader->take_next_sample(&frame_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const std::int64_t now = transport::RealtimeNs();
      collector_->Add(frame_.board_sequence(), frame_.header().source_time_ns(), now);
    }
  }
  void on_subscription_matched(dds::DataReader*,
                               const dds::SubscriptionMatchedStatus& status) override {
    matched_.store(status.current_count);
  }

  Collector* collector_;
  std::atomic<int> matched_{0};
  EmgFrame frame_;  // only touched on the listener thread
  BareParticipant bare_;
  dds::Subscriber* subscriber_ = nullptr;
  dds::DataReader* reader_ = nullptr;
};

// What a user would write without the library: the header is filled by hand.
class BarePublisher final : public PublisherPath, private dds::DataWriterListener {
 public:
  explicit BarePublisher(const Config& config)
      : source_id_(config.name), bare_(config, TopicOf(kBarePath, config)) {
    publisher_ = bare_.participant()->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    if (publisher_ == nullptr) throw BenchError("bare: cannot create a publisher");
    // A listener is mandatory: 2.9.1 calls the writer's own listener on an offered-deadline miss
    // whatever the mask says, and the raw-EMG QoS has a 2 ms deadline.
    writer_ = publisher_->create_datawriter(
        bare_.topic(), transport::ToWriterQos(BenchQos(TopicOf(kBarePath, config))), this,
        dds::StatusMask::all());
    if (writer_ == nullptr)
      throw BenchError("bare: cannot create a writer on " + TopicOf(kBarePath, config));
  }
  ~BarePublisher() override {
    writer_->set_listener(nullptr);
    publisher_->delete_datawriter(writer_);
  }

  bool matched() const override { return matched_.load() > 0; }
  bool Write(EmgFrame& frame) override {
    auto& header = frame.header();
    if (header.source_id() != source_id_) header.source_id(source_id_);
    header.sequence_number(++sequence_);
    const std::int64_t now = transport::RealtimeNs();
    header.source_time_ns(now);
    header.origin_time_ns(now);
    return writer_->write(&frame);
  }

 private:
  void on_publication_matched(dds::DataWriter*,
                              const dds::PublicationMatchedStatus& status) override {
    matched_.store(status.current_count);
  }

  std::string source_id_;
  std::uint64_t sequence_ = 0;
  std::atomic<int> matched_{0};
  BareParticipant bare_;
  dds::Publisher* publisher_ = nullptr;
  dds::DataWriter* writer_ = nullptr;
};

}  // namespace

std::unique_ptr<SubscriberPath> MakeBareSubscriber(const Config& config, Collector* collector) {
  return std::make_unique<BareSubscriber>(config, collector);
}

std::unique_ptr<PublisherPath> MakeBarePublisher(const Config& config) {
  return std::make_unique<BarePublisher>(config);
}

}  // namespace tentacle::bench
