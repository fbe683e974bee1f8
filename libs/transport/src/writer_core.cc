// The measuring writer core: fills the header, tracks keyed instances so they can be
// unregistered, and counts rate and deadline misses (from gaps) for the health reporter.
//
// Fast DDS 2.9.1: an offered-deadline miss calls the writer's own listener even if the mask says
// otherwise, so every writer gets a listener; requested-deadline misses keep firing at readers
// after the writer is gone, so writers of keyed topics unregister their instances.
#include <algorithm>
#include <atomic>
#include <utility>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>

#include "endpoint_monitor.h"
#include "header.h"
#include "node_impl.h"
#include "tentacle/telemetry/rate_meter.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/qos_convert.h"

namespace tentacle::transport::detail {
namespace {

namespace dds = eprosima::fastdds::dds;

class DdsWriterCore final : public WriterCore, public dds::DataWriterListener {
 public:
  DdsWriterCore(std::shared_ptr<Node::Impl> impl, std::string source_id, std::string topic_name,
                const std::string& type_name, const std::function<void*()>& make_type_support,
                TypeOps ops, const EndpointOptions& options)
      : impl_(std::move(impl)), source_id_(std::move(source_id)), ops_(std::move(ops)) {
    dds::Topic* topic = impl_->TopicFor(topic_name, type_name, make_type_support);
    qos_ = EndpointQos(topic_name, options);
    dds::DataWriterQos wqos = ToWriterQos(qos_);
    if (impl_->publisher->get_datawriter_qos_from_profile(topic_name, wqos) ==
        ReturnCode_t::RETCODE_OK) {
      qos_ = FromWriterQos(topic_name, wqos, qos_);  // an XML profile named after the topic
    }
    if (!impl_->data_sharing || !options.data_sharing) wqos.data_sharing().off();
    type_ = impl_->Type(type_name);
    keyed_ = type_->m_isGetKeyDefined;
    deadlines_.set_period_ns(static_cast<std::int64_t>(qos_.deadline_ms * 1e6));
    // Every writer gets its own listener with every status: 2.9.1 calls the writer's listener on
    // an offered deadline miss regardless of the mask.
    writer_ = impl_->publisher->create_datawriter(topic, wqos, this, dds::StatusMask::all());
    if (writer_ == nullptr) throw TransportError("cannot create writer on '" + topic_name + "'");
    rate_.Start(MonotonicNs());
    if (options.report_health) impl_->Register<WriterCore>(this, &Node::Impl::writers);
  }

  ~DdsWriterCore() override {
    impl_->Unregister<WriterCore>(this, &Node::Impl::writers);
    if (writer_ != nullptr) {
      writer_->set_listener(nullptr);
      for (auto& [handle, sample] : instances_) {
        writer_->unregister_instance(sample, handle);
        ops_.destroy(sample);
      }
      impl_->publisher->delete_datawriter(writer_);
    }
  }

  bool Write(void* sample, std::int64_t origin_time_ns) override {
    msg::Header& header = ops_.header(sample);
    const std::int64_t now_real = RealtimeNs();
    const std::int64_t now_mono = MonotonicNs();
    if (header.source_id() != source_id_) header.source_id(source_id_);
    InstanceHandle_t handle;
    std::lock_guard<std::mutex> lock(mutex_);
    header.sequence_number(++sequence_);
    header.source_time_ns(now_real);
    header.origin_time_ns(origin_time_ns != 0 ? origin_time_ns : now_real);
    if (keyed_) {
      type_.get_key(sample, &handle);
      TrackInstance(handle, sample);
    }
    deadlines_.OnSample(handle, now_mono);
    rate_.Count();
    return writer_->write(sample);
  }

  void AssertLiveliness() override { writer_->assert_liveliness(); }

  std::uint32_t matched() const override { return matched_.load(); }
  bool WaitForMatched(std::uint32_t count, std::chrono::milliseconds timeout) override {
    return WaitUntil([&] { return matched_.load() >= count; }, timeout);
  }
  const TopicQos& qos() const override { return qos_; }

  EndpointSnapshot Snapshot(std::int64_t mono_ns) override {
    std::lock_guard<std::mutex> lock(mutex_);
    EndpointSnapshot snap;
    snap.topic = qos_.topic;
    snap.role = EndpointRole::kWriter;
    snap.deadline_ms = qos_.deadline_ms;
    snap.rate_hz = rate_.Sample(mono_ns);
    snap.samples_total = rate_.total();
    snap.deadline_missed_total = deadlines_.Total(mono_ns);
    snap.deadline_missed_last_s =
        static_cast<std::uint32_t>(snap.deadline_missed_total - last_reported_missed_);
    last_reported_missed_ = snap.deadline_missed_total;
    snap.dds_deadline_missed_total = dds_missed_.load();
    snap.matched = matched_.load();
    snap.liveliness_lost_total = liveliness_lost_.load();
    return snap;
  }

  // DataWriterListener (DDS threads).
  void on_publication_matched(dds::DataWriter*,
                              const dds::PublicationMatchedStatus& status) override {
    matched_.store(static_cast<std::uint32_t>(std::max(0, status.current_count)));
  }
  void on_offered_deadline_missed(dds::DataWriter*,
                                  const dds::OfferedDeadlineMissedStatus& status) override {
    dds_missed_.store(static_cast<std::uint64_t>(status.total_count));
  }
  void on_liveliness_lost(dds::DataWriter*, const dds::LivelinessLostStatus& status) override {
    liveliness_lost_.store(static_cast<std::uint32_t>(status.total_count));
  }

 private:
  void TrackInstance(const InstanceHandle_t& handle, const void* sample) {
    for (const auto& entry : instances_) {
      if (entry.first == handle) return;
    }
    void* copy = ops_.create();
    ops_.copy(copy, sample);
    instances_.emplace_back(handle, copy);  // once per new key, not per sample
  }

  std::shared_ptr<Node::Impl> impl_;
  std::string source_id_;
  TypeOps ops_;
  TopicQos qos_;
  bool keyed_ = false;
  dds::TypeSupport type_;
  dds::DataWriter* writer_ = nullptr;

  std::mutex mutex_;
  std::uint64_t sequence_ = 0;
  InstanceDeadlines deadlines_;
  telemetry::RateMeter rate_;
  std::uint64_t last_reported_missed_ = 0;
  std::vector<std::pair<InstanceHandle_t, void*>> instances_;

  std::atomic<std::uint32_t> matched_{0};
  std::atomic<std::uint64_t> dds_missed_{0};
  std::atomic<std::uint32_t> liveliness_lost_{0};
};

}  // namespace

std::unique_ptr<WriterCore> MakeDdsWriterCore(std::shared_ptr<Node::Impl> impl,
                                              std::string source_id, std::string topic_name,
                                              const std::string& type_name,
                                              const std::function<void*()>& make_type_support,
                                              TypeOps ops, const EndpointOptions& options) {
  return std::make_unique<DdsWriterCore>(std::move(impl), std::move(source_id),
                                         std::move(topic_name), type_name, make_type_support,
                                         std::move(ops), options);
}

}  // namespace tentacle::transport::detail
