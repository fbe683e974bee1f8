// tentacle-demo-envelope: a stand-in for tentacle-sensing that publishes an EMG envelope at
// 1 kHz without any board: rest level, then a step to an active level after --start-s. It takes
// the name "sensing" by default, to show (and test) that a service can be replaced by another
// process that speaks the same topics.
#include <thread>

#include <spdlog/spdlog.h>

#include "tentacle/app/app.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/writer.h"

int main(int argc, char** argv) {
  tentacle::app::App app("tentacle-demo-envelope",
                         "Publishes a scripted EMG envelope (a stand-in for tentacle-sensing).");
  double rest = 3.0, level = 70.0, start_s = 2.0, rate_hz = 1000.0;
  int channels = 1;
  app.flags().AddDouble("rest", "envelope before --start-s, ADC counts", &rest);
  app.flags().AddDouble("level", "envelope from --start-s on, ADC counts", &level);
  app.flags().AddDouble("start-s", "seconds of rest before the step", &start_s);
  app.flags().AddDouble("rate", "samples per second, Hz", &rate_hz);
  app.flags().AddInt("channels", "channels; the step is on channel 0", &channels);
  app.UseRealtime(70, /*has_loop=*/true);  // as the service it stands in for
  if (auto code = app.Parse(argc, argv)) return *code;
  if (channels < 1 || channels > 16 || !(rate_hz > 0 && rate_hz <= 10000)) {
    spdlog::error("--channels must be 1..16 and --rate in (0, 10000]");
    return 2;
  }
  try {
    auto options = app.NodeOptions();
    if (options.name == "demo-envelope") options.name = "sensing";
    tentacle::transport::Node node(options);
    auto writer =
        node.CreateWriter<tentacle::msg::EmgEnvelope>(tentacle::transport::topic::kEmgEnvelope);
    tentacle::msg::EmgEnvelope envelope;
    envelope.sample_rate_hz(static_cast<std::uint16_t>(rate_hz));
    envelope.channel_count(static_cast<std::uint8_t>(channels));
    spdlog::info("publishing the envelope as '{}': {} counts, then {} after {} s", node.name(),
                 rest, level, start_s);
    const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / rate_hz));
    const auto start = std::chrono::steady_clock::now();
    auto next = start;
    app.EnterLoopRealtime("envelope loop");
    while (!app.StopRequested()) {
      const double t = std::chrono::duration<double>(next - start).count();
      for (int c = 0; c < channels; ++c) {
        envelope.envelope()[static_cast<std::size_t>(c)] =
            static_cast<float>(c == 0 && t >= start_s ? level : rest);
      }
      writer->Write(envelope);
      next += period;
      std::this_thread::sleep_until(next);
    }
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return 1;
  }
  return 0;
}
