// tentacle-demo-envelope: a stand-in for tentacle-sensing that publishes an EMG envelope at
// 1 kHz without any board: rest level, then a step to an active level after --start-s. It takes
// the name "sensing" by default, to show (and test) that a service can be replaced by another
// process that speaks the same topics.
#include <thread>

#include <spdlog/spdlog.h>

#include "tentacle/app/service.h"
#include "tentacle/translate/emg.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/writer.h"

namespace {

struct EnvelopeOptions {
  double rest = 3.0, level = 70.0, start_s = 2.0, rate_hz = 1000.0;
  int channels = 1;
};

class EnvelopeStandIn {
 public:
  EnvelopeStandIn(tentacle::app::App& app, tentacle::transport::Node& node,
                  const EnvelopeOptions& o)
      : app_(app), options_(o) {
    writer_ =
        node.CreateWriter<tentacle::msg::EmgEnvelope>(tentacle::transport::topic::kEmgEnvelope);
    envelope_.sample_rate_hz = static_cast<std::uint16_t>(o.rate_hz);
    envelope_.channel_count = static_cast<std::size_t>(o.channels);
    spdlog::info("publishing the envelope as '{}': {} counts, then {} after {} s", node.name(),
                 o.rest, o.level, o.start_s);
  }

  void Run() {
    const EnvelopeOptions& o = options_;
    const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / o.rate_hz));
    const auto start = std::chrono::steady_clock::now();
    auto next = start;
    app_.EnterLoopRealtime("envelope loop");
    while (!app_.StopRequested()) {
      const double t = std::chrono::duration<double>(next - start).count();
      for (int c = 0; c < o.channels; ++c) {
        envelope_.envelope[static_cast<std::size_t>(c)] =
            static_cast<float>(c == 0 && t >= o.start_s ? o.level : o.rest);
      }
      tentacle::translate::ToMsg(envelope_, message_);
      writer_->Write(message_);
      next += period;
      std::this_thread::sleep_until(next);
    }
  }

 private:
  tentacle::app::App& app_;
  const EnvelopeOptions options_;
  tentacle::translate::EmgEnvelope envelope_;
  tentacle::msg::EmgEnvelope message_;
  std::unique_ptr<tentacle::transport::Writer<tentacle::msg::EmgEnvelope>> writer_;
};

}  // namespace

int main(int argc, char** argv) {
  tentacle::app::App app("tentacle-demo-envelope",
                         "Publishes a scripted EMG envelope (a stand-in for tentacle-sensing).");
  EnvelopeOptions o;
  app.flags().AddDouble("rest", "envelope before --start-s, ADC counts", &o.rest);
  app.flags().AddDouble("level", "envelope from --start-s on, ADC counts", &o.level);
  app.flags().AddDouble("start-s", "seconds of rest before the step", &o.start_s);
  app.flags().AddDouble("rate", "samples per second, Hz", &o.rate_hz);
  app.flags().AddInt("channels", "channels; the step is on channel 0", &o.channels);
  app.UseRealtime(70, /*has_loop=*/true);  // as the service it stands in for
  app.set_default_node_name("sensing");
  return tentacle::app::RunServiceWithoutConfig<EnvelopeStandIn>(
      app, argc, argv,
      [&] {
        return o.channels < 1 || o.channels > 16 || !(o.rate_hz > 0 && o.rate_hz <= 10000)
                   ? std::string("--channels must be 1..16 and --rate in (0, 10000]")
                   : std::string();
      },
      o);
}
