// Table entry <-> Fast DDS QoS.
#include "tentacle/transport/qos_convert.h"

#include <cmath>

namespace tentacle::transport {
namespace {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;

Duration_t FromMs(double ms) {
  if (ms <= 0) return eprosima::fastrtps::c_TimeInfinite;
  return Duration_t(ms / 1000.0);
}

double ToMs(const Duration_t& duration) {
  if (duration == eprosima::fastrtps::c_TimeInfinite) return 0.0;
  return static_cast<double>(duration.seconds) * 1000.0 +
         static_cast<double>(duration.nanosec) / 1e6;
}

template <class Qos>
void Fill(Qos& out, const TopicQos& qos) {
  // The table's deadline is enforced by the transport's own gap counter (docs/transport.md,
  // "Deadline misses are counted from gaps"), not by Fast DDS's deadline timer: 2.9 re-arms
  // that timer on every sample on both sides, which wakes its event thread twice per sample —
  // on the reference 2-vCPU VM a third of the rig's context switches (docs/realtime.md). A
  // topic's XML profile can still set a native deadline.
  out.deadline().period = eprosima::fastrtps::c_TimeInfinite;
  out.reliability().kind = qos.reliability == Reliability::kReliable
                               ? dds::RELIABLE_RELIABILITY_QOS
                               : dds::BEST_EFFORT_RELIABILITY_QOS;
  out.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  out.history().depth = qos.history_depth;
  out.durability().kind = qos.durability == Durability::kTransientLocal
                              ? dds::TRANSIENT_LOCAL_DURABILITY_QOS
                              : dds::VOLATILE_DURABILITY_QOS;
  out.liveliness().kind = qos.liveliness == Liveliness::kManualByTopic
                              ? dds::MANUAL_BY_TOPIC_LIVELINESS_QOS
                              : dds::AUTOMATIC_LIVELINESS_QOS;
  out.liveliness().lease_duration = FromMs(qos.lease_ms);
}

template <class Qos>
TopicQos Read(const std::string& topic, const Qos& in, const TopicQos& base) {
  TopicQos qos = base;
  qos.topic = topic;
  qos.deadline_ms = ToMs(in.deadline().period);
  qos.reliability = in.reliability().kind == dds::RELIABLE_RELIABILITY_QOS
                        ? Reliability::kReliable
                        : Reliability::kBestEffort;
  qos.history_depth = in.history().depth;
  qos.durability = in.durability().kind == dds::VOLATILE_DURABILITY_QOS
                       ? Durability::kVolatile
                       : Durability::kTransientLocal;
  qos.liveliness = in.liveliness().kind == dds::AUTOMATIC_LIVELINESS_QOS
                       ? Liveliness::kAutomatic
                       : Liveliness::kManualByTopic;
  qos.lease_ms = ToMs(in.liveliness().lease_duration);
  return qos;
}

}  // namespace

dds::DataWriterQos ToWriterQos(const TopicQos& qos) {
  dds::DataWriterQos out = dds::DATAWRITER_QOS_DEFAULT;
  Fill(out, qos);
  if (qos.liveliness == Liveliness::kAutomatic && qos.lease_ms > 0) {
    // Automatic liveliness is announced; announce three times per lease.
    out.liveliness().announcement_period = FromMs(qos.lease_ms / 3.0);
  }
  // Reliable streams at 1 kHz: heartbeat often enough that a lost sample is repaired within a
  // few periods rather than after the 3 s default.
  out.reliable_writer_qos().times.heartbeatPeriod = Duration_t(0.1);
  return out;
}

dds::DataReaderQos ToReaderQos(const TopicQos& qos) {
  dds::DataReaderQos out = dds::DATAREADER_QOS_DEFAULT;
  Fill(out, qos);
  return out;
}

TopicQos FromWriterQos(const std::string& topic, const dds::DataWriterQos& qos,
                       const TopicQos& base) {
  return Read(topic, qos, base);
}

TopicQos FromReaderQos(const std::string& topic, const dds::DataReaderQos& qos,
                       const TopicQos& base) {
  return Read(topic, qos, base);
}

}  // namespace tentacle::transport
