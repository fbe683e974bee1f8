// Users, profiles and calibrations of tentacle-control (calibration_coordinator.h).
#include "tentacle/calibration/calibration_coordinator.h"

#include <cstdlib>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "tentacle/calibration/calibrator_settings.h"
#include "tentacle/config/text_config.h"

namespace tentacle::calibration {
namespace {

bool Running(Phase phase) { return phase == Phase::kRest || phase == Phase::kContraction; }

}  // namespace

std::string ExpandEnvironment(std::string path, const std::string& field) {
  for (std::size_t start; (start = path.find("${")) != std::string::npos;) {
    const std::size_t end = path.find('}', start);
    if (end == std::string::npos) throw config::ConfigError(field + ": unterminated ${");
    const std::string name = path.substr(start + 2, end - start - 2);
    const char* value = std::getenv(name.c_str());
    if (value == nullptr) throw config::ConfigError(field + ": ${" + name + "} is not set");
    path.replace(start, end - start + 1, value);
  }
  return path;
}

CoordinatorConfig CoordinatorConfigFromSettings(const config::ControlServiceConfig& settings,
                                                std::size_t inputs) {
  CoordinatorConfig out;
  out.calibrator = CalibratorConfigFromSettings(settings.calibrator());
  out.profile_dir = ExpandEnvironment(settings.profile_dir(), "profile_dir");
  for (auto c : settings.channels()) out.channels.push_back(c);
  if (out.channels.empty()) {
    for (std::uint32_t c = 0; c < inputs; ++c) out.channels.push_back(c);
  }
  if (out.channels.size() != inputs) {
    throw config::ConfigError("channels: " + std::to_string(inputs) +
                              " channel(s) needed for the velocity_law mode");
  }
  out.user = settings.user();
  out.resume_last_user = settings.resume_last_user();
  out.state_period_s = settings.calibration_state_period_s();
  return out;
}

CalibrationCoordinator::CalibrationCoordinator(CoordinatorConfig config, Publish publish, Log log)
    : config_(std::move(config)),
      calibrator_(config_.calibrator),
      store_(config_.profile_dir),
      publish_(std::move(publish)),
      log_(std::move(log)),
      maps_(config_.channels.size()),
      map_users_(config_.channels.size()) {
  if (config_.channels.empty()) throw std::invalid_argument("channels: none");
  if (!config_.user.empty()) {
    LoadUser(config_.user);
  } else if (config_.resume_last_user) {
    const std::string last = store_.ActiveUser();
    if (!last.empty()) {
      Info(fmt::format("resuming {}, the user last in use ({})", last,
                       (store_.directory() / "active_user").string()));
      LoadUser(last);
    }
  }
}

// Returns why some channel has no usable profile ("" when all have one).
std::string CalibrationCoordinator::LoadUser(const std::string& user) {
  std::string missing;
  for (std::size_t i = 0; i < config_.channels.size(); ++i) {
    const std::uint32_t channel = config_.channels[i];
    try {
      auto profile = store_.Load(user, channel);
      maps_[i] = ActivationMap::FromProfile(profile);
      map_users_[i] = user;
      Info(fmt::format("loaded the profile of {} for channel {}: rest {:.1f}, reference {:.1f}",
                       user, channel, profile.rest_level(), profile.reference_level()));
    } catch (const std::exception& error) {
      maps_[i] = ActivationMap();
      map_users_[i].clear();
      Warn(fmt::format("no usable profile of {} for channel {} ({}); calibrate first", user,
                       channel, error.what()));
      if (missing.empty()) {
        missing =
            fmt::format("no usable profile of {} for channel {}: {}", user, channel, error.what());
      }
    }
  }
  user_ = user;
  return missing;
}

void CalibrationCoordinator::OnRequest(const Request& r) {
  switch (r.command) {
    case Command::kStart:
      Start(r);
      break;
    case Command::kNextPhase:
      calibrator_.NextPhase();
      break;
    case Command::kCancel:
      calibrator_.Cancel();
      Info("calibration cancelled; the previous profile stays in use");
      break;
    case Command::kLoad:
      if (Running(calibrator_.phase())) {
        // Refused, not cancelling the operator's calibration: one answer about the requested
        // user, then the calibration's states go on.
        const std::string running = state_user_;
        Warn(
            fmt::format("request to load the profiles of {} refused: the calibration of {} is "
                        "running",
                        r.user, running));
        state_user_ = r.user;
        reason_ = "refused: the calibration of " + running + " is running";
        PublishStatus();
        state_user_ = running;
        reason_.clear();
        return;
      }
      Load(r.user);
      break;
  }
  PublishStatus();
}

void CalibrationCoordinator::Start(const Request& r) {
  CalibrationSession session;
  session.user = r.user;
  session.channel = r.channel;
  session.method = r.method;
  session.reference_activation = r.method == Method::kRvc ? r.reference_activation : 1.0;
  session.rest_duration_s = r.rest_duration_s;
  session.contraction_duration_s = r.contraction_duration_s;
  session.date = r.date;
  try {
    calibrator_.Start(session);
    reason_.clear();
    state_user_ = session.user;
    Info(fmt::format("calibration of {} (channel {}, {}) started: rest {} s, contraction {} s",
                     session.user, session.channel, session.method == Method::kRvc ? "RVC" : "MVC",
                     session.rest_duration_s, session.contraction_duration_s));
  } catch (const std::exception& error) {
    reason_ = error.what();
    rejected_now_ = true;
    Warn("calibration request refused: " + reason_);
  }
}

void CalibrationCoordinator::Load(const std::string& user) {
  // The answer is about the loaded user, not a calibration before it.
  calibrator_.Cancel();
  state_user_ = user;
  reason_ = LoadUser(user);
}

void CalibrationCoordinator::OnEnvelope(const float* envelope, const bool* saturated,
                                        std::size_t channel_count, double now_s,
                                        float* activation) {
  const Phase before = calibrator_.phase();
  if (Running(before)) {
    const std::uint32_t c = calibrator_.session().channel;
    if (c < channel_count) calibrator_.Add(envelope[c], saturated[c]);
    if (calibrator_.phase() != before) OnPhaseChange();
    if (now_s >= next_state_s_) {
      PublishStatus();
      next_state_s_ = now_s + config_.state_period_s;
    }
  }
  for (std::size_t i = 0; i < config_.channels.size(); ++i) {
    const std::uint32_t c = config_.channels[i];
    activation[i] = maps_[i].Map(c < channel_count ? envelope[c] : 0.0F);
  }
}

void CalibrationCoordinator::OnPhaseChange() {
  const Phase phase = calibrator_.phase();
  if (phase == Phase::kContraction) {
    Info(fmt::format("rest level {:.1f} (spread {:.2f}); now contract",
                     calibrator_.levels().rest_level, calibrator_.levels().rest_spread));
  } else if (phase == Phase::kDone) {
    const auto profile = calibrator_.Profile();
    try {
      const auto path = store_.Save(profile);
      for (std::size_t i = 0; i < config_.channels.size(); ++i) {
        if (config_.channels[i] == profile.channel()) {
          maps_[i] = ActivationMap::FromProfile(profile);
          map_users_[i] = profile.user();
        }
      }
      user_ = profile.user();
      Info(fmt::format("calibration of {} accepted: rest {:.1f}, reference {:.1f}; saved to {}",
                       profile.user(), profile.rest_level(), profile.reference_level(),
                       path.string()));
    } catch (const std::exception& error) {
      reason_ = std::string("the profile could not be stored: ") + error.what();
      log_(Severity::kError, reason_);
      rejected_now_ = true;
    }
    PublishStatus();
  } else if (phase == Phase::kRejected) {
    reason_ = std::string(calibrator_.rejection_reason());
    Warn("calibration rejected: " + reason_);
    PublishStatus();
  }
}

void CalibrationCoordinator::PublishStatus() {
  CalibrationStatus& s = status_;
  const Phase phase = calibrator_.phase();
  s.phase =
      rejected_now_ && (phase == Phase::kIdle || phase == Phase::kDone) ? Phase::kRejected : phase;
  rejected_now_ = false;
  const auto& session = calibrator_.session();
  s.method = session.method;
  s.user = state_user_.empty() ? user_ : state_user_;
  s.channel = session.channel;
  s.phase_remaining_s = calibrator_.phase_remaining_s();
  s.rest_level = calibrator_.levels().rest_level;
  s.reference_level = calibrator_.levels().reference_level;
  s.reason = reason_;
  // Ready: every channel has a usable profile, all of the user the status is about (not one
  // channel of a newly calibrated user and the other of the one before).
  s.ready = true;
  for (std::size_t i = 0; i < maps_.size(); ++i) {
    s.ready = s.ready && maps_[i].calibrated() && map_users_[i] == s.user;
  }
  if (s.ready && config_.resume_last_user && s.user != remembered_user_) {
    try {
      store_.RememberActiveUser(s.user);
    } catch (const std::exception& error) {
      Warn(fmt::format("cannot record {} as the user in use: {}", s.user, error.what()));
    }
    remembered_user_ = s.user;  // tried once, said once
  }
  publish_(s);
}

bool CalibrationCoordinator::calibrated() const {
  for (const auto& map : maps_) {
    if (!map.calibrated()) return false;
  }
  return true;
}

bool CalibrationCoordinator::calibrating() const { return Running(calibrator_.phase()); }

}  // namespace tentacle::calibration
