// The grasp recording of test_recording.h.
#include "test_recording.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "idl_files.h"
#include "tentacle/mcap/writer.h"
#include "tentacle/transport/msg_traits.h"

namespace tentacle::exporter::testing {

namespace {

namespace msg = tentacle::msg;

class Recorder {
 public:
  Recorder(const std::string& path, bool compress) : writer_(path, Options(compress)) {}

  template <typename T>
  std::uint16_t Channel(const std::string& topic, const std::string& idl_file) {
    typename transport::MsgTraits<T>::PubSubType type;
    const std::string name = type.getName();
    const std::uint16_t schema =
        writer_.AddSchema(name, "omgidl", cdr::testing::ResolvedIdl(idl_file));
    const std::uint16_t id = writer_.AddChannel(schema, topic, "cdr", {{"type", name}});
    topics_[id] = topic;
    return id;
  }

  template <typename T>
  void Write(std::uint16_t channel, T& sample, std::int64_t t_ns) {
    auto& h = sample.header();
    h.source_id("test");
    h.sequence_number(++sequence_[channel]);
    h.source_time_ns(t_ns);
    h.origin_time_ns(t_ns - 250000);
    typename transport::MsgTraits<T>::PubSubType type;
    eprosima::fastrtps::rtps::SerializedPayload_t payload(
        type.getSerializedSizeProvider(&sample)());
    type.serialize(&sample, &payload);
    // Received 40 us after it was written.
    writer_.Write(channel, static_cast<std::uint32_t>(sequence_[channel]),
                  static_cast<std::uint64_t>(t_ns + 40000), static_cast<std::uint64_t>(t_ns),
                  payload.data, payload.length);
    ++recording.messages_per_topic[topics_[channel]];
  }

  void Close() { writer_.Close(); }

  Recording recording;

 private:
  static mcap::WriterOptions Options(bool compress) {
    mcap::WriterOptions o;
    o.compression = compress ? mcap::Compression::kZstd : mcap::Compression::kNone;
    o.chunk_size = 64 * 1024;
    return o;
  }

  mcap::Writer writer_;
  std::map<std::uint16_t, std::string> topics_;
  std::map<std::uint16_t, std::uint64_t> sequence_;
};

// 0 before `from`, 1 after `to`, a smooth step between (s).
double Ramp(double t, double from, double to) {
  if (t <= from) return 0.0;
  if (t >= to) return 1.0;
  const double x = (t - from) / (to - from);
  return x * x * (3.0 - 2.0 * x);
}

}  // namespace

Recording WriteGraspRecording(const std::string& path, bool compress) {
  Recorder r(path, compress);
  const auto envelope = r.Channel<msg::EmgEnvelope>("tentacle/emg/envelope", "emg");
  const auto activation = r.Channel<msg::Activation>("tentacle/control/activation", "control");
  const auto motor = r.Channel<msg::MotorState>("tentacle/actuation/motor_state", "actuation");
  const auto contact = r.Channel<msg::ContactEvent>("tentacle/detection/contact", "detection");
  const auto state = r.Channel<msg::TentacleState>("tentacle/kinematics/state", "tentacle");
  const auto tactors = r.Channel<msg::TactorCommand>("tentacle/haptics/tactor_command", "haptics");
  const auto health = r.Channel<msg::Health>("tentacle/health", "health");

  constexpr double kThreshold = 0.3;
  constexpr double kContactS = kContactAfterNs * 1e-9;
  double rotation_deg = 0.0;
  // 1 ms steps; each topic at its own (reduced) rate, so the file stays small.
  for (int ms = 0; ms < 3000; ++ms) {
    const double t = ms * 1e-3;
    const std::int64_t t_ns = kStartNs + std::int64_t{ms} * 1000000;
    const double effort = Ramp(t, 0.4, 0.8) * (1.0 - Ramp(t, 2.4, 2.7));
    const double act = 0.05 + 0.75 * effort;
    const bool coiling = act > kThreshold;
    const bool in_contact = t >= kContactS && t < 2.7;
    if (ms % 5 == 0) {
      msg::EmgEnvelope e;
      e.sample_rate_hz(1000);
      e.channel_count(2);
      e.envelope()[0] = static_cast<float>(20.0 + 280.0 * effort + 8.0 * std::sin(t * 90.0));
      e.envelope()[1] = static_cast<float>(15.0 + 10.0 * std::sin(t * 40.0));
      e.filtered()[0] =
          static_cast<float>(static_cast<double>(e.envelope()[0]) * std::sin(t * 700.0));
      r.Write(envelope, e, t_ns);
      msg::Activation a;
      a.channel_count(2);
      a.activation()[0] = static_cast<float>(act);
      a.activation()[1] = 0.04f;
      a.threshold(static_cast<float>(kThreshold));
      a.intention(coiling);
      a.direction(coiling ? msg::DIRECTION_COIL : msg::DIRECTION_NONE);
      a.calibrated(true);
      r.Write(activation, a, t_ns);
    }
    if (ms % 10 == 0) {
      const double speed_deg_s = coiling && !in_contact ? 400.0 * (act - kThreshold) / 0.5 : 0.0;
      rotation_deg = std::min(590.0, rotation_deg + speed_deg_s * 0.01);
      for (std::uint8_t id : {std::uint8_t{1}, std::uint8_t{2}}) {
        msg::MotorState m;
        m.motor_id(id);
        m.lifecycle(msg::ACTUATOR_ACTIVE);
        m.torque_enabled(true);
        m.rotation_deg(static_cast<float>(id == 1 ? rotation_deg : -rotation_deg));
        m.position_rad(static_cast<double>(m.rotation_deg()) * M_PI / 180.0);
        const double squeeze = in_contact ? 120.0 * Ramp(t, kContactS - 0.1, kContactS + 0.3) : 0;
        m.current_ma(static_cast<float>(id == 1 ? 40.0 + 60.0 * coiling + squeeze : 25.0));
        m.bus_time_ns(t_ns - 100000);
        m.stop_reason(coiling ? msg::STOP_NONE : msg::STOP_NO_COMMAND);
        r.Write(motor, m, t_ns);
      }
    }
    if (ms % 20 == 0) {
      msg::TentacleState s;
      s.motor_rotation_deg(static_cast<float>(rotation_deg));
      s.zone(static_cast<std::uint8_t>(std::min(3.0, std::ceil(rotation_deg / 200.0))));
      s.zone_count(3);
      s.point_count(2);
      s.x_mm()[1] = 100.0f;
      r.Write(state, s, t_ns);
      msg::TactorCommand c;
      c.tactor_count(3);
      for (int i = 0; i < s.zone(); ++i) c.intensity()[static_cast<std::size_t>(i)] = 0.8f;
      c.zone(s.zone());
      r.Write(tactors, c, t_ns);
    }
    if (ms == kContactAfterNs / 1000000 || ms == 2700) {
      msg::ContactEvent c;
      c.kind(ms == 2700 ? msg::CONTACT_RELEASED : msg::CONTACT_DETECTED);
      c.motor_id(1);
      c.detection_time_ns(t_ns - 2000000);
      c.slope_ma_s(850.0f);
      c.threshold_ma_s(400.0f);
      c.motor_rotation_deg(static_cast<float>(rotation_deg));
      r.Write(contact, c, t_ns);
    }
    if (ms % 1000 == 0) {
      msg::Health h;
      h.process("sensing");
      h.host("rig");
      h.endpoints().resize(static_cast<std::size_t>(1 + ms / 1000));
      for (auto& e : h.endpoints()) {
        e.topic("tentacle/emg/raw");
        e.rate_hz(1000.0f);
      }
      r.Write(health, h, t_ns);
    }
  }
  r.Close();
  return r.recording;
}

}  // namespace tentacle::exporter::testing
