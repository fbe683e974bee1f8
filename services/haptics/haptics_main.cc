// tentacle-haptics: the cumulative vibrotactile feedback. The coiling servo's rotation gives the
// zone (three zones of 200 degrees, hysteresis at the borders, an onset pulse when a tactor
// starts); the pattern goes to the tactor band over its serial protocol, with heartbeats; the
// band's acknowledgements are published as the tactor state, and the kinematic model turns the
// rotation into the tentacle's shape for live views.
//
// Lifecycle: UNCONNECTED (band port closed; retried every reconnect_period_s) -> CONNECTED.
// Safety: without motor state for motor_timeout_s, every tactor goes off; the band itself turns
// everything off when this process stops sending heartbeats.
#include <cmath>
#include <mutex>
#include <optional>
#include <thread>

#include <spdlog/spdlog.h>

#include "tentacle/app/realtime.h"
#include "tentacle/app/service.h"
#include "tentacle/band/driver.h"
#include "tentacle/config/haptics_service.pb.h"
#include "tentacle/config/text_config.h"
#include "tentacle/geometry/shape.h"
#include "tentacle/haptics/zones.h"
#include "tentacle/haptics/zones_settings.h"
#include "tentacle/translate/motor_state.h"
#include "tentacle/translate/tactor.h"
#include "tentacle/translate/tentacle_state.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/writer.h"

namespace {

namespace msg = tentacle::msg;
namespace transport = tentacle::transport;
using tentacle::actuation::StopReason;

double MonoS() { return static_cast<double>(transport::MonotonicNs()) / 1e9; }

class HapticsService {
 public:
  HapticsService(tentacle::app::App& app, const tentacle::config::HapticsServiceConfig& config,
                 transport::Node& node)
      : app_(app),
        node_(node),
        config_(config),
        zones_(tentacle::haptics::ZonesConfigFromSettings(config.zones())),
        shape_model_(tentacle::geometry::ComputeDesign(tentacle::geometry::DesignParams{})),
        points_(std::clamp<int>(static_cast<int>(config.shape_points()), 2, 64), 2) {
    command_writer_ = node.CreateWriter<msg::TactorCommand>(transport::topic::kTactorCommand);
    state_writer_ = node.CreateWriter<msg::TactorState>(transport::topic::kTactorState);
    tentacle_writer_ = node.CreateWriter<msg::TentacleState>(transport::topic::kTentacleState);
    motor_reader_ = node.CreateReader<msg::MotorState>(
        transport::topic::kMotorState,
        [this](const msg::MotorState& m, const transport::ReceiveInfo&) {
          const tentacle::actuation::MotorSample motor = tentacle::translate::FromMsg(m);
          if (motor.motor_id != config_.coil_motor_id()) return;
          std::lock_guard<std::mutex> lock(mutex_);
          rotation_deg_ = motor.rotation_deg;
          motor_time_s_ = MonoS();
          stop_reason_ = motor.stop_reason;
        });
  }

  void Run() {
    app_.EnterLoopRealtime("band update");
    const auto period =
        std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / config_.update_rate_hz()));
    auto next = std::chrono::steady_clock::now();
    double next_connect_s = 0.0;
    while (!app_.StopRequested()) {
      const double now_s = MonoS();
      if (!band_ && now_s >= next_connect_s) Connect(now_s, next_connect_s);
      if (published_connected_ != band_.has_value()) {
        published_connected_ = band_.has_value();
        node_.SetLifecycle(published_connected_ ? "CONNECTED" : "UNCONNECTED");
      }
      double rotation = 0.0;
      bool fresh = false;
      StopReason stop_reason = StopReason::kNone;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        rotation = rotation_deg_;
        fresh = motor_time_s_ > 0 && now_s - motor_time_s_ <= config_.motor_timeout_s();
        stop_reason = stop_reason_;
      }
      tentacle::haptics::ZoneOutput out = zones_.Update(now_s, fresh ? rotation : 0.0);
      if (!fresh) {
        zones_.Reset();
        out = tentacle::haptics::ZoneOutput{};
        out.tactor_count = zones_.config().tactor_count;
      }
      Command(out);
      PublishTentacle(rotation, out, stop_reason);
      next += period;
      std::this_thread::sleep_until(next);
      if (std::chrono::steady_clock::now() > next + 10 * period)
        next = std::chrono::steady_clock::now();
    }
    if (band_) band_->Stop();  // all off
    spdlog::info("tactors off; stopped");
  }

 private:
  void Connect(double now_s, double& next_connect_s) {
    try {
      tentacle::band::DriverConfig driver;
      driver.device = config_.device();
      driver.baud = static_cast<int>(config_.baud());
      driver.tactor_count = zones_.config().tactor_count;
      tentacle::app::LowerSerialLatency(config_.device());
      band_.emplace(driver);
      spdlog::info("CONNECTED to the tactor band on {} ({} tactors, heartbeat timeout {} ms)",
                   config_.device(), band_->info().tactor_count,
                   band_->info().heartbeat_timeout_ms);
      last_error_.clear();
    } catch (const std::exception& error) {
      if (last_error_ != error.what()) spdlog::error("tactor band: {}", error.what());
      last_error_ = error.what();
      band_.reset();
      next_connect_s = now_s + config_.reconnect_period_s();
    }
  }

  void Command(const tentacle::haptics::ZoneOutput& out) {
    std::array<std::uint8_t, tentacle::band::kMaxTactors> levels{};
    bool changed = false;
    for (std::size_t i = 0; i < out.tactor_count && i < levels.size(); ++i) {
      levels[i] =
          static_cast<std::uint8_t>(std::lround(std::clamp(out.intensity[i], 0.0F, 1.0F) * 255));
      changed = changed || levels[i] != last_levels_[i];
    }
    tentacle::translate::TactorCommand command;
    command.tactor_count = out.tactor_count;
    std::copy_n(out.intensity.begin(), std::min(out.intensity.size(), command.intensity.size()),
                command.intensity.begin());
    command.zone = static_cast<std::uint8_t>(out.zone);
    command.onset_pulse = out.onset_active;
    tentacle::translate::ToMsg(command, command_);
    command_writer_->Write(command_);
    if (!band_) return;
    try {
      const tentacle::band::BandState* state = nullptr;
      if (changed || last_sent_s_ < 0) {
        state = &band_->Set(levels.data(), out.tactor_count);
        last_levels_ = levels;
        last_sent_s_ = MonoS();
      } else if (band_->HeartbeatIfDue()) {
        state = &band_->state();
      }
      if (state != nullptr || MonoS() - last_state_s_ > 0.1) PublishState(band_->state(), true);
    } catch (const std::exception& error) {
      spdlog::error("tactor band: {}; reconnecting", error.what());
      band_.reset();
      last_sent_s_ = -1;
      PublishState(tentacle::band::BandState{}, false);
    }
  }

  void PublishState(const tentacle::band::BandState& s, bool connected) {
    tentacle::translate::TactorState state;
    state.tactor_count = s.tactor_count;
    for (std::size_t i = 0; i < s.tactor_count && i < state.intensity.size(); ++i) {
      state.intensity[i] = static_cast<float>(s.intensity[i]) / 255.0F;
    }
    state.band_connected = connected;
    state.last_ack_time_ns = s.ack_realtime_ns;
    tentacle::translate::ToMsg(state, tactor_state_);
    state_writer_->Write(tactor_state_);
    last_state_s_ = MonoS();
  }

  void PublishTentacle(double rotation_deg, const tentacle::haptics::ZoneOutput& out,
                       StopReason stop_reason) {
    const double rotation = std::max(0.0, rotation_deg);
    shape_model_.ComputeShape(rotation, points_);
    const auto& design = shape_model_.design();
    tentacle::translate::TentacleState state;
    state.motor_rotation_deg = rotation_deg;
    state.zone = static_cast<std::uint8_t>(out.zone);
    state.zone_count = static_cast<std::uint8_t>(out.tactor_count);
    state.at_max_coiling =
        stop_reason == StopReason::kMaxCoiling || rotation_deg >= design.max_motor_rotation_deg;
    state.at_full_extension = stop_reason == StopReason::kFullExtension || rotation_deg <= 1.0;
    state.cable_pull_mm = shape_model_.CableDifferenceMm(rotation) / 2.0;
    const Eigen::Index n = points_.rows();
    state.tip_x_mm = points_(n - 1, 0);
    state.tip_y_mm = points_(n - 1, 1);
    state.point_count = static_cast<std::size_t>(n);
    for (std::size_t i = 0; i < state.point_count && i < state.x_mm.size(); ++i) {
      state.x_mm[i] = static_cast<float>(points_(static_cast<Eigen::Index>(i), 0));
      state.y_mm[i] = static_cast<float>(points_(static_cast<Eigen::Index>(i), 1));
    }
    tentacle::translate::ToMsg(state, tentacle_);
    tentacle_writer_->Write(tentacle_);
  }

  tentacle::app::App& app_;
  transport::Node& node_;
  std::optional<bool> published_connected_;  // the lifecycle the node reports
  tentacle::config::HapticsServiceConfig config_;
  tentacle::haptics::Zones zones_;
  tentacle::geometry::ShapeModel shape_model_;
  tentacle::geometry::ShapePoints points_;
  std::optional<tentacle::band::Driver> band_;
  std::string last_error_;
  std::array<std::uint8_t, tentacle::band::kMaxTactors> last_levels_{};
  double last_sent_s_ = -1.0;
  double last_state_s_ = 0.0;
  std::mutex mutex_;
  double rotation_deg_ = 0.0;
  double motor_time_s_ = 0.0;
  StopReason stop_reason_ = StopReason::kNone;
  msg::TactorCommand command_;
  msg::TactorState tactor_state_;
  msg::TentacleState tentacle_;
  std::unique_ptr<transport::Writer<msg::TactorCommand>> command_writer_;
  std::unique_ptr<transport::Writer<msg::TactorState>> state_writer_;
  std::unique_ptr<transport::Writer<msg::TentacleState>> tentacle_writer_;
  std::unique_ptr<transport::Reader<msg::MotorState>> motor_reader_;
};

}  // namespace

int main(int argc, char** argv) {
  tentacle::app::App app("tentacle-haptics",
                         "Cumulative vibrotactile feedback from the tentacle's coiling zone.");
  std::string device;
  app.flags().AddString("device", "serial port of the device (overrides the config's device)",
                        &device);
  app.UseRealtime(55, /*has_loop=*/true);  // docs/realtime.md
  return tentacle::app::RunService<HapticsService, tentacle::config::HapticsServiceConfig>(
      app, argc, argv, [&](tentacle::config::HapticsServiceConfig& config) {
        if (!device.empty()) config.set_device(device);
        tentacle::haptics::ZonesConfigFromSettings(config.zones());
        tentacle::config::RequireInRange(config.update_rate_hz(), "update_rate_hz", 0, 1000);
        tentacle::config::RequireInRange(config.reconnect_period_s(), "reconnect_period_s", 0,
                                         3600);
        tentacle::config::RequireInRange(config.motor_timeout_s(), "motor_timeout_s", 0, 60);
      });
}
