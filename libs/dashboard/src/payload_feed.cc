#include "tentacle/dashboard/payload_feed.h"

#include <cstring>

#include "healthPubSubTypes.h"
#include "tentacle/transport/decode.h"
#include "tentacle/transport/health_translate.h"
#include "tentacle/transport/msg_traits.h"
#include "tentacle/transport/qos_table.h"

namespace tentacle::dashboard {
namespace {

namespace topic = transport::topic;

template <class T, class F>
FeedResult DecodeAnd(const std::uint8_t* data, std::size_t size, F&& use) {
  // One per thread: the types hold fixed arrays only (bounded strings and sequences), decoded
  // in place.
  thread_local T sample;
  if (!transport::DecodePayload(data, size, sample)) return FeedResult::kUndecodable;
  use(sample);
  return FeedResult::kFed;
}

}  // namespace

const std::vector<std::string_view>& DrawnTopics() {
  static const std::vector<std::string_view> topics = {
      topic::kEmgRaw,           topic::kEmgEnvelope, topic::kActivation,    topic::kVelocityCommand,
      topic::kMotorState,       topic::kContact,     topic::kTentacleState, topic::kTactorState,
      topic::kCalibrationState, topic::kHealth};
  return topics;
}

FeedResult FeedPayload(DashboardModel& model, monitor::HealthBoard* board, std::string_view t,
                       const std::uint8_t* data, std::size_t size, std::int64_t now_ns,
                       std::uint64_t publication_id) {
  DashboardModel& m = model;
  if (t == topic::kEmgRaw) {
    return DecodeAnd<msg::EmgFrame>(data, size, [&](const auto& s) { m.OnEmgFrame(s); });
  }
  if (t == topic::kEmgEnvelope) {
    return DecodeAnd<msg::EmgEnvelope>(data, size, [&](const auto& s) { m.OnEnvelope(s); });
  }
  if (t == topic::kActivation) {
    return DecodeAnd<msg::Activation>(data, size, [&](const auto& s) { m.OnActivation(s); });
  }
  if (t == topic::kVelocityCommand) {
    return DecodeAnd<msg::VelocityCommand>(data, size, [&](const auto& s) { m.OnVelocity(s); });
  }
  if (t == topic::kMotorState) {
    return DecodeAnd<msg::MotorState>(data, size, [&](const auto& s) { m.OnMotorState(s); });
  }
  if (t == topic::kContact) {
    return DecodeAnd<msg::ContactEvent>(data, size, [&](const auto& s) { m.OnContact(s); });
  }
  if (t == topic::kTentacleState) {
    return DecodeAnd<msg::TentacleState>(data, size, [&](const auto& s) { m.OnTentacleState(s); });
  }
  if (t == topic::kTactorState) {
    return DecodeAnd<msg::TactorState>(data, size, [&](const auto& s) { m.OnTactorState(s); });
  }
  if (t == topic::kCalibrationState) {
    return DecodeAnd<msg::CalibrationState>(data, size,
                                            [&](const auto& s) { m.OnCalibrationState(s); });
  }
  if (t == topic::kHealth) {
    return DecodeAnd<msg::Health>(data, size, [&](const msg::Health& h) {
      if (board != nullptr) board->OnReport(transport::FromHealthMsg(h), publication_id, now_ns);
    });
  }
  return FeedResult::kNotDrawn;
}

}  // namespace tentacle::dashboard
