// The measuring reader core: takes every sample on the DDS thread, measures hop and chain
// latency, lost samples per writer, rate and deadline misses (from gaps), and hands the sample
// to the service's callback.
//
// Fast DDS 2.9.1 keeps firing requested-deadline misses after the writer is gone: misses are
// counted only while a matched writer is alive.
#include <algorithm>
#include <atomic>
#include <utility>

#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "endpoint_monitor.h"
#include "header.h"
#include "node_impl.h"
#include "tentacle/telemetry/latency_window.h"
#include "tentacle/telemetry/rate_meter.h"
#include "tentacle/telemetry/sequence_tracker.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/qos_convert.h"

namespace tentacle::transport::detail {
namespace {

namespace dds = eprosima::fastdds::dds;

class DdsReaderCore final : public ReaderCore, public dds::DataReaderListener {
 public:
  DdsReaderCore(std::shared_ptr<Node::Impl> impl, std::string topic_name,
                const std::string& type_name, const std::function<void*()>& make_type_support,
                TypeOps ops, std::function<void(const void*, const ReceiveInfo&)> on_data,
                const EndpointOptions& options)
      : impl_(std::move(impl)), ops_(std::move(ops)), on_data_(std::move(on_data)) {
    dds::Topic* topic = impl_->TopicFor(topic_name, type_name, make_type_support);
    qos_ = EndpointQos(topic_name, options);
    dds::DataReaderQos rqos = ToReaderQos(qos_);
    if (impl_->subscriber->get_datareader_qos_from_profile(topic_name, rqos) ==
        ReturnCode_t::RETCODE_OK) {
      qos_ = FromReaderQos(topic_name, rqos, qos_);
    }
    if (!impl_->data_sharing || !options.data_sharing) rqos.data_sharing().off();
    deadlines_.set_period_ns(static_cast<std::int64_t>(qos_.deadline_ms * 1e6));
    sample_ = ops_.create();
    rate_.Start(MonotonicNs());
    if (options.report_health) impl_->Register<ReaderCore>(this, &Node::Impl::readers);
    reader_ = impl_->subscriber->create_datareader(topic, rqos, this, dds::StatusMask::all());
    if (reader_ == nullptr) {
      impl_->Unregister<ReaderCore>(this, &Node::Impl::readers);
      ops_.destroy(sample_);
      throw TransportError("cannot create reader on '" + topic_name + "'");
    }
  }

  ~DdsReaderCore() override {
    impl_->Unregister<ReaderCore>(this, &Node::Impl::readers);
    if (reader_ != nullptr) {
      reader_->set_listener(nullptr);
      impl_->subscriber->delete_datareader(reader_);
    }
    ops_.destroy(sample_);
  }

  std::uint32_t matched() const override { return matched_.load(); }
  std::uint32_t alive_writers() const override { return alive_.load(); }
  bool WaitForMatched(std::uint32_t count, std::chrono::milliseconds timeout) override {
    return WaitUntil([&] { return matched_.load() >= count; }, timeout);
  }
  const TopicQos& qos() const override { return qos_; }
  void SetLivelinessCallback(std::function<void(std::uint64_t, bool)> callback) override {
    std::lock_guard<std::mutex> lock(mutex_);
    on_liveliness_ = std::move(callback);
  }

  EndpointSnapshot Snapshot(std::int64_t mono_ns) override {
    // Only the copy of the window happens under the data mutex; the percentiles are computed
    // after, so a sample arriving during a report waits microseconds, not a sort.
    std::unique_lock<std::mutex> lock(mutex_);
    EndpointSnapshot snap;
    snap.topic = qos_.topic;
    snap.role = EndpointRole::kReader;
    snap.deadline_ms = qos_.deadline_ms;
    snap.rate_hz = rate_.Sample(mono_ns);
    snap.samples_total = rate_.total();
    const std::int64_t now_real = RealtimeNs();
    hop_.Collect(now_real, hop_scratch_);
    chain_.Collect(now_real, chain_scratch_);
    snap.deadline_missed_total = deadlines_.Total(mono_ns);
    snap.deadline_missed_last_s =
        static_cast<std::uint32_t>(snap.deadline_missed_total - last_reported_missed_);
    last_reported_missed_ = snap.deadline_missed_total;
    snap.dds_deadline_missed_total = dds_missed_;
    snap.samples_lost_total = sequences_.lost_total();
    snap.matched = matched_.load();
    snap.alive_writers = alive_.load();
    snap.liveliness_lost_total = liveliness_lost_;
    lock.unlock();
    const auto hop = telemetry::Summarize(hop_scratch_);
    snap.latency_p50_us = hop.p50_us;
    snap.latency_p99_us = hop.p99_us;
    snap.latency_max_us = hop.max_us;
    const auto chain = telemetry::Summarize(chain_scratch_);
    snap.chain_latency_p50_us = chain.p50_us;
    snap.chain_latency_p99_us = chain.p99_us;
    snap.chain_latency_max_us = chain.max_us;
    return snap;
  }

  // DataReaderListener (DDS threads).
  void on_data_available(dds::DataReader* reader) override {
    dds::SampleInfo info;
    while (reader->take_next_sample(sample_, &info) == ReturnCode_t::RETCODE_OK) {
      const std::int64_t now_mono = MonotonicNs();
      if (!info.valid_data) {
        // An instance was unregistered or disposed: its silence from now on is not a miss.
        std::lock_guard<std::mutex> lock(mutex_);
        deadlines_.Disarm(info.instance_handle, now_mono);
        continue;
      }
      const std::int64_t now_real = RealtimeNs();
      const msg::Header& header = ops_.header(sample_);
      ReceiveInfo receive;
      receive.receive_time_ns = now_real;
      receive.latency_us = static_cast<double>(now_real - header.source_time_ns()) / 1e3;
      receive.chain_latency_us = static_cast<double>(now_real - header.origin_time_ns()) / 1e3;
      receive.publication_id = HandleId(info.publication_handle);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        receive.lost_before = sequences_.Observe(receive.publication_id, header.sequence_number());
        hop_.Add(now_real, receive.latency_us);
        chain_.Add(now_real, receive.chain_latency_us);
        deadlines_.OnSample(info.instance_handle, now_mono);
        rate_.Count();
      }
      on_data_(sample_, receive);
    }
  }
  void on_subscription_matched(dds::DataReader*,
                               const dds::SubscriptionMatchedStatus& status) override {
    matched_.store(static_cast<std::uint32_t>(std::max(0, status.current_count)));
    if (status.current_count_change < 0) {
      std::lock_guard<std::mutex> lock(mutex_);
      sequences_.Forget(HandleId(status.last_publication_handle));
      if (status.current_count == 0) deadlines_.DisarmAll(MonotonicNs());
    }
  }
  void on_requested_deadline_missed(dds::DataReader*,
                                    const dds::RequestedDeadlineMissedStatus& status) override {
    // Gated on liveliness: 2.9.1 keeps firing these after the writer is gone.
    if (alive_.load() > 0) {
      std::lock_guard<std::mutex> lock(mutex_);
      dds_missed_ += static_cast<std::uint64_t>(status.total_count_change);
    }
  }
  void on_liveliness_changed(dds::DataReader*,
                             const dds::LivelinessChangedStatus& status) override {
    alive_.store(static_cast<std::uint32_t>(std::max(0, status.alive_count)));
    std::function<void(std::uint64_t, bool)> callback;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (status.not_alive_count_change > 0) {
        liveliness_lost_ += static_cast<std::uint32_t>(status.not_alive_count_change);
      }
      if (status.alive_count == 0) deadlines_.DisarmAll(MonotonicNs());
      callback = on_liveliness_;
    }
    if (callback) {
      const bool alive = status.alive_count_change > 0;
      callback(HandleId(status.last_publication_handle), alive);
    }
  }

 private:
  std::shared_ptr<Node::Impl> impl_;
  TypeOps ops_;
  std::function<void(const void*, const ReceiveInfo&)> on_data_;
  TopicQos qos_;
  dds::DataReader* reader_ = nullptr;
  void* sample_ = nullptr;

  std::mutex mutex_;
  telemetry::LatencyWindow hop_;
  telemetry::LatencyWindow chain_;
  std::vector<double> hop_scratch_;  // used by the (single) health thread only
  std::vector<double> chain_scratch_;
  telemetry::SequenceTracker sequences_;
  InstanceDeadlines deadlines_;
  telemetry::RateMeter rate_;
  std::uint64_t last_reported_missed_ = 0;
  std::uint64_t dds_missed_ = 0;
  std::uint32_t liveliness_lost_ = 0;
  std::function<void(std::uint64_t, bool)> on_liveliness_;

  std::atomic<std::uint32_t> matched_{0};
  std::atomic<std::uint32_t> alive_{0};
};

}  // namespace

std::unique_ptr<ReaderCore> MakeDdsReaderCore(
    std::shared_ptr<Node::Impl> impl, std::string topic_name, const std::string& type_name,
    const std::function<void*()>& make_type_support, TypeOps ops,
    std::function<void(const void*, const ReceiveInfo&)> on_data, const EndpointOptions& options) {
  return std::make_unique<DdsReaderCore>(std::move(impl), std::move(topic_name), type_name,
                                         make_type_support, std::move(ops), std::move(on_data),
                                         options);
}

}  // namespace tentacle::transport::detail
