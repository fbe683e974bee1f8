// tentacle-demo-relay: a stand-in processing stage for the transport demo. Subscribes to raw EMG
// frames, rectifies and smooths them into an activation, and publishes it on
// tentacle/control/activation with the frame's origin time, so the monitor shows a two-hop chain
// latency. Replaced by tentacle-sensing and tentacle-control in the full rig.
#include <cmath>

#include <spdlog/spdlog.h>

#include "tentacle/app/service.h"
#include "tentacle/translate/activation.h"
#include "tentacle/translate/emg.h"
#include "tentacle/transport/writer.h"

namespace {

class Relay {
 public:
  Relay(tentacle::app::App&, tentacle::transport::Node& node) {
    writer_ = node.CreateWriter<tentacle::msg::Activation>(tentacle::transport::topic::kActivation);
    activation_.channel_count = 1;
    activation_.threshold = 0.3F;
    activation_.calibrated = false;
    reader_ = node.CreateReader<tentacle::msg::EmgFrame>(
        tentacle::transport::topic::kEmgRaw,
        [this](const tentacle::msg::EmgFrame& frame, const tentacle::transport::ReceiveInfo&) {
          OnFrame(frame);
        });
    spdlog::info("relaying on domain {}", node.domain_id());
  }
  ~Relay() {
    reader_.reset();  // no callback into a half-destroyed relay
    writer_.reset();
  }

 private:
  void OnFrame(const tentacle::msg::EmgFrame& frame) {
    // One-pole smoothing of the rectified, centred sample (time constant ~ 50 samples).
    const tentacle::translate::EmgFrame plain = tentacle::translate::FromMsg(frame);
    const double centred = static_cast<double>(plain.samples_raw[0]) - 2048.0;
    envelope_ += (std::fabs(centred) - envelope_) / 50.0;
    const float level = static_cast<float>(std::min(1.0, envelope_ / 320.0));
    activation_.activation[0] = level;
    activation_.intention = level > activation_.threshold;
    activation_.direction = activation_.intention ? tentacle::control::Direction::kCoil
                                                  : tentacle::control::Direction::kNone;
    tentacle::translate::ToMsg(activation_, message_);
    writer_->Write(message_, frame.header().origin_time_ns());
  }

  tentacle::translate::Activation activation_;
  tentacle::msg::Activation message_;
  double envelope_ = 0.0;
  std::unique_ptr<tentacle::transport::Writer<tentacle::msg::Activation>> writer_;
  std::unique_ptr<tentacle::transport::Reader<tentacle::msg::EmgFrame>> reader_;
};

}  // namespace

int main(int argc, char** argv) {
  tentacle::app::App app("tentacle-demo-relay",
                         "Turns tentacle/emg/raw into tentacle/control/activation.");
  app.UseRealtime(65, /*has_loop=*/false);  // as the service it stands in for
  return tentacle::app::RunServiceWithoutConfig<Relay>(app, argc, argv, {});
}
