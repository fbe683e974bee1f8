// tentacle-demo-source: a stand-in acquisition stage for the transport demo. Publishes raw EMG
// frames at a fixed rate (1 kHz default) on tentacle/emg/raw, with a seeded synthetic signal:
// a DC offset, noise and periodic contraction bursts. Until tentacle-sensing exists, this is
// what drives the demo and the transport's multi-process tests.
#include <cmath>
#include <random>
#include <thread>

#include <spdlog/spdlog.h>

#include "tentacle/app/service.h"
#include "tentacle/translate/emg.h"
#include "tentacle/transport/writer.h"

namespace {

struct SourceOptions {
  double rate_hz = 1000.0;
  int channels = 1;
  int seed = 1;
  double duration_s = 0.0;
};

class Source {
 public:
  Source(tentacle::app::App& app, tentacle::transport::Node& node, const SourceOptions& o)
      : app_(app), options_(o) {
    writer_ = node.CreateWriter<tentacle::msg::EmgFrame>(tentacle::transport::topic::kEmgRaw);
    spdlog::info("publishing {} channel(s) at {} Hz on domain {} ({})", o.channels, o.rate_hz,
                 node.domain_id(), tentacle::transport::TransportName(node.transport()));
  }

  void Run() {
    const SourceOptions& o = options_;
    std::mt19937 rng(static_cast<std::uint32_t>(o.seed));
    std::normal_distribution<double> noise(0.0, 1.0);
    tentacle::translate::EmgFrame frame;
    frame.sample_rate_hz = static_cast<std::uint16_t>(std::lround(o.rate_hz));
    frame.channel_count = static_cast<std::size_t>(o.channels);
    frame.samples_per_channel = 1;
    frame.adc_bits = 12;
    tentacle::msg::EmgFrame message;

    const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / o.rate_hz));
    const auto start = std::chrono::steady_clock::now();
    auto next = start;
    std::uint32_t board_sequence = 0;
    app_.EnterLoopRealtime("publisher");
    while (!app_.StopRequested()) {
      const double t = std::chrono::duration<double>(next - start).count();
      if (o.duration_s > 0 && t >= o.duration_s) break;
      // A 2 s contraction every 6 s: the noise amplitude follows the activation.
      const double phase = std::fmod(t, 6.0);
      const double activation = (phase > 2.0 && phase < 4.0) ? 0.8 : 0.05;
      for (int c = 0; c < o.channels; ++c) {
        double value = 2048.0 + 400.0 * activation * noise(rng) + 3.0 * noise(rng);
        frame.samples_raw[static_cast<std::size_t>(c)] =
            static_cast<std::uint16_t>(std::clamp(value, 0.0, 4095.0));
      }
      frame.board_sequence = ++board_sequence;
      tentacle::translate::ToMsg(frame, message);
      writer_->Write(message);
      next += period;
      std::this_thread::sleep_until(next);
      // After a stall (e.g. SIGSTOP) resume the cadence instead of bursting to catch up.
      const auto now = std::chrono::steady_clock::now();
      if (now > next + 10 * period) next = now;
    }
    spdlog::info("stopping after {} frames", board_sequence);
  }

 private:
  tentacle::app::App& app_;
  const SourceOptions options_;
  std::unique_ptr<tentacle::transport::Writer<tentacle::msg::EmgFrame>> writer_;
};

}  // namespace

int main(int argc, char** argv) {
  tentacle::app::App app("tentacle-demo-source",
                         "Publishes synthetic raw EMG frames on tentacle/emg/raw.");
  SourceOptions o;
  app.flags().AddDouble("rate", "frames per second, Hz", &o.rate_hz);
  app.flags().AddInt("channels", "EMG channels per frame, 1..16", &o.channels);
  app.flags().AddInt("seed", "seed of the synthetic signal", &o.seed);
  app.flags().AddDouble("duration", "stop after this many seconds (0: run until stopped)",
                        &o.duration_s);
  app.UseRealtime(70, /*has_loop=*/true);  // as the service it stands in for
  return tentacle::app::RunServiceWithoutConfig<Source>(
      app, argc, argv,
      [&] {
        if (o.rate_hz <= 0 || o.rate_hz > 20000) {
          return fmt::format("--rate {} is outside (0, 20000] Hz", o.rate_hz);
        }
        if (o.channels < 1 || o.channels > 16) {
          return fmt::format("--channels {} is outside 1..16", o.channels);
        }
        return std::string();
      },
      o);
}
