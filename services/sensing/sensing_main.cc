// tentacle-sensing: reads the acquisition board's frames, runs the EMG chain on every channel and
// publishes the raw frames and the envelope. The origin time of both is the host time the frame
// arrived (the board has no clock shared with the host; the serial link adds a fraction of a
// millisecond before that), so every later hop measures its chain latency from the EMG sample.
//
// Lifecycle: UNCONNECTED (port closed; retried every reconnect_period_s) -> STREAMING. A board
// that goes silent or disappears is logged with the reason, and sensing reconnects.
#include <algorithm>
#include <cmath>

#include <spdlog/spdlog.h>

#include "tentacle/app/realtime.h"
#include "tentacle/app/service.h"
#include "tentacle/board/board_reader.h"
#include "tentacle/config/sensing_service.pb.h"
#include "tentacle/config/text_config.h"
#include "tentacle/emg/emg_chain.h"
#include "tentacle/translate/emg.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/writer.h"

namespace {

namespace msg = tentacle::msg;
namespace transport = tentacle::transport;
namespace translate = tentacle::translate;

tentacle::emg::EmgChainConfig ChainConfig(const tentacle::config::EmgChainSettings& s,
                                          double sample_rate_hz) {
  tentacle::emg::EmgChainConfig c;
  c.sample_rate_hz = sample_rate_hz;
  if (s.has_centring_time_constant_s()) c.centring_time_constant_s = s.centring_time_constant_s();
  if (s.has_highpass_hz()) c.highpass_hz = s.highpass_hz();
  if (s.has_highpass_order()) c.highpass_order = s.highpass_order();
  if (s.has_lowpass_hz()) c.lowpass_hz = s.lowpass_hz();
  if (s.has_lowpass_order()) c.lowpass_order = s.lowpass_order();
  if (s.has_notch_enabled()) c.notch_enabled = s.notch_enabled();
  if (s.has_notch_hz()) c.notch_hz = s.notch_hz();
  if (s.has_notch_q()) c.notch_q = s.notch_q();
  if (s.has_notch_harmonics()) c.notch_harmonics = s.notch_harmonics();
  if (s.has_envelope()) {
    auto kind = tentacle::emg::ParseEnvelopeKind(s.envelope() == "rms" ? "rms" : s.envelope());
    if (!kind)
      throw tentacle::config::ConfigError("chain.envelope: '" + s.envelope() +
                                          "' is not rms or lowpass");
    c.envelope = *kind;
  }
  if (s.has_envelope_lowpass_hz()) c.envelope_lowpass_hz = s.envelope_lowpass_hz();
  if (s.has_envelope_lowpass_order()) c.envelope_lowpass_order = s.envelope_lowpass_order();
  if (s.has_envelope_rms_window_ms()) c.envelope_rms_window_ms = s.envelope_rms_window_ms();
  c.Validate();  // throws naming the field
  return c;
}

class SensingService {
 public:
  SensingService(tentacle::app::App& app, const tentacle::config::SensingServiceConfig& config,
                 transport::Node& node)
      : app_(app), node_(node), config_(config) {
    node_.SetLifecycle("UNCONNECTED");
    raw_writer_ = node.CreateWriter<msg::EmgFrame>(transport::topic::kEmgRaw);
    envelope_writer_ = node.CreateWriter<msg::EmgEnvelope>(transport::topic::kEmgEnvelope);
  }

  void Run() {
    // The board reader and the EMG chain; Fast DDS's threads run below it (docs/realtime.md).
    app_.EnterLoopRealtime("board reader");
    while (!app_.StopRequested()) {
      try {
        tentacle::board::BoardReaderOptions options;
        options.baud = static_cast<int>(config_.baud());
        options.silence_timeout = std::chrono::milliseconds(config_.silence_timeout_ms());
        options.startup_timeout = std::chrono::milliseconds(config_.startup_timeout_ms());
        tentacle::app::LowerSerialLatency(config_.device());
        tentacle::board::BoardReader reader(config_.device(), options);
        spdlog::info("STREAMING from {}", config_.device());
        node_.SetLifecycle("STREAMING");
        Stream(reader);
      } catch (const tentacle::board::BoardError& error) {
        spdlog::error("acquisition board: {}; reconnecting in {} s", error.what(),
                      config_.reconnect_period_s());
        chain_.reset();
        node_.SetLifecycle("UNCONNECTED");
        app_.WaitFor(
            std::chrono::milliseconds(static_cast<int>(config_.reconnect_period_s() * 1000)));
      }
    }
  }

 private:
  void Stream(tentacle::board::BoardReader& reader) {
    tentacle::board::Frame frame;
    std::array<double, translate::kMaxEmgChannels> input{};
    std::array<tentacle::emg::EmgSample, translate::kMaxEmgChannels> output{};
    std::uint64_t lost_reported = 0;
    while (!app_.StopRequested()) {
      if (!reader.Read(frame, std::chrono::milliseconds(100))) continue;
      const std::int64_t arrival_ns = transport::RealtimeNs();
      const auto& h = frame.header;
      const std::size_t channels = h.channel_count;
      if (!chain_ || chain_->channel_count() != channels) {
        rate_hz_ = config_.sample_rate_hz();
        chain_.emplace(channels, ChainConfig(config_.chain(), rate_hz_));
        spdlog::info("{} channel(s) at {} Hz, {}-bit ADC", channels, rate_hz_, h.adc_bits);
      }
      const std::uint32_t full_scale = (1u << h.adc_bits) - 1u;
      raw_.board_sequence = h.seq;
      raw_.sample_rate_hz = static_cast<std::uint16_t>(rate_hz_);
      raw_.channel_count = channels;
      raw_.samples_per_channel = static_cast<std::size_t>(h.samples_per_channel);
      raw_.adc_bits = static_cast<std::uint8_t>(h.adc_bits);
      const std::size_t n = std::min(frame.sample_count(), raw_.samples_raw.size());
      std::copy_n(frame.samples.begin(), n, raw_.samples_raw.begin());
      translate::ToMsg(raw_, raw_msg_);
      raw_writer_->Write(raw_msg_, arrival_ns);
      for (int s = 0; s < h.samples_per_channel; ++s) {
        bool saturated[translate::kMaxEmgChannels] = {};
        for (std::size_t c = 0; c < channels; ++c) {
          const std::uint16_t v = frame.sample(s, static_cast<int>(c));
          input[c] = v;
          saturated[c] = v == 0 || v >= full_scale;
        }
        chain_->Process(input.data(), output.data());
        // One envelope sample per board sample: at 1 kHz with one sample per frame, per frame.
        envelope_.sample_rate_hz = static_cast<std::uint16_t>(rate_hz_);
        envelope_.channel_count = channels;
        for (std::size_t c = 0; c < channels; ++c) {
          envelope_.filtered[c] = static_cast<float>(output[c].filtered);
          envelope_.envelope[c] = static_cast<float>(output[c].envelope);
          envelope_.saturated[c] = saturated[c];
        }
        translate::ToMsg(envelope_, envelope_msg_);
        envelope_writer_->Write(envelope_msg_, arrival_ns);
      }
      if (reader.stats().samples_lost != lost_reported) {
        spdlog::warn("{} board sample(s) lost so far (sequence gaps)", reader.stats().samples_lost);
        lost_reported = reader.stats().samples_lost;
      }
    }
  }

  tentacle::app::App& app_;
  transport::Node& node_;
  tentacle::config::SensingServiceConfig config_;
  std::optional<tentacle::emg::MultiChannelEmgChain> chain_;
  double rate_hz_ = 0.0;
  translate::EmgFrame raw_;  // the plain samples, then their messages (all reused)
  translate::EmgEnvelope envelope_;
  msg::EmgFrame raw_msg_;
  msg::EmgEnvelope envelope_msg_;
  std::unique_ptr<transport::Writer<msg::EmgFrame>> raw_writer_;
  std::unique_ptr<transport::Writer<msg::EmgEnvelope>> envelope_writer_;
};

}  // namespace

int main(int argc, char** argv) {
  tentacle::app::App app(
      "tentacle-sensing",
      "Reads the acquisition board, runs the EMG chain, publishes raw and envelope.");
  std::string device;
  app.flags().AddString("device", "serial port of the device (overrides the config's device)",
                        &device);
  app.UseRealtime(70, /*has_loop=*/true);  // docs/realtime.md
  return tentacle::app::RunService<SensingService, tentacle::config::SensingServiceConfig>(
      app, argc, argv, [&](tentacle::config::SensingServiceConfig& config) {
        if (!device.empty()) config.set_device(device);
        ChainConfig(config.chain(), config.sample_rate_hz());
        tentacle::config::RequireInRange(config.reconnect_period_s(), "reconnect_period_s", 0,
                                         3600);
      });
}
