// Where tentacle-sim-emg's samples come from: the scenario's synthetic sEMG (EmgSynth) or a
// replayed recording, built and checked before the simulator touches a pty, so a bad input
// leaves nothing behind (docs/acquisition-board.md).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

namespace tentacle::sim_emg {

class SampleSource {
 public:
  virtual ~SampleSource() = default;
  /// The next sample of every channel; false at the end of a recording.
  virtual bool Next(std::uint16_t* counts, std::uint8_t& flags) = 0;
  /// Under --paced: ends the current phase; returns the label of the one that starts.
  virtual std::string AdvancePhase() { return {}; }
};

/// What the command line asks for (the matching flags of tentacle-sim-emg).
struct SourceRequest {
  std::string scenario;  ///< scenario file; for a replay, only its emg defaults are used
  std::string replay;    ///< recording to replay instead of the synthetic signal
  double rate_hz = 0.0;  ///< 0: the scenario's or the recording's
  int channels = 0;      ///< 0: the scenario's (replay: 1)
  bool loop = false;
  bool paced = false;
  int seed = 0;  ///< 0: the scenario's
};

/// The source and the stream it makes.
struct SourceSetup {
  std::unique_ptr<SampleSource> source;
  double rate_hz = 0.0;
  int channels = 0;
  int adc_bits = 0;
  std::uint64_t seed = 0;                     ///< synthetic only
  std::optional<std::uint64_t> total_frames;  ///< a replay that does not loop
};

/// Builds the source, logging what it streams. Throws (config::ConfigError,
/// board::RecordingError) naming the file and what is wrong with it.
SourceSetup MakeSource(const SourceRequest& request);

}  // namespace tentacle::sim_emg
