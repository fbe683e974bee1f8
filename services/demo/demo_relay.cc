// tentacle-demo-relay: a stand-in processing stage for the transport demo. Subscribes to raw EMG
// frames, rectifies and smooths them into an activation, and publishes it on
// tentacle/control/activation with the frame's origin time, so the monitor shows a two-hop chain
// latency. Replaced by tentacle-sensing and tentacle-control in the full rig.
#include <atomic>
#include <cmath>

#include <spdlog/spdlog.h>

#include "tentacle/app/app.h"
#include "tentacle/transport/writer.h"

int main(int argc, char** argv) {
  tentacle::app::App app("tentacle-demo-relay",
                         "Turns tentacle/emg/raw into tentacle/control/activation.");
  app.UseRealtime(65, /*has_loop=*/false);  // as the service it stands in for
  if (auto code = app.Parse(argc, argv)) return *code;
  try {
    tentacle::transport::Node node(app.NodeOptions());
    auto writer =
        node.CreateWriter<tentacle::msg::Activation>(tentacle::transport::topic::kActivation);
    tentacle::msg::Activation activation;
    activation.channel_count(1);
    activation.threshold(0.3F);
    activation.calibrated(false);
    double envelope = 0.0;
    auto reader = node.CreateReader<tentacle::msg::EmgFrame>(
        tentacle::transport::topic::kEmgRaw,
        [&](const tentacle::msg::EmgFrame& frame, const tentacle::transport::ReceiveInfo&) {
          // One-pole smoothing of the rectified, centred sample (time constant ~ 50 samples).
          const double centred = static_cast<double>(frame.samples_raw()[0]) - 2048.0;
          envelope += (std::fabs(centred) - envelope) / 50.0;
          const float level = static_cast<float>(std::min(1.0, envelope / 320.0));
          activation.activation()[0] = level;
          activation.intention(level > activation.threshold());
          activation.direction(activation.intention() ? tentacle::msg::DIRECTION_COIL
                                                      : tentacle::msg::DIRECTION_NONE);
          writer->Write(activation, frame.header().origin_time_ns());
        });
    spdlog::info("relaying on domain {}", node.domain_id());
    while (!app.WaitFor(std::chrono::milliseconds(200))) {
    }
    reader.reset();
    writer.reset();
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return 1;
  }
  return 0;
}
