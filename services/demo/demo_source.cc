// tentacle-demo-source: a stand-in acquisition stage for the transport demo. Publishes raw EMG
// frames at a fixed rate (1 kHz default) on tentacle/emg/raw, with a seeded synthetic signal:
// a DC offset, noise and periodic contraction bursts. Until tentacle-sensing exists, this is
// what drives the demo and the transport's multi-process tests.
#include <cmath>
#include <random>
#include <thread>

#include <spdlog/spdlog.h>

#include "tentacle/app/app.h"
#include "tentacle/transport/writer.h"

int main(int argc, char** argv) {
  tentacle::app::App app("tentacle-demo-source",
                         "Publishes synthetic raw EMG frames on tentacle/emg/raw.");
  double rate_hz = 1000.0;
  int channels = 1;
  int seed = 1;
  double duration_s = 0.0;
  app.flags().AddDouble("rate", "frames per second, Hz", &rate_hz);
  app.flags().AddInt("channels", "EMG channels per frame, 1..16", &channels);
  app.flags().AddInt("seed", "seed of the synthetic signal", &seed);
  app.flags().AddDouble("duration", "stop after this many seconds (0: run until stopped)",
                        &duration_s);
  app.UseRealtime(70, /*has_loop=*/true);  // as the service it stands in for
  if (auto code = app.Parse(argc, argv)) return *code;
  if (rate_hz <= 0 || rate_hz > 20000) {
    spdlog::error("--rate {} is outside (0, 20000] Hz", rate_hz);
    return 2;
  }
  if (channels < 1 || channels > 16) {
    spdlog::error("--channels {} is outside 1..16", channels);
    return 2;
  }

  try {
    tentacle::transport::Node node(app.NodeOptions());
    auto writer = node.CreateWriter<tentacle::msg::EmgFrame>(tentacle::transport::topic::kEmgRaw);
    spdlog::info("publishing {} channel(s) at {} Hz on domain {} ({})", channels, rate_hz,
                 node.domain_id(), tentacle::transport::TransportName(node.transport()));

    std::mt19937 rng(static_cast<std::uint32_t>(seed));
    std::normal_distribution<double> noise(0.0, 1.0);
    tentacle::msg::EmgFrame frame;
    frame.sample_rate_hz(static_cast<std::uint16_t>(std::lround(rate_hz)));
    frame.channel_count(static_cast<std::uint8_t>(channels));
    frame.samples_per_channel(1);
    frame.adc_bits(12);

    const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / rate_hz));
    const auto start = std::chrono::steady_clock::now();
    auto next = start;
    std::uint32_t board_sequence = 0;
    app.EnterLoopRealtime("publisher");
    while (!app.StopRequested()) {
      const double t = std::chrono::duration<double>(next - start).count();
      if (duration_s > 0 && t >= duration_s) break;
      // A 2 s contraction every 6 s: the noise amplitude follows the activation.
      const double phase = std::fmod(t, 6.0);
      const double activation = (phase > 2.0 && phase < 4.0) ? 0.8 : 0.05;
      for (int c = 0; c < channels; ++c) {
        double value = 2048.0 + 400.0 * activation * noise(rng) + 3.0 * noise(rng);
        frame.samples_raw()[static_cast<std::size_t>(c)] =
            static_cast<std::uint16_t>(std::clamp(value, 0.0, 4095.0));
      }
      frame.board_sequence(++board_sequence);
      writer->Write(frame);
      next += period;
      std::this_thread::sleep_until(next);
      // After a stall (e.g. SIGSTOP) resume the cadence instead of bursting to catch up.
      const auto now = std::chrono::steady_clock::now();
      if (now > next + 10 * period) next = now;
    }
    spdlog::info("stopping after {} frames", board_sequence);
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return 1;
  }
  return 0;
}
