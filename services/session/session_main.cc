// tentacle-session: runs a scripted session on a live rig and writes its summary. It follows the
// scenario the simulators play (its calibration phases, then the grasp): it asks tentacle-control
// for the calibration at the scenario's rest/MVC phases (the same request tentaclectl sends),
// then records what the rig does and measures it:
//   response latency   the EMG sample whose activation first crosses the threshold (its origin
//                      time: sensing's read of its frame) -> the goal velocity written on the
//                      bus (MotorState);
//   contact delay      the tentacle reaching the object's position (the scenario's
//                      contact_motor_deg, seen in MotorState) -> the contact event;
//   zones, tactors     from the tentacle and tactor states;
//   deadline misses and samples lost, from every process's health once the loop is running.
// Scenario time zero is --start-at-ns (CLOCK_REALTIME), shared with tentacle-sim-emg.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "tentacle/app/app.h"
#include "tentacle/config/scenario.pb.h"
#include "tentacle/config/text_config.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/health_translate.h"
#include "tentacle/transport/writer.h"

namespace {

namespace msg = tentacle::msg;
namespace transport = tentacle::transport;

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[rank == 0 ? 0 : rank - 1];
}

struct Recorder {
  std::mutex mutex;
  // Response latency.
  bool intention = false;
  std::int64_t pending_onset_origin_ns = 0;  // crossing waiting for its first goal on the bus
  std::vector<double> response_ms;
  std::vector<double> emg_to_bus_ms;  // every goal on the bus that came from a command
  // Contact.
  double contact_motor_deg = 0.0;
  bool object_present = false;
  std::int64_t contact_time_ns = 0;
  std::int64_t detection_time_ns = 0;
  int false_contacts = 0;
  int detections = 0;
  double max_rotation_deg = 0.0;
  bool coiling = false;
  // Zones and tactors.
  std::set<int> zones;
  int max_active_tactors = 0;
  // Health at the steady-state start and the newest.
  std::map<std::string, tentacle::telemetry::ProcessHealth> health_start, health_now;
  bool steady = false;
  // Calibration.
  std::set<int> channels_accepted;
  std::string calibration_reason;
  std::int64_t last_logged_bus_ns = 0;  // of the motor CSV
  // A scenario without calibration phases uses the user's stored profiles (LOAD).
  bool profile_ready = false;
  std::string load_reason;
};

}  // namespace

int main(int argc, char** argv) {
  tentacle::app::App app("tentacle-session",
                         "Runs a scripted session on the rig and writes its JSON summary.");
  std::string scenario_path, summary_path, user = "sim", wait_for = "sensing,control,actuation";
  double start_at_ns = 0;
  double timeout_s = 120;
  std::string motor_csv;
  app.flags().AddString("scenario", "scenario file (deploy/scenarios/*.txtpb)", &scenario_path);
  app.flags().AddString("summary-json", "write the summary here as JSON", &summary_path);
  app.flags().AddString("user", "user name of the calibration profile", &user);
  app.flags().AddDouble("start-at-ns", "scenario time zero, CLOCK_REALTIME ns (0: now + 3 s)",
                        &start_at_ns);
  app.flags().AddString("wait-for", "comma list of processes that must be alive first", &wait_for);
  app.flags().AddDouble("timeout-s", "give up after this long", &timeout_s);
  app.flags().AddString("motor-csv",
                        "also record the coiling servo as CSV (t_s,current_ma,velocity [the goal],"
                        "rotation_deg,stop_reason,present_velocity; "
                        "tentacle-detect reads it)",
                        &motor_csv);
  // The session measures the loop: its readers run below every service (docs/realtime.md), so a
  // busy machine does not make it miss what the rig did.
  app.UseRealtime(30, /*has_loop=*/false);
  if (auto code = app.Parse(argc, argv)) return *code;
  tentacle::config::Scenario scenario;
  try {
    if (scenario_path.empty()) throw std::invalid_argument("--scenario is required");
    tentacle::config::LoadTextFile(scenario_path, scenario);
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return 2;
  }
  // Each channel plays its own phases in order; the channels run in parallel.
  std::map<std::uint32_t, double> channel_duration_s;
  for (const auto& phase : scenario.phases()) channel_duration_s[phase.channel()] += phase.duration_s();
  double duration_s = 0.0;
  for (const auto& [channel, d] : channel_duration_s) duration_s = std::max(duration_s, d);
  const int channels = static_cast<int>(std::max<std::uint32_t>(1, scenario.emg().channel_count()));
  const std::int64_t t0_ns = start_at_ns > 0 ? static_cast<std::int64_t>(start_at_ns)
                                             : transport::RealtimeNs() + 3'000'000'000LL;

  Recorder rec;
  std::FILE* motor_log = nullptr;
  if (!motor_csv.empty()) {
    motor_log = std::fopen(motor_csv.c_str(), "w");
    if (motor_log == nullptr) {
      spdlog::error("--motor-csv: cannot write {}", motor_csv);
      return 2;
    }
    std::fprintf(motor_log, "t_s,current_ma,velocity,rotation_deg,stop_reason,present_velocity\n");
  }
  rec.object_present = scenario.object().present();
  rec.contact_motor_deg = scenario.object().contact_motor_deg();
  try {
    transport::Node node(app.NodeOptions());
    transport::EndpointOptions quiet;
    auto activation_reader = node.CreateReader<msg::Activation>(
        transport::topic::kActivation, [&](const msg::Activation& a, const transport::ReceiveInfo&) {
          std::lock_guard<std::mutex> lock(rec.mutex);
          if (a.intention() && !rec.intention && a.calibrated()) {
            rec.pending_onset_origin_ns = a.header().origin_time_ns();
          }
          rec.intention = a.intention();
        });
    auto motor_reader = node.CreateReader<msg::MotorState>(
        transport::topic::kMotorState, [&](const msg::MotorState& m, const transport::ReceiveInfo&) {
          if (m.motor_id() != 1) return;
          std::lock_guard<std::mutex> lock(rec.mutex);
          // One row per bus reading: samples that carry no new one (actuation not active
          // repeats its last reading) are left out, so t_s always increases.
          if (motor_log != nullptr && m.bus_time_ns() > rec.last_logged_bus_ns) {
            rec.last_logged_bus_ns = m.bus_time_ns();
            std::fprintf(motor_log, "%.6f,%.2f,%.4f,%.2f,%d,%.4f\n",
                         static_cast<double>(m.bus_time_ns() - t0_ns) / 1e9,
                         static_cast<double>(m.current_ma()),
                         static_cast<double>(m.goal_velocity_rad_s()),
                         static_cast<double>(m.rotation_deg()), static_cast<int>(m.stop_reason()),
                         static_cast<double>(m.velocity_rad_s()));
          }
          if (rec.pending_onset_origin_ns != 0 && m.goal_velocity_rad_s() != 0.0F &&
              m.goal_write_time_ns() >= rec.pending_onset_origin_ns) {
            rec.response_ms.push_back(
                static_cast<double>(m.goal_write_time_ns() - rec.pending_onset_origin_ns) / 1e6);
            rec.pending_onset_origin_ns = 0;
          }
          if (m.goal_velocity_rad_s() != 0.0F && m.header().origin_time_ns() != 0 &&
              m.goal_write_time_ns() > m.header().origin_time_ns()) {
            rec.emg_to_bus_ms.push_back(
                static_cast<double>(m.goal_write_time_ns() - m.header().origin_time_ns()) / 1e6);
          }
          rec.max_rotation_deg = std::max(rec.max_rotation_deg, static_cast<double>(m.rotation_deg()));
          if (rec.object_present && rec.contact_time_ns == 0 &&
              static_cast<double>(m.rotation_deg()) >= rec.contact_motor_deg &&
              m.goal_velocity_rad_s() > 0) {
            rec.contact_time_ns = m.bus_time_ns();
          }
        });
    auto contact_reader = node.CreateReader<msg::ContactEvent>(
        transport::topic::kContact, [&](const msg::ContactEvent& c, const transport::ReceiveInfo&) {
          if (c.kind() != msg::CONTACT_DETECTED) return;
          std::lock_guard<std::mutex> lock(rec.mutex);
          ++rec.detections;
          if (rec.contact_time_ns != 0 && c.detection_time_ns() >= rec.contact_time_ns) {
            if (rec.detection_time_ns == 0) rec.detection_time_ns = c.detection_time_ns();
          } else {
            ++rec.false_contacts;
          }
        });
    auto tentacle_reader = node.CreateReader<msg::TentacleState>(
        transport::topic::kTentacleState,
        [&](const msg::TentacleState& s, const transport::ReceiveInfo&) {
          std::lock_guard<std::mutex> lock(rec.mutex);
          rec.zones.insert(s.zone());
        });
    auto tactor_reader = node.CreateReader<msg::TactorState>(
        transport::topic::kTactorState, [&](const msg::TactorState& s, const transport::ReceiveInfo&) {
          int active = 0;
          for (int i = 0; i < s.tactor_count() && i < 8; ++i) active += s.intensity()[i] > 0.0F;
          std::lock_guard<std::mutex> lock(rec.mutex);
          rec.max_active_tactors = std::max(rec.max_active_tactors, active);
        });
    quiet.report_health = false;
    auto health_reader = node.CreateReader<msg::Health>(
        transport::topic::kHealth,
        [&](const msg::Health& h, const transport::ReceiveInfo&) {
          auto report = transport::FromHealthMsg(h);
          std::lock_guard<std::mutex> lock(rec.mutex);
          rec.health_now[report.process] = std::move(report);
        },
        quiet);
    auto calibration_reader = node.CreateReader<msg::CalibrationState>(
        transport::topic::kCalibrationState,
        [&](const msg::CalibrationState& s, const transport::ReceiveInfo&) {
          std::lock_guard<std::mutex> lock(rec.mutex);
          if (s.phase() == msg::PHASE_DONE) rec.channels_accepted.insert(s.channel());
          if (s.user().to_string() == user) {
            rec.profile_ready = s.ready();
            if (!s.ready() && s.reason().size() > 0) rec.load_reason = s.reason().to_string();
          }
          if (s.phase() == msg::PHASE_REJECTED) {
            rec.calibration_reason = "channel " + std::to_string(s.channel()) + ": " +
                                     s.reason().to_string();
          }
        });
    auto request_writer =
        node.CreateWriter<msg::CalibrationRequest>(transport::topic::kCalibrationRequest);

    // The rig must be up before the scenario starts.
    std::vector<std::string> required;
    for (std::size_t pos = 0; pos < wait_for.size();) {
      const auto comma = wait_for.find(',', pos);
      required.push_back(wait_for.substr(pos, comma == std::string::npos ? std::string::npos
                                                                          : comma - pos));
      pos = comma == std::string::npos ? wait_for.size() : comma + 1;
    }
    const auto give_up = std::chrono::steady_clock::now() +
                         std::chrono::milliseconds(static_cast<int>(timeout_s * 1000));
    while (!app.StopRequested()) {
      bool all = true;
      {
        std::lock_guard<std::mutex> lock(rec.mutex);
        for (const auto& name : required) all = all && rec.health_now.count(name) > 0;
      }
      if (all && request_writer->matched() > 0) break;
      if (std::chrono::steady_clock::now() > give_up) {
        spdlog::error("the rig did not come up: waiting for {}", wait_for);
        return 1;
      }
      app.WaitFor(std::chrono::milliseconds(100));
    }
    auto sleep_until_ns = [&](std::int64_t t_ns) {
      while (!app.StopRequested() && transport::RealtimeNs() < t_ns) {
        app.WaitFor(std::chrono::nanoseconds(
            std::min<std::int64_t>(t_ns - transport::RealtimeNs(), 100'000'000)));
      }
    };
    spdlog::info("scenario '{}' ({:.1f} s) starts in {:.1f} s", scenario.name(), duration_s,
                 static_cast<double>(t0_ns - transport::RealtimeNs()) / 1e9);
    const double rest_s = scenario.calibration_rest_s();
    const double mvc_s = scenario.calibration_mvc_s();
    const bool calibrates = rest_s > 0 && mvc_s > 0;
    if (!calibrates) {
      // No calibration in this scenario: control takes the stored profiles of the user.
      {
        std::lock_guard<std::mutex> lock(rec.mutex);
        rec.profile_ready = false;
      }
      msg::CalibrationRequest request;
      request.command(msg::CALIBRATION_LOAD);
      request.user(user);
      // Asked again every second until control answers ready (a request may arrive while
      // control is still busy starting), for at most 5 s.
      const auto load_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
      auto next_request = std::chrono::steady_clock::now();
      while (!app.StopRequested() && std::chrono::steady_clock::now() < load_deadline) {
        {
          std::lock_guard<std::mutex> lock(rec.mutex);
          if (rec.profile_ready) break;
        }
        if (std::chrono::steady_clock::now() >= next_request) {
          request_writer->Write(request);
          next_request += std::chrono::seconds(1);
        }
        app.WaitFor(std::chrono::milliseconds(20));
      }
      std::lock_guard<std::mutex> lock(rec.mutex);
      if (rec.profile_ready) {
        spdlog::info("control uses the stored profiles of {}", user);
      } else {
        spdlog::error("control has no usable stored profile of {}: {}", user,
                      rec.load_reason.empty() ? "no answer" : rec.load_reason);
      }
    }
    // One calibration per channel, in turn, inside the scenario's rest and MVC phases of that
    // channel (with margins for the start of each phase).
    for (int c = 0; c < channels && calibrates; ++c) {
      const std::int64_t begin_ns = t0_ns + static_cast<std::int64_t>(c * (rest_s + mvc_s) * 1e9);
      sleep_until_ns(begin_ns + 200'000'000);
      if (app.StopRequested()) return 130;
      msg::CalibrationRequest request;
      request.command(msg::CALIBRATION_START);
      request.method(msg::CALIBRATION_MVC);
      request.user(user);
      request.channel(static_cast<std::uint8_t>(c));
      request.rest_duration_s(static_cast<float>(rest_s - 0.4));
      request.contraction_duration_s(static_cast<float>(mvc_s));
      request.reference_activation(1.0F);
      request_writer->Write(request);
      spdlog::info("calibration of channel {} requested for {}", c, user);
    }
    const std::int64_t end_ns = t0_ns + static_cast<std::int64_t>((duration_s + 1.0) * 1e9);
    const std::int64_t steady_ns =
        t0_ns + static_cast<std::int64_t>((channels * (rest_s + mvc_s) + 1.0) * 1e9);
    sleep_until_ns(steady_ns);
    {
      // The counts at this moment are each process's last report (at most one report period
      // old): what happens after it counts as steady state, so nothing in steady state is
      // missed. A process reporting for the first time later (or again with a new pid) counts
      // from zero.
      std::lock_guard<std::mutex> lock(rec.mutex);
      rec.steady = true;
      rec.health_start = rec.health_now;
    }
    sleep_until_ns(end_ns);
    if (app.StopRequested()) return 130;

    std::lock_guard<std::mutex> lock(rec.mutex);
    nlohmann::json summary;
    summary["scenario"] = scenario.name();
    if (calibrates) {
      const bool calibrated = static_cast<int>(rec.channels_accepted.size()) == channels;
      summary["calibration"] = calibrated                        ? "accepted"
                               : !rec.calibration_reason.empty() ? "rejected"
                                                                 : "not finished";
      if (!rec.calibration_reason.empty()) summary["calibration_reason"] = rec.calibration_reason;
    } else {
      summary["calibration"] = rec.profile_ready ? "stored profile" : "no profile";
      if (!rec.load_reason.empty()) summary["calibration_reason"] = rec.load_reason;
    }
    summary["response_latency_ms"] = {{"p50", Percentile(rec.response_ms, 0.5)},
                                      {"p99", Percentile(rec.response_ms, 0.99)},
                                      {"max", Percentile(rec.response_ms, 1.0)},
                                      {"trials", rec.response_ms.size()}};
    summary["response_latency_trials_ms"] = rec.response_ms;
    summary["object_present"] = rec.object_present;
    summary["contact_detected"] = rec.detection_time_ns != 0;
    summary["contact_detection_delay_ms"] =
        rec.detection_time_ns != 0
            ? nlohmann::json(static_cast<double>(rec.detection_time_ns - rec.contact_time_ns) / 1e6)
            : nlohmann::json(nullptr);
    summary["false_contacts"] = rec.false_contacts;
    summary["max_rotation_deg"] = rec.max_rotation_deg;
    summary["zones_visited"] = std::vector<int>(rec.zones.begin(), rec.zones.end());
    summary["max_active_tactors"] = rec.max_active_tactors;
    // Misses and losses in steady state (from after calibration to the end), per endpoint, so
    // whoever has to chase them knows where; losses while the rig was still starting (a reader
    // joining a stream mid-flight on a machine busy starting a dozen processes) are reported
    // apart. A process restarted in the window counts from its restart.
    std::uint64_t missed_steady = 0, lost_steady = 0, lost_total = 0;
    nlohmann::json by_endpoint = nlohmann::json::array();
    for (const auto& [name, p] : rec.health_now) {
      for (const auto& e : p.endpoints) {
        std::uint64_t missed_before = 0, lost_before = 0;
        if (auto it = rec.health_start.find(name);
            it != rec.health_start.end() && it->second.pid == p.pid) {
          for (const auto& b : it->second.endpoints) {
            if (b.topic == e.topic && b.role == e.role) {
              missed_before = b.deadline_missed_total;
              lost_before = b.samples_lost_total;
            }
          }
        }
        const std::uint64_t missed = e.deadline_missed_total - std::min(missed_before, e.deadline_missed_total);
        const std::uint64_t lost = e.samples_lost_total - std::min(lost_before, e.samples_lost_total);
        missed_steady += missed;
        lost_steady += lost;
        lost_total += e.samples_lost_total;
        if (missed == 0 && e.samples_lost_total == 0) continue;
        by_endpoint.push_back({{"process", name},
                               {"topic", e.topic},
                               {"role", e.role == tentacle::telemetry::EndpointRole::kWriter
                                            ? "writer"
                                            : "reader"},
                               {"deadline_misses_steady_state", missed},
                               {"samples_lost_steady_state", lost},
                               {"samples_lost_total", e.samples_lost_total}});
      }
    }
    summary["deadline_misses_steady_state"] = missed_steady;
    summary["samples_lost"] = lost_steady;
    summary["samples_lost_including_startup"] = lost_total;
    summary["misses_by_endpoint"] = by_endpoint;
    // EMG sample acquired -> goal velocity on the bus, over every bus write during motion.
    summary["emg_to_bus_latency_ms"] = {{"p50", Percentile(rec.emg_to_bus_ms, 0.5)},
                                        {"p99", Percentile(rec.emg_to_bus_ms, 0.99)},
                                        {"max", Percentile(rec.emg_to_bus_ms, 1.0)},
                                        {"samples", rec.emg_to_bus_ms.size()}};
    if (motor_log != nullptr) std::fclose(motor_log);
    motor_log = nullptr;
    const std::string text = summary.dump(2);
    std::printf("SUMMARY %s\n", summary.dump().c_str());
    std::fflush(stdout);
    if (!summary_path.empty()) {
      std::ofstream out(summary_path);
      out << text << "\n";
    }
    const bool ready = calibrates ? static_cast<int>(rec.channels_accepted.size()) == channels
                                  : rec.profile_ready;
    return ready ? 0 : 1;
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return 1;
  }
}
