// Every topic type of idl/: a sample filled with seeded random values is serialized by its
// generated PubSubType (Fast CDR, as every Tentacle writer does) and decoded by the generic
// decoder from the IDL text alone; every member must come back, under its flattened name, with
// its value, and no column may be left over. The same samples serialized big-endian by Fast CDR
// decode the same; every truncation of a payload is a DecodeError naming an offset inside it.
#include <gtest/gtest.h>

#include <cstring>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastdds/rtps/common/SerializedPayload.h>

#include "idl_files.h"
#include "tentacle/cdr/decoder.h"
#include "tentacle/transport/msg_traits.h"

namespace tentacle::cdr {
namespace {

namespace msg = tentacle::msg;

// What a column must decode to.
struct Want {
  Value::Kind kind = Value::Kind::kInt;
  std::int64_t integer = 0;
  std::uint64_t unsigned_integer = 0;
  double real = 0.0;
  std::string text;
};

// Fills members with random values and records what each column must read.
class Fill {
 public:
  explicit Fill(std::uint32_t seed) : rng_(seed) {}

  template <typename T>
  void Int(const std::string& column, T& field) {
    static_assert(std::is_integral_v<T>);
    const std::uint64_t bits = (static_cast<std::uint64_t>(rng_()) << 32) | rng_();
    field = static_cast<T>(bits);
    Want w;
    if constexpr (std::is_same_v<T, bool>) {
      w.kind = Value::Kind::kBool;
      field = (bits & 1) != 0;
      w.integer = field ? 1 : 0;
    } else if constexpr (std::is_signed_v<T>) {
      w.kind = Value::Kind::kInt;
      w.integer = field;
    } else {
      w.kind = Value::Kind::kUint;
      w.unsigned_integer = field;
    }
    want[column] = w;
  }
  void Float(const std::string& column, float& field) {
    field = std::uniform_real_distribution<float>(-1e4f, 1e4f)(rng_);
    want[column] = {Value::Kind::kFloat32, 0, 0, static_cast<double>(field), ""};
  }
  void Double(const std::string& column, double& field) {
    field = std::uniform_real_distribution<double>(-1e6, 1e6)(rng_);
    want[column] = {Value::Kind::kFloat64, 0, 0, field, ""};
  }
  // Bounded strings are Fast DDS's fixed_string<N>.
  template <typename S>
  void String(const std::string& column, S& field, std::size_t max) {
    const std::size_t n = std::uniform_int_distribution<std::size_t>(0, max)(rng_);
    std::string text;
    for (std::size_t i = 0; i < n; ++i) text += static_cast<char>('a' + rng_() % 26);
    field = text.c_str();
    want[column] = {Value::Kind::kString, 0, 0, 0.0, text};
  }
  // `names` in the order the IDL declares them (independent of the IDL parser).
  template <typename E>
  void Enum(const std::string& column, E& field, const std::vector<std::string>& names) {
    const std::size_t i = rng_() % names.size();
    field = static_cast<E>(i);
    want[column] = {Value::Kind::kEnum, static_cast<std::int64_t>(i), 0, 0.0, names[i]};
  }
  template <typename T, std::size_t N>
  void Floats(const std::string& column, std::array<T, N>& array) {
    for (std::size_t i = 0; i < N; ++i) {
      if constexpr (std::is_same_v<T, float>) {
        Float(column + "[" + std::to_string(i) + "]", array[i]);
      } else {
        Int(column + "[" + std::to_string(i) + "]", array[i]);
      }
    }
  }
  void Length(const std::string& column, std::size_t n) {
    want[column] = {Value::Kind::kUint, 0, n, 0.0, ""};
  }
  std::size_t Pick(std::size_t lo, std::size_t hi) {
    return std::uniform_int_distribution<std::size_t>(lo, hi)(rng_);
  }

  std::map<std::string, Want> want;

 private:
  std::mt19937 rng_;
};

void FillHeader(Fill& f, msg::Header& h) {
  f.String("header.source_id", h.source_id(), 63);
  f.Int("header.sequence_number", h.sequence_number());
  f.Int("header.source_time_ns", h.source_time_ns());
  f.Int("header.origin_time_ns", h.origin_time_ns());
}

const std::vector<std::string> kDirection = {"DIRECTION_NONE", "DIRECTION_COIL",
                                             "DIRECTION_UNCOIL"};
const std::vector<std::string> kMethod = {"CALIBRATION_MVC", "CALIBRATION_RVC"};

void FillSample(Fill& f, msg::EmgFrame& s) {
  FillHeader(f, s.header());
  f.Int("board_sequence", s.board_sequence());
  f.Int("sample_rate_hz", s.sample_rate_hz());
  f.Int("channel_count", s.channel_count());
  f.Int("samples_per_channel", s.samples_per_channel());
  f.Floats("samples_raw", s.samples_raw());
  f.Int("adc_bits", s.adc_bits());
}

void FillSample(Fill& f, msg::EmgEnvelope& s) {
  FillHeader(f, s.header());
  f.Int("sample_rate_hz", s.sample_rate_hz());
  f.Int("channel_count", s.channel_count());
  f.Floats("filtered", s.filtered());
  f.Floats("envelope", s.envelope());
  f.Floats("saturated", s.saturated());
}

void FillSample(Fill& f, msg::Activation& s) {
  FillHeader(f, s.header());
  f.Int("channel_count", s.channel_count());
  f.Floats("activation", s.activation());
  f.Float("threshold", s.threshold());
  f.Int("intention", s.intention());
  f.Enum("direction", s.direction(), kDirection);
  f.Int("calibrated", s.calibrated());
}

void FillSample(Fill& f, msg::VelocityCommand& s) {
  FillHeader(f, s.header());
  f.Enum("direction", s.direction(), kDirection);
  f.Float("velocity_rad_s", s.velocity_rad_s());
  f.Float("activation", s.activation());
  f.Int("enable", s.enable());
  f.Enum("grip", s.grip(), {"GRIP_FREE", "GRIP_SQUEEZE", "GRIP_HOLD"});
  f.Float("grip_current_ma", s.grip_current_ma());
}

void FillSample(Fill& f, msg::MotorState& s) {
  f.Int("motor_id", s.motor_id());
  FillHeader(f, s.header());
  f.Enum("lifecycle", s.lifecycle(),
         {"ACTUATOR_UNCONFIGURED", "ACTUATOR_INACTIVE", "ACTUATOR_ACTIVE", "ACTUATOR_FAULT"});
  f.Int("torque_enabled", s.torque_enabled());
  f.Double("position_rad", s.position_rad());
  f.Float("velocity_rad_s", s.velocity_rad_s());
  f.Float("goal_velocity_rad_s", s.goal_velocity_rad_s());
  f.Float("current_ma", s.current_ma());
  f.Int("hardware_error", s.hardware_error());
  f.Float("input_voltage_v", s.input_voltage_v());
  f.Float("temperature_c", s.temperature_c());
  f.Int("bus_time_ns", s.bus_time_ns());
  f.Int("goal_write_time_ns", s.goal_write_time_ns());
  f.Float("rotation_deg", s.rotation_deg());
  f.Enum("stop_reason", s.stop_reason(),
         {"STOP_NONE", "STOP_NO_COMMAND", "STOP_COMMAND_STALE", "STOP_CONTROL_LOST",
          "STOP_MAX_COILING", "STOP_FULL_EXTENSION", "STOP_DISABLED", "STOP_NOT_ACTIVE"});
}

void FillSample(Fill& f, msg::ContactEvent& s) {
  FillHeader(f, s.header());
  f.Enum("kind", s.kind(), {"CONTACT_DETECTED", "CONTACT_RELEASED"});
  f.Int("motor_id", s.motor_id());
  f.Int("detection_time_ns", s.detection_time_ns());
  f.Float("slope_ma_s", s.slope_ma_s());
  f.Float("threshold_ma_s", s.threshold_ma_s());
  f.Float("baseline_mean_ma_s", s.baseline_mean_ma_s());
  f.Float("baseline_std_ma_s", s.baseline_std_ma_s());
  f.Float("motor_rotation_deg", s.motor_rotation_deg());
}

void FillSample(Fill& f, msg::TentacleState& s) {
  FillHeader(f, s.header());
  f.Float("motor_rotation_deg", s.motor_rotation_deg());
  f.Int("zone", s.zone());
  f.Int("zone_count", s.zone_count());
  f.Int("at_max_coiling", s.at_max_coiling());
  f.Int("at_full_extension", s.at_full_extension());
  f.Float("cable_pull_mm", s.cable_pull_mm());
  f.Float("tip_x_mm", s.tip_x_mm());
  f.Float("tip_y_mm", s.tip_y_mm());
  f.Int("point_count", s.point_count());
  f.Floats("x_mm", s.x_mm());
  f.Floats("y_mm", s.y_mm());
}

void FillSample(Fill& f, msg::TactorCommand& s) {
  FillHeader(f, s.header());
  f.Int("tactor_count", s.tactor_count());
  f.Floats("intensity", s.intensity());
  f.Int("zone", s.zone());
  f.Int("onset_pulse", s.onset_pulse());
  f.Int("contact_cue", s.contact_cue());
}

void FillSample(Fill& f, msg::TactorState& s) {
  FillHeader(f, s.header());
  f.Int("tactor_count", s.tactor_count());
  f.Floats("intensity", s.intensity());
  f.Int("band_connected", s.band_connected());
  f.Int("last_ack_time_ns", s.last_ack_time_ns());
  f.Int("contact_cue", s.contact_cue());
}

void FillSample(Fill& f, msg::CalibrationRequest& s) {
  FillHeader(f, s.header());
  f.Enum("command", s.command(),
         {"CALIBRATION_START", "CALIBRATION_NEXT_PHASE", "CALIBRATION_CANCEL", "CALIBRATION_LOAD"});
  f.Enum("method", s.method(), kMethod);
  f.String("user", s.user(), 63);
  f.Int("channel", s.channel());
  f.Float("rest_duration_s", s.rest_duration_s());
  f.Float("contraction_duration_s", s.contraction_duration_s());
  f.Float("reference_activation", s.reference_activation());
}

void FillSample(Fill& f, msg::CalibrationState& s) {
  FillHeader(f, s.header());
  f.Enum("phase", s.phase(),
         {"PHASE_IDLE", "PHASE_REST", "PHASE_CONTRACTION", "PHASE_DONE", "PHASE_REJECTED"});
  f.Enum("method", s.method(), kMethod);
  f.String("user", s.user(), 63);
  f.Int("channel", s.channel());
  f.Float("phase_remaining_s", s.phase_remaining_s());
  f.Float("rest_level", s.rest_level());
  f.Float("reference_level", s.reference_level());
  f.String("reason", s.reason(), 255);
  f.Int("ready", s.ready());
}

void FillSample(Fill& f, msg::Health& s) {
  f.String("process", s.process(), 63);
  FillHeader(f, s.header());
  f.String("host", s.host(), 63);
  f.Int("pid", s.pid());
  f.Float("uptime_s", s.uptime_s());
  f.Float("report_interval_s", s.report_interval_s());
  s.endpoints().resize(f.Pick(1, 6));
  f.Length("endpoints.length", s.endpoints().size());
  for (std::size_t i = 0; i < s.endpoints().size(); ++i) {
    auto& e = s.endpoints()[i];
    const std::string p = "endpoints[" + std::to_string(i) + "].";
    f.String(p + "topic", e.topic(), 127);
    f.Enum(p + "role", e.role(), {"ROLE_WRITER", "ROLE_READER"});
    f.Float(p + "deadline_ms", e.deadline_ms());
    f.Float(p + "rate_hz", e.rate_hz());
    f.Int(p + "samples_total", e.samples_total());
    f.Float(p + "latency_p50_us", e.latency_p50_us());
    f.Float(p + "latency_p99_us", e.latency_p99_us());
    f.Float(p + "latency_max_us", e.latency_max_us());
    f.Float(p + "chain_latency_p50_us", e.chain_latency_p50_us());
    f.Float(p + "chain_latency_p99_us", e.chain_latency_p99_us());
    f.Float(p + "chain_latency_max_us", e.chain_latency_max_us());
    f.Int(p + "deadline_missed_total", e.deadline_missed_total());
    f.Int(p + "deadline_missed_last_s", e.deadline_missed_last_s());
    f.Int(p + "dds_deadline_missed_total", e.dds_deadline_missed_total());
    f.Int(p + "samples_lost_total", e.samples_lost_total());
    f.Int(p + "matched", e.matched());
    f.Int(p + "alive_writers", e.alive_writers());
    f.Int(p + "liveliness_lost_total", e.liveliness_lost_total());
  }
  s.metrics().resize(f.Pick(0, 3));
  f.Length("metrics.length", s.metrics().size());
  for (std::size_t i = 0; i < s.metrics().size(); ++i) {
    auto& m = s.metrics()[i];
    const std::string p = "metrics[" + std::to_string(i) + "].";
    f.String(p + "name", m.name(), 63);
    f.Float(p + "p50_us", m.p50_us());
    f.Float(p + "p99_us", m.p99_us());
    f.Float(p + "max_us", m.max_us());
    f.Int(p + "window_count", m.window_count());
    f.Int(p + "total", m.total());
  }
  f.String("lifecycle", s.lifecycle(), 31);
}

// The payload as a Fast DDS writer sends it: encapsulation header + CDR body.
template <typename T>
std::vector<std::uint8_t> SerializeLittle(T& sample) {
  typename transport::MsgTraits<T>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
  EXPECT_TRUE(type.serialize(&sample, &payload));
  EXPECT_EQ(payload.encapsulation, CDR_LE);
  return {payload.data, payload.data + payload.length};
}

// Fast CDR's big-endian XCDR1 (Fast DDS never sends it, other vendors may).
template <typename T>
std::vector<std::uint8_t> SerializeBig(T& sample) {
  std::vector<char> buffer(T::getMaxCdrSerializedSize() + 4);
  eprosima::fastcdr::FastBuffer fast(buffer.data(), buffer.size());
  eprosima::fastcdr::Cdr cdr(fast, eprosima::fastcdr::Cdr::BIG_ENDIANNESS,
                             eprosima::fastcdr::Cdr::DDS_CDR);
  cdr.serialize_encapsulation();
  sample.serialize(cdr);
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(buffer.data());
  return {bytes, bytes + cdr.getSerializedDataLength()};
}

void ExpectRow(const Decoder& decoder, const std::vector<Cell>& row,
               const std::map<std::string, Want>& want) {
  std::map<std::string, const Value*> got;
  for (const Cell& cell : row) {
    const std::string& name = decoder.columns().at(cell.column).name;
    EXPECT_TRUE(got.emplace(name, &cell.value).second) << name << " decoded twice";
  }
  for (const auto& [name, w] : want) {
    auto it = got.find(name);
    if (it == got.end()) {
      ADD_FAILURE() << decoder.type_name() << ": column " << name << " missing";
      continue;
    }
    const Value& v = *it->second;
    EXPECT_EQ(v.kind, w.kind) << name;
    EXPECT_EQ(v.integer, w.integer) << name;
    EXPECT_EQ(v.unsigned_integer, w.unsigned_integer) << name;
    EXPECT_EQ(v.real, w.real) << name;
    EXPECT_EQ(std::string(v.text), w.text) << name;
  }
  for (const auto& [name, v] : got) {
    EXPECT_TRUE(want.count(name)) << decoder.type_name() << ": unexpected column " << name;
  }
}

// The IDL file that defines each type.
template <typename T>
struct IdlFile;
#define TENTACLE_IDL_FILE(Type, file)          \
  template <>                                  \
  struct IdlFile<msg::Type> {                  \
    static constexpr const char* kName = file; \
  }
TENTACLE_IDL_FILE(EmgFrame, "emg");
TENTACLE_IDL_FILE(EmgEnvelope, "emg");
TENTACLE_IDL_FILE(Activation, "control");
TENTACLE_IDL_FILE(VelocityCommand, "control");
TENTACLE_IDL_FILE(MotorState, "actuation");
TENTACLE_IDL_FILE(ContactEvent, "detection");
TENTACLE_IDL_FILE(TentacleState, "tentacle");
TENTACLE_IDL_FILE(TactorCommand, "haptics");
TENTACLE_IDL_FILE(TactorState, "haptics");
TENTACLE_IDL_FILE(CalibrationRequest, "calibration");
TENTACLE_IDL_FILE(CalibrationState, "calibration");
TENTACLE_IDL_FILE(Health, "health");
#undef TENTACLE_IDL_FILE

template <typename T>
class GeneratedTypeTest : public ::testing::Test {};

using TopicTypes =
    ::testing::Types<msg::EmgFrame, msg::EmgEnvelope, msg::Activation, msg::VelocityCommand,
                     msg::MotorState, msg::ContactEvent, msg::TentacleState, msg::TactorCommand,
                     msg::TactorState, msg::CalibrationRequest, msg::CalibrationState, msg::Health>;
TYPED_TEST_SUITE(GeneratedTypeTest, TopicTypes);

template <typename T>
std::string TypeName() {
  T sample;
  typename transport::MsgTraits<T>::PubSubType type;
  return type.getName();  // "tentacle::msg::EmgFrame"
}

TYPED_TEST(GeneratedTypeTest, EveryMemberDecodesFromTheIdlAlone) {
  Schema schema;
  schema.Parse(testing::ResolvedIdl(IdlFile<TypeParam>::kName), "schema");
  Decoder decoder(schema, TypeName<TypeParam>());
  std::vector<Cell> row;
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    Fill fill(seed);
    TypeParam sample;
    FillSample(fill, sample);
    const auto little = SerializeLittle(sample);
    decoder.Decode(little.data(), little.size(), row);
    ExpectRow(decoder, row, fill.want);
    const auto big = SerializeBig(sample);
    ASSERT_EQ(big[1], 0x00);  // CDR_BE
    decoder.Decode(big.data(), big.size(), row);
    ExpectRow(decoder, row, fill.want);
  }
}

TYPED_TEST(GeneratedTypeTest, EveryTruncationIsAnErrorNamingAnOffsetInside) {
  Schema schema;
  schema.Parse(testing::ResolvedIdl(IdlFile<TypeParam>::kName), "schema");
  Decoder decoder(schema, TypeName<TypeParam>());
  Fill fill(7);
  TypeParam sample;
  FillSample(fill, sample);
  const auto payload = SerializeLittle(sample);
  std::vector<Cell> row;
  for (std::size_t cut = 0; cut < payload.size(); ++cut) {
    const std::vector<std::uint8_t> part(payload.begin(), payload.begin() + cut);
    try {
      decoder.Decode(part.data(), part.size(), row);
      ADD_FAILURE() << decoder.type_name() << " cut at " << cut << " of " << payload.size()
                    << " bytes decoded";
    } catch (const DecodeError& e) {
      EXPECT_LE(e.offset(), cut) << e.what();
      EXPECT_EQ(e.type(), TypeName<TypeParam>());
      const std::string what = e.what();
      EXPECT_NE(what.find("offset " + std::to_string(e.offset())), std::string::npos) << what;
      if (cut >= 4) {
        EXPECT_NE(what.find("truncated"), std::string::npos) << what;
        EXPECT_FALSE(e.field().empty()) << what;
      }
    }
  }
}

TEST(GeneratedTypes, ColumnsFollowTheIdlOrder) {
  Schema schema;
  schema.Parse(testing::ResolvedIdl("actuation"), "actuation");
  Decoder decoder(schema, "tentacle::msg::MotorState");
  std::vector<std::string> names;
  for (std::uint32_t i : decoder.OrderedColumns()) names.push_back(decoder.columns()[i].name);
  const std::vector<std::string> expected = {"motor_id",
                                             "header.source_id",
                                             "header.sequence_number",
                                             "header.source_time_ns",
                                             "header.origin_time_ns",
                                             "lifecycle",
                                             "torque_enabled",
                                             "position_rad",
                                             "velocity_rad_s",
                                             "goal_velocity_rad_s",
                                             "current_ma",
                                             "hardware_error",
                                             "input_voltage_v",
                                             "temperature_c",
                                             "bus_time_ns",
                                             "goal_write_time_ns",
                                             "rotation_deg",
                                             "stop_reason"};
  EXPECT_EQ(names, expected);
  for (const Column& c : decoder.columns()) {
    const bool time = c.name == "header.source_time_ns" || c.name == "header.origin_time_ns" ||
                      c.name == "bus_time_ns" || c.name == "goal_write_time_ns";
    EXPECT_EQ(c.time_ns, time) << c.name;
  }
}

TEST(GeneratedTypes, SequenceColumnsAppearInIdlOrderAsTheyGrow) {
  Schema schema;
  schema.Parse(testing::ResolvedIdl("health"), "health");
  Decoder decoder(schema, "tentacle::msg::Health");
  std::vector<Cell> row;
  for (std::size_t n : {1, 3, 2}) {
    msg::Health h;
    h.endpoints().resize(n);
    h.metrics().resize(1);
    const auto payload = SerializeLittle(h);
    decoder.Decode(payload.data(), payload.size(), row);
  }
  std::vector<std::string> names;
  for (std::uint32_t i : decoder.OrderedColumns()) names.push_back(decoder.columns()[i].name);
  auto at = [&](const std::string& name) {
    return std::find(names.begin(), names.end(), name) - names.begin();
  };
  EXPECT_LT(at("endpoints.length"), at("endpoints[0].topic"));
  EXPECT_LT(at("endpoints[0].liveliness_lost_total"), at("endpoints[1].topic"));
  EXPECT_LT(at("endpoints[2].liveliness_lost_total"), at("metrics.length"));
  EXPECT_LT(at("metrics[0].total"), at("lifecycle"));
  EXPECT_EQ(at("endpoints[3].topic"), static_cast<long>(names.size()));
  EXPECT_EQ(names.back(), "lifecycle");
}

}  // namespace
}  // namespace tentacle::cdr
