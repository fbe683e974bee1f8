// The synthetic and the replayed sample source of tentacle-sim-emg.
#include "sample_source.h"

#include <utility>
#include <vector>

#include <spdlog/spdlog.h>

#include "tentacle/board/adc_recording.h"
#include "tentacle/board/emg_synth.h"
#include "tentacle/board/frame.h"
#include "tentacle/board/scenario_settings.h"
#include "tentacle/config/scenario.pb.h"
#include "tentacle/config/text_config.h"

namespace tentacle::sim_emg {
namespace {

class SynthSource : public SampleSource {
 public:
  SynthSource(const board::SynthSettings& settings, bool paced) : synth_(settings) {
    synth_.set_operator_paced(paced);
  }
  bool Next(std::uint16_t* counts, std::uint8_t& flags) override {
    flags = board::kFlagSynthetic;
    if (synth_.Next(counts)) flags |= board::kFlagClipped;
    return true;
  }
  std::string AdvancePhase() override {
    synth_.AdvancePhase();
    // Channel 0's next phase names the step (the others run their own lists).
    std::size_t next = synth_.phase_index(0) + 1, seen = 0;
    for (const auto& phase : synth_.settings().phases) {
      if (phase.channel != 0) continue;
      if (seen++ == next) return phase.label.empty() ? "(unnamed)" : phase.label;
    }
    return "rest (the last phase has ended)";
  }

 private:
  board::EmgSynth synth_;
};

class ReplaySource : public SampleSource {
 public:
  ReplaySource(std::vector<std::uint16_t> counts, int channels, std::uint16_t max_count, bool loop)
      : counts_(std::move(counts)), channels_(channels), max_count_(max_count), loop_(loop) {}
  bool Next(std::uint16_t* counts, std::uint8_t& flags) override {
    if (index_ == counts_.size()) {
      if (!loop_) return false;
      index_ = 0;
    }
    const std::uint16_t value = counts_[index_++];
    flags = board::kFlagReplayed;
    if (value == 0 || value == max_count_) flags |= board::kFlagClipped;
    // A single-channel recording feeds every channel the same samples.
    for (int c = 0; c < channels_; ++c) counts[c] = value;
    return true;
  }

 private:
  std::vector<std::uint16_t> counts_;
  int channels_;
  std::uint16_t max_count_;
  bool loop_;
  std::size_t index_ = 0;
};

SourceSetup MakeSynth(const SourceRequest& r) {
  SourceSetup setup;
  board::SynthSettings settings = board::LoadSynthSettings(r.scenario, r.rate_hz, r.channels);
  if (r.seed > 0) settings.seed = static_cast<std::uint64_t>(r.seed);
  setup.rate_hz = settings.sample_rate_hz;
  setup.channels = settings.channel_count;
  setup.adc_bits = settings.adc_bits;
  setup.seed = settings.seed;
  setup.source = std::make_unique<SynthSource>(settings, r.paced);
  spdlog::info("synthetic sEMG from {}: {} channel(s), {} Hz, {}-bit, seed {}, session {:.3f} s",
               r.scenario, setup.channels, setup.rate_hz, setup.adc_bits, setup.seed,
               board::SessionDuration(settings.phases));
  return setup;
}

SourceSetup MakeReplay(const SourceRequest& r) {
  SourceSetup setup;
  config::Scenario scenario;  // defaults when no scenario is given
  if (!r.scenario.empty()) config::LoadTextFile(r.scenario, scenario);
  board::AdcRecording recording = board::ReadAdcRecording(r.replay);
  setup.rate_hz = r.rate_hz > 0.0                  ? r.rate_hz
                  : recording.sample_rate_hz > 0.0 ? recording.sample_rate_hz
                                                   : scenario.emg().sample_rate_hz();
  setup.channels = r.channels > 0 ? r.channels : 1;
  setup.adc_bits =
      recording.adc_bits > 0 ? recording.adc_bits : static_cast<int>(scenario.emg().adc_bits());
  if (setup.adc_bits < 1 || setup.adc_bits > board::kMaxAdcBits) {
    throw board::RecordingError(r.replay + ": ADC bits " + std::to_string(setup.adc_bits) +
                                " outside 1..16");
  }
  const auto max_count = static_cast<std::uint16_t>((1u << setup.adc_bits) - 1u);
  for (std::size_t i = 0; i < recording.counts.size(); ++i) {
    if (recording.counts[i] > max_count) {
      throw board::RecordingError(r.replay + ": sample " + std::to_string(i) + " (" +
                                  std::to_string(recording.counts[i]) + ") does not fit " +
                                  std::to_string(setup.adc_bits) + " bits");
    }
  }
  if (!r.loop) setup.total_frames = recording.counts.size();
  spdlog::info("replaying {}: {} samples, {} Hz, {}-bit, {} channel(s){}", r.replay,
               recording.counts.size(), setup.rate_hz, setup.adc_bits, setup.channels,
               r.loop ? ", looped" : "");
  setup.source = std::make_unique<ReplaySource>(std::move(recording.counts), setup.channels,
                                                max_count, r.loop);
  return setup;
}

}  // namespace

SourceSetup MakeSource(const SourceRequest& request) {
  SourceSetup setup = request.replay.empty() ? MakeSynth(request) : MakeReplay(request);
  if (!(setup.rate_hz > 0.0) || setup.rate_hz > 20000.0) {
    throw config::ConfigError("sample rate " + std::to_string(setup.rate_hz) +
                              " Hz is outside (0, 20000]");
  }
  return setup;
}

}  // namespace tentacle::sim_emg
