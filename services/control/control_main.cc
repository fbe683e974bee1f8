// tentacle-control: calibration, activation and the velocity command. Each EMG envelope sample
// is mapped to an activation through the user's calibration profile, the velocity law turns it
// into a signed velocity (threshold, proportional map, direction, travel limits), and the command
// goes to actuation with the envelope's origin time, so the chain latency is measured from the
// EMG sample. Calibration requests (tentaclectl calibrate) run the rest and contraction phases on
// the same envelope stream, store the profile and use it from then on.
#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <mutex>

#include <spdlog/spdlog.h>

#include "tentacle/app/app.h"
#include "tentacle/calibration/activation_map.h"
#include "tentacle/calibration/calibrator.h"
#include "tentacle/calibration/calibrator_settings.h"
#include "tentacle/calibration/profile_store.h"
#include "tentacle/config/control_service.pb.h"
#include "tentacle/config/text_config.h"
#include "tentacle/control/velocity_law.h"
#include "tentacle/control/velocity_law_settings.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/writer.h"

namespace {

namespace msg = tentacle::msg;
namespace transport = tentacle::transport;
namespace calibration = tentacle::calibration;
namespace control = tentacle::control;

// ${NAME} -> the environment variable NAME (e.g. ${HOME}, or ${TENTACLE_RUN_DIR} set by the
// launcher); an unset variable is an error naming it.
std::string ExpandEnv(std::string path) {
  for (std::size_t start; (start = path.find("${")) != std::string::npos;) {
    const std::size_t end = path.find('}', start);
    if (end == std::string::npos) throw tentacle::config::ConfigError("profile_dir: unterminated ${");
    const std::string name = path.substr(start + 2, end - start - 2);
    const char* value = std::getenv(name.c_str());
    if (value == nullptr) {
      throw tentacle::config::ConfigError("profile_dir: ${" + name + "} is not set");
    }
    path.replace(start, end - start + 1, value);
  }
  return path;
}

std::string NowIso8601() {
  std::time_t now = std::time(nullptr);
  char buffer[32];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return buffer;
}

msg::Direction ToMsg(control::Direction d) {
  switch (d) {
    case control::Direction::kCoil: return msg::DIRECTION_COIL;
    case control::Direction::kUncoil: return msg::DIRECTION_UNCOIL;
    default: return msg::DIRECTION_NONE;
  }
}

class ControlService {
 public:
  ControlService(const tentacle::config::ControlServiceConfig& config, transport::Node& node)
      : config_(config),
        law_config_(control::VelocityLawConfigFromSettings(config.velocity_law())),
        law_(law_config_),
        calibrator_(calibration::CalibratorConfigFromSettings(config.calibrator())),
        store_(ExpandEnv(config.profile_dir())) {
    if (config.channels_size() > 0) {
      for (auto c : config.channels()) channels_.push_back(c);
    } else {
      channels_ = law_config_.mode == control::ChannelMode::kTwoChannel
                      ? std::vector<std::uint32_t>{0, 1}
                      : std::vector<std::uint32_t>{0};
    }
    const std::size_t needed = law_config_.mode == control::ChannelMode::kTwoChannel ? 2 : 1;
    if (channels_.size() != needed) {
      throw tentacle::config::ConfigError("channels: " + std::to_string(needed) +
                                          " channel(s) needed for the velocity_law mode");
    }
    maps_.resize(channels_.size());
    map_users_.resize(channels_.size());
    if (!config.user().empty()) {
      LoadUser(config.user());
    } else if (config.resume_last_user()) {
      const std::string last = store_.ActiveUser();
      if (!last.empty()) {
        spdlog::info("resuming {}, the user last in use ({})", last,
                     (store_.directory() / "active_user").string());
        LoadUser(last);
      }
    }

    command_writer_ = node.CreateWriter<msg::VelocityCommand>(transport::topic::kVelocityCommand);
    activation_writer_ = node.CreateWriter<msg::Activation>(transport::topic::kActivation);
    state_writer_ = node.CreateWriter<msg::CalibrationState>(transport::topic::kCalibrationState);
    motor_reader_ = node.CreateReader<msg::MotorState>(
        transport::topic::kMotorState, [this](const msg::MotorState& m, const transport::ReceiveInfo&) {
          std::lock_guard<std::mutex> lock(mutex_);
          rotation_deg_ = m.rotation_deg();
          motor_seen_ = true;
        });
    request_reader_ = node.CreateReader<msg::CalibrationRequest>(
        transport::topic::kCalibrationRequest,
        [this](const msg::CalibrationRequest& r, const transport::ReceiveInfo&) { OnRequest(r); });
    envelope_reader_ = node.CreateReader<msg::EmgEnvelope>(
        transport::topic::kEmgEnvelope,
        [this](const msg::EmgEnvelope& e, const transport::ReceiveInfo&) { OnEnvelope(e); });
    PublishState();
  }

 private:
  // Returns why some channel has no usable profile ("" when all have one).
  std::string LoadUser(const std::string& user) {
    std::string missing;
    for (std::size_t i = 0; i < channels_.size(); ++i) {
      try {
        auto profile = store_.Load(user, channels_[i]);
        maps_[i] = calibration::ActivationMap::FromProfile(profile);
        map_users_[i] = user;
        spdlog::info("loaded the profile of {} for channel {}: rest {:.1f}, reference {:.1f}",
                     user, channels_[i], profile.rest_level(), profile.reference_level());
      } catch (const std::exception& error) {
        maps_[i] = calibration::ActivationMap();
        map_users_[i].clear();
        spdlog::warn("no usable profile of {} for channel {} ({}); calibrate first", user,
                     channels_[i], error.what());
        if (missing.empty()) {
          missing = "no usable profile of " + user + " for channel " +
                    std::to_string(channels_[i]) + ": " + error.what();
        }
      }
    }
    user_ = user;
    return missing;
  }

  void OnRequest(const msg::CalibrationRequest& r) {
    std::lock_guard<std::mutex> lock(mutex_);
    switch (r.command()) {
      case msg::CALIBRATION_START: {
        calibration::CalibrationSession session;
        session.user = r.user().to_string();
        session.channel = r.channel();
        session.method = r.method() == msg::CALIBRATION_RVC ? calibration::Method::kRvc
                                                            : calibration::Method::kMvc;
        session.reference_activation =
            session.method == calibration::Method::kRvc
                ? static_cast<double>(r.reference_activation())
                : 1.0;
        session.rest_duration_s = r.rest_duration_s();
        session.contraction_duration_s = r.contraction_duration_s();
        session.date = NowIso8601();
        try {
          calibrator_.Start(session);
          reason_.clear();
          state_user_ = session.user;
          spdlog::info("calibration of {} (channel {}, {}) started: rest {} s, contraction {} s",
                       session.user, session.channel,
                       session.method == calibration::Method::kRvc ? "RVC" : "MVC",
                       session.rest_duration_s, session.contraction_duration_s);
        } catch (const std::exception& error) {
          reason_ = error.what();
          rejected_now_ = true;
          spdlog::warn("calibration request refused: {}", reason_);
        }
        break;
      }
      case msg::CALIBRATION_NEXT_PHASE:
        calibrator_.NextPhase();
        break;
      case msg::CALIBRATION_CANCEL:
        calibrator_.Cancel();
        spdlog::info("calibration cancelled; the previous profile stays in use");
        break;
      case msg::CALIBRATION_LOAD: {
        const std::string requested = r.user().to_string();
        if (calibrator_.phase() == calibration::Phase::kRest ||
            calibrator_.phase() == calibration::Phase::kContraction) {
          // Refused, not cancelling the operator's calibration: one answer about the requested
          // user, then the calibration's states go on.
          const std::string running = state_user_;
          spdlog::warn("request to load the profiles of {} refused: the calibration of {} is "
                       "running",
                       requested, running);
          state_user_ = requested;
          reason_ = "refused: the calibration of " + running + " is running";
          PublishStateLocked();
          state_user_ = running;
          reason_.clear();
          return;
        }
        // The answer is about the loaded user, not a calibration before it.
        calibrator_.Cancel();
        state_user_ = requested;
        reason_ = LoadUser(state_user_);
        break;
      }
    }
    PublishStateLocked();
  }

  void OnEnvelope(const msg::EmgEnvelope& e) {
    std::lock_guard<std::mutex> lock(mutex_);
    const double now_s = static_cast<double>(transport::MonotonicNs()) / 1e9;
    const auto phase_before = calibrator_.phase();
    if (phase_before == calibration::Phase::kRest ||
        phase_before == calibration::Phase::kContraction) {
      const std::uint32_t c = calibrator_.session().channel;
      if (c < e.channel_count()) calibrator_.Add(e.envelope()[c], e.saturated()[c]);
      if (calibrator_.phase() != phase_before) OnPhaseChange();
      if (now_s >= next_state_s_) {
        PublishStateLocked();
        next_state_s_ = now_s + config_.calibration_state_period_s();
      }
    }
    control::VelocityInput in;
    in.time_s = now_s;
    bool calibrated = true;
    for (std::size_t i = 0; i < channels_.size(); ++i) {
      const std::uint32_t c = channels_[i];
      const float env = c < e.channel_count() ? e.envelope()[c] : 0.0F;
      in.activation[i] = maps_[i].Map(env);
      calibrated = calibrated && maps_[i].calibrated();
    }
    // No motion while calibrating, and none before actuation reports where the tentacle is.
    const bool calibrating = calibrator_.phase() == calibration::Phase::kRest ||
                             calibrator_.phase() == calibration::Phase::kContraction;
    in.rotation_deg = motor_seen_ ? rotation_deg_ : 0.0;
    control::VelocityOutput out = law_.Update(in);
    const bool enable = calibrated && !calibrating && motor_seen_;
    command_.direction(ToMsg(out.direction));
    command_.velocity_rad_s(enable ? out.velocity_rad_s : 0.0F);
    command_.activation(out.activation);
    command_.enable(enable);
    command_writer_->Write(command_, e.header().origin_time_ns());

    activation_.channel_count(static_cast<std::uint8_t>(channels_.size()));
    for (std::size_t i = 0; i < channels_.size(); ++i) activation_.activation()[i] = in.activation[i];
    activation_.threshold(static_cast<float>(law_config_.intention.threshold));
    activation_.intention(out.intention);
    activation_.direction(ToMsg(out.direction));
    activation_.calibrated(calibrated);
    activation_writer_->Write(activation_, e.header().origin_time_ns());
  }

  void OnPhaseChange() {
    const auto phase = calibrator_.phase();
    if (phase == calibration::Phase::kContraction) {
      spdlog::info("rest level {:.1f} (spread {:.2f}); now contract", calibrator_.levels().rest_level,
                   calibrator_.levels().rest_spread);
    } else if (phase == calibration::Phase::kDone) {
      auto profile = calibrator_.Profile();
      try {
        const auto path = store_.Save(profile);
        for (std::size_t i = 0; i < channels_.size(); ++i) {
          if (channels_[i] == profile.channel()) {
            maps_[i] = calibration::ActivationMap::FromProfile(profile);
            map_users_[i] = profile.user();
          }
        }
        user_ = profile.user();
        spdlog::info("calibration of {} accepted: rest {:.1f}, reference {:.1f}; saved to {}",
                     profile.user(), profile.rest_level(), profile.reference_level(),
                     path.string());
      } catch (const std::exception& error) {
        reason_ = std::string("the profile could not be stored: ") + error.what();
        spdlog::error("{}", reason_);
        rejected_now_ = true;
      }
      PublishStateLocked();
    } else if (phase == calibration::Phase::kRejected) {
      reason_ = std::string(calibrator_.rejection_reason());
      spdlog::warn("calibration rejected: {}", reason_);
      PublishStateLocked();
    }
  }

  void PublishState() {
    std::lock_guard<std::mutex> lock(mutex_);
    PublishStateLocked();
  }

  void PublishStateLocked() {
    msg::CalibrationState s;
    switch (calibrator_.phase()) {
      case calibration::Phase::kIdle: s.phase(rejected_now_ ? msg::PHASE_REJECTED : msg::PHASE_IDLE); break;
      case calibration::Phase::kRest: s.phase(msg::PHASE_REST); break;
      case calibration::Phase::kContraction: s.phase(msg::PHASE_CONTRACTION); break;
      case calibration::Phase::kDone: s.phase(rejected_now_ ? msg::PHASE_REJECTED : msg::PHASE_DONE); break;
      case calibration::Phase::kRejected: s.phase(msg::PHASE_REJECTED); break;
    }
    rejected_now_ = false;
    const auto& session = calibrator_.session();
    s.method(session.method == calibration::Method::kRvc ? msg::CALIBRATION_RVC
                                                         : msg::CALIBRATION_MVC);
    s.user(state_user_.empty() ? user_ : state_user_);
    s.channel(static_cast<std::uint8_t>(session.channel));
    s.phase_remaining_s(static_cast<float>(calibrator_.phase_remaining_s()));
    s.rest_level(static_cast<float>(calibrator_.levels().rest_level));
    s.reference_level(static_cast<float>(calibrator_.levels().reference_level));
    s.reason(reason_.substr(0, 255));
    // Ready: every channel has a usable profile, all of the user the state is about (not one
    // channel of a newly calibrated user and the other of the one before).
    const std::string& about = state_user_.empty() ? user_ : state_user_;
    bool ready = true;
    for (std::size_t i = 0; i < maps_.size(); ++i) {
      ready = ready && maps_[i].calibrated() && map_users_[i] == about;
    }
    s.ready(ready);
    if (ready && config_.resume_last_user() && about != remembered_user_) {
      try {
        store_.RememberActiveUser(about);
        remembered_user_ = about;
      } catch (const std::exception& error) {
        spdlog::warn("cannot record {} as the user in use: {}", about, error.what());
        remembered_user_ = about;  // said once
      }
    }
    state_writer_->Write(s);
  }

  tentacle::config::ControlServiceConfig config_;
  control::VelocityLawConfig law_config_;
  control::VelocityLaw law_;
  calibration::Calibrator calibrator_;
  calibration::ProfileStore store_;
  std::vector<std::uint32_t> channels_;
  std::vector<calibration::ActivationMap> maps_;
  std::vector<std::string> map_users_;  // whose profile each of maps_ is
  std::string state_user_;  // whom the published state is about: last calibration or LOAD
  std::string remembered_user_;  // recorded in profile_dir/active_user
  std::string user_;
  std::string reason_;
  bool rejected_now_ = false;
  double next_state_s_ = 0.0;
  std::mutex mutex_;
  double rotation_deg_ = 0.0;
  bool motor_seen_ = false;
  msg::VelocityCommand command_;
  msg::Activation activation_;
  std::unique_ptr<transport::Writer<msg::VelocityCommand>> command_writer_;
  std::unique_ptr<transport::Writer<msg::Activation>> activation_writer_;
  std::unique_ptr<transport::Writer<msg::CalibrationState>> state_writer_;
  std::unique_ptr<transport::Reader<msg::MotorState>> motor_reader_;
  std::unique_ptr<transport::Reader<msg::CalibrationRequest>> request_reader_;
  std::unique_ptr<transport::Reader<msg::EmgEnvelope>> envelope_reader_;
};

}  // namespace

int main(int argc, char** argv) {
  tentacle::app::App app("tentacle-control",
                         "Calibration, activation and the velocity command from the EMG envelope.");
  // The activation path runs in Fast DDS's listener of the envelope (docs/realtime.md).
  app.UseRealtime(65, /*has_loop=*/false);
  if (auto code = app.Parse(argc, argv)) return *code;
  tentacle::config::ControlServiceConfig config;
  try {
    if (!app.config_path().empty()) tentacle::config::LoadTextFile(app.config_path(), config);
    tentacle::config::RequireInRange(config.calibration_state_period_s(),
                                     "calibration_state_period_s", 0, 60);
  } catch (const std::exception& error) {
    spdlog::error("{}", tentacle::config::InFile(app.config_path(), error.what()));
    return 2;
  }
  try {
    transport::Node node(app.NodeOptions());
    ControlService service(config, node);
    spdlog::info("control running on domain {}", node.domain_id());
    while (!app.WaitFor(std::chrono::milliseconds(200))) {
    }
  } catch (const tentacle::config::ConfigError& error) {
    spdlog::error("{}", error.what());
    return 2;
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return 1;
  }
  return 0;
}
