// The per-topic QoS values and why they are what they are.
//
// A deadline is the longest gap the readers of a stream tolerate, and never shorter than what the
// machine can keep: on general-purpose Linux a periodic 1 kHz thread wakes late by several ms now
// and then (tentacle-bench-wakeup; on the reference 2-vCPU VM up to 9 ms, even under
// SCHED_FIFO), so the 1 kHz streams get 20 ms (twenty periods, the same window after which
// actuation stops the motors without a fresh command) and no stream gets less than 10 ms. Rigs
// on PREEMPT_RT can tighten them per topic with the XML override (docs/transport.md,
// "Deadlines"). History depths hold 100 ms of a stream, so a reader that stalls that long loses
// nothing. Streams use MANUAL_BY_TOPIC
// liveliness with a lease of a few tens of periods: a killed or hung publisher is reported one
// lease after its last sample instead of after the 20 s participant lease (see
// docs/transport.md). Event topics use AUTOMATIC liveliness: they are silent by nature.
#include "tentacle/transport/qos_table.h"

#include <algorithm>

namespace tentacle::transport {
namespace {

TopicQos Stream(std::string_view name, double rate_hz, double deadline_ms, int depth,
                double lease_ms) {
  TopicQos qos;
  qos.topic = std::string(name);
  qos.nominal_rate_hz = rate_hz;
  qos.deadline_ms = deadline_ms;
  qos.reliability = Reliability::kReliable;
  qos.history_depth = depth;
  qos.durability = Durability::kVolatile;
  qos.liveliness = Liveliness::kManualByTopic;
  qos.lease_ms = lease_ms;
  return qos;
}

TopicQos Event(std::string_view name, int depth, Durability durability) {
  TopicQos qos;
  qos.topic = std::string(name);
  qos.reliability = Reliability::kReliable;
  qos.history_depth = depth;
  qos.durability = durability;
  qos.liveliness = Liveliness::kAutomatic;
  return qos;
}

std::vector<TopicQos> BuildTable() {
  std::vector<TopicQos> table;
  table.push_back(Stream(topic::kEmgRaw, 1000, 20, 100, 200));
  table.push_back(Stream(topic::kEmgEnvelope, 1000, 20, 100, 200));
  table.push_back(Stream(topic::kActivation, 1000, 20, 100, 200));
  // Actuation stops the motors when no command arrives within this deadline; it acts on the
  // newest command only.
  table.push_back(Stream(topic::kVelocityCommand, 1000, 20, 4, 200));
  // Per motor instance: two servos, each at the bus-cycle rate (500 Hz or more).
  table.push_back(Stream(topic::kMotorState, 500, 20, 100, 200));
  table.push_back(Stream(topic::kTentacleState, 50, 100, 4, 500));
  table.push_back(Stream(topic::kTactorCommand, 50, 100, 4, 500));
  table.push_back(Stream(topic::kTactorState, 10, 250, 4, 1000));
  table.push_back(Event(topic::kContact, 32, Durability::kTransientLocal));
  table.push_back(Event(topic::kCalibrationRequest, 8, Durability::kVolatile));
  table.push_back(Event(topic::kCalibrationState, 1, Durability::kTransientLocal));
  // Health: 1 Hz samples, liveliness asserted at 10 Hz by the reporter thread (see health.cc).
  TopicQos health = Stream(topic::kHealth, 1, 2500, 1, 500);
  health.durability = Durability::kTransientLocal;
  health.liveliness_assert_hz = 10;
  table.push_back(health);
  return table;
}

}  // namespace

const std::vector<TopicQos>& QosTable() {
  static const std::vector<TopicQos> table = BuildTable();
  return table;
}

TopicQos QosFor(std::string_view topic) {
  const auto& table = QosTable();
  auto it = std::find_if(table.begin(), table.end(),
                         [&](const TopicQos& qos) { return qos.topic == topic; });
  if (it != table.end()) return *it;
  TopicQos qos;
  qos.topic = std::string(topic);
  return qos;
}

bool IsKnownTopic(std::string_view topic) {
  const auto& table = QosTable();
  return std::any_of(table.begin(), table.end(),
                     [&](const TopicQos& qos) { return qos.topic == topic; });
}

std::string Validate(const TopicQos& qos) {
  if (qos.topic.empty()) return "topic name is empty";
  if (qos.deadline_ms < 0) return qos.topic + ": deadline_ms is negative";
  if (qos.history_depth <= 0) return qos.topic + ": history_depth must be positive";
  if (qos.lease_ms < 0) return qos.topic + ": lease_ms is negative";
  if (qos.liveliness == Liveliness::kManualByTopic) {
    if (qos.lease_ms <= 0) return qos.topic + ": manual liveliness needs a finite lease";
    const double refresh_hz = std::max(qos.nominal_rate_hz, qos.liveliness_assert_hz);
    if (refresh_hz > 0 && qos.lease_ms < 2000.0 / refresh_hz) {
      return qos.topic + ": lease shorter than two publication periods";
    }
  }
  if (qos.deadline_ms > 0 && qos.nominal_rate_hz > 0 &&
      qos.deadline_ms < 1000.0 / qos.nominal_rate_hz) {
    return qos.topic + ": deadline shorter than the publication period";
  }
  return {};
}

}  // namespace tentacle::transport
