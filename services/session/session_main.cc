// tentacle-session: runs a scripted session on a live rig and writes its summary. It follows the
// scenario the simulators play (its calibration phases, then the grasp): it asks tentacle-control
// for the calibration at the scenario's rest/MVC phases (the same request tentaclectl sends), or
// for the user's stored profiles, then records what the rig does. The readers translate each
// topic into the plain samples of libs/session, which holds the measurement rules and the
// timeline (session_recorder.h, session_plan.h). Scenario time zero is --start-at-ns
// (CLOCK_REALTIME), shared with tentacle-sim-emg.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <optional>

#include <spdlog/spdlog.h>

#include "session_translate.h"
#include "tentacle/app/service.h"
#include "tentacle/config/text_config.h"
#include "tentacle/session/motor_log.h"
#include "tentacle/session/summary_json.h"
#include "tentacle/textio/lines.h"
#include "tentacle/translate/tentacle_state.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/health_translate.h"
#include "tentacle/transport/writer.h"

namespace {

namespace msg = tentacle::msg;
namespace session = tentacle::session;
namespace transport = tentacle::transport;

constexpr std::uint32_t kCoilingMotorId = 1;

std::vector<std::string> SplitCommas(const std::string& list) {
  std::vector<std::string> items;
  for (std::size_t pos = 0; pos < list.size();) {
    const auto comma = std::min(list.find(',', pos), list.size());
    items.push_back(list.substr(pos, comma - pos));
    pos = comma + 1;
  }
  return items;
}

// What the command line and the scenario give the session, read before the node exists (a bad
// scenario or an unwritable CSV: exit 2).
struct SessionInputs {
  std::string scenario_path, summary_path, user = "sim", wait_for = "sensing,control,actuation";
  double start_at_ns = 0;
  double timeout_s = 120;
  std::string motor_csv;
  std::string recording;  // the rig recorder's file, named in the summary
  std::string observers;  // comma list of processes outside the loop's verdict
  tentacle::config::Scenario scenario;
  std::int64_t t0_ns = 0;
  std::optional<session::MotorLog> motor_log;

  // "" when the session can run, else why not.
  std::string Prepare() {
    try {
      if (scenario_path.empty()) throw std::invalid_argument("--scenario is required");
      tentacle::config::LoadTextFile(scenario_path, scenario);
    } catch (const std::exception& error) {
      return error.what();
    }
    t0_ns = start_at_ns > 0 ? static_cast<std::int64_t>(start_at_ns)
                            : transport::RealtimeNs() + 3'000'000'000LL;
    motor_log.emplace(t0_ns, kCoilingMotorId);
    if (!motor_csv.empty() && !motor_log->Open(motor_csv)) {
      return "--motor-csv: cannot write " + motor_csv;
    }
    return "";
  }
};

// The session on a live rig: the readers feed the recorder, the requests follow the plan; exits
// 0 when the rig was ready throughout, 1 when not (or it did not come up), 130 when stopped.
class SessionService {
 public:
  SessionService(tentacle::app::App& app, transport::Node& node, SessionInputs& in)
      : app_(app), node_(node), in_(in) {}

  int Run() {
    tentacle::app::App& app = app_;
    transport::Node& node = node_;
    const tentacle::config::Scenario& scenario = in_.scenario;
    const std::string& user = in_.user;
    const std::string& wait_for = in_.wait_for;
    const std::int64_t t0_ns = in_.t0_ns;
    session::MotorLog& motor_log = *in_.motor_log;
    const session::SessionPlan plan = session::PlanSession(scenario, t0_ns);
    session::SessionSetup setup{scenario.name(), user, plan.channels, plan.calibrates,
                                scenario.object().present(), scenario.object().contact_motor_deg(),
                                kCoilingMotorId,
                                // Every bus write at 500 Hz, twice over.
                                static_cast<std::size_t>(plan.duration_s * 1000.0),
                                /*observers=*/{}};
    for (std::string_view name : tentacle::textio::Split(in_.observers, ',')) {
      if (!tentacle::textio::Trim(name).empty())
        setup.observers.emplace_back(tentacle::textio::Trim(name));
    }
    std::mutex mutex;
    session::SessionRecorder rec(setup);
    auto locked = [&mutex](auto&& f) {
      std::lock_guard<std::mutex> lock(mutex);
      return f();
    };
    // Each reader translates its topic and feeds the recorder.
    auto feed = [&](auto on_sample) {
      return [&, on_sample](const auto& message, const transport::ReceiveInfo&) {
        const auto sample = session::FromMsg(message);
        std::lock_guard<std::mutex> lock(mutex);
        on_sample(sample);
      };
    };
    auto activation_reader = node.CreateReader<msg::Activation>(
        transport::topic::kActivation, feed([&](const auto& a) { rec.OnActivation(a); }));
    auto motor_reader =
        node.CreateReader<msg::MotorState>(transport::topic::kMotorState, feed([&](const auto& m) {
                                             motor_log.Record(m);
                                             rec.OnMotor(m);
                                           }));
    auto contact_reader = node.CreateReader<msg::ContactEvent>(
        transport::topic::kContact, feed([&](const auto& c) { rec.OnContact(c); }));
    auto tactor_reader = node.CreateReader<msg::TactorState>(
        transport::topic::kTactorState, feed([&](const auto& t) { rec.OnTactors(t); }));
    auto calibration_reader = node.CreateReader<msg::CalibrationState>(
        transport::topic::kCalibrationState, feed([&](const auto& c) { rec.OnCalibration(c); }));
    auto tentacle_reader = node.CreateReader<msg::TentacleState>(
        transport::topic::kTentacleState,
        [&](const msg::TentacleState& s, const transport::ReceiveInfo&) {
          const std::uint8_t zone = tentacle::translate::FromMsg(s).zone;
          locked([&] { rec.OnTentacleZone(zone); });
        });
    transport::EndpointOptions quiet;
    quiet.report_health = false;
    auto health_reader = node.CreateReader<msg::Health>(
        transport::topic::kHealth,
        [&](const msg::Health& h, const transport::ReceiveInfo&) {
          auto report = transport::FromHealthMsg(h);
          locked([&] { rec.OnHealth(std::move(report)); });
        },
        quiet);
    auto request_writer =
        node.CreateWriter<msg::CalibrationRequest>(transport::topic::kCalibrationRequest);

    // The rig must be up before the scenario starts.
    const std::vector<std::string> required = SplitCommas(wait_for);
    const auto give_up = std::chrono::steady_clock::now() +
                         std::chrono::milliseconds(static_cast<int>(in_.timeout_s * 1000));
    while (!app.StopRequested()) {
      const bool all = locked([&] {
        bool up = true;
        for (const auto& name : required) up = up && rec.HasReported(name);
        return up;
      });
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
    spdlog::info("scenario '{}' ({:.1f} s) starts in {:.1f} s", scenario.name(), plan.duration_s,
                 static_cast<double>(t0_ns - transport::RealtimeNs()) / 1e9);
    if (!plan.calibrates) {
      // No calibration in this scenario: control takes the stored profiles of the user, asked
      // again every second until it answers ready (a request may arrive while control is still
      // busy starting), for at most 5 s.
      locked([&] { rec.ResetProfileReady(); });
      auto request = session::LoadRequest(user);
      const auto load_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
      auto next_request = std::chrono::steady_clock::now();
      while (!app.StopRequested() && std::chrono::steady_clock::now() < load_deadline &&
             !locked([&] { return rec.profile_ready(); })) {
        if (std::chrono::steady_clock::now() >= next_request) {
          request_writer->Write(request);
          next_request += std::chrono::seconds(1);
        }
        app.WaitFor(std::chrono::milliseconds(20));
      }
      locked([&] {
        if (rec.profile_ready()) {
          spdlog::info("control uses the stored profiles of {}", user);
        } else {
          spdlog::error("control has no usable stored profile of {}: {}", user,
                        rec.load_reason().empty() ? "no answer" : rec.load_reason());
        }
      });
    }
    for (const auto& step : plan.calibrations) {
      sleep_until_ns(step.request_at_ns);
      if (app.StopRequested()) return 130;
      auto request = session::StartRequest(step, user);
      request_writer->Write(request);
      spdlog::info("calibration of channel {} requested for {}", step.channel, user);
    }
    sleep_until_ns(plan.steady_state_at_ns);
    locked([&] { rec.BeginSteadyState(); });
    sleep_until_ns(plan.end_at_ns);
    if (app.StopRequested()) return 130;

    const session::Summary summary = locked([&] {
      motor_log.Close();
      return rec.Summarize();
    });
    nlohmann::json json = session::ToJson(summary);
    if (!in_.recording.empty()) {
      json["recording"] = std::filesystem::path(in_.recording).lexically_normal().string();
    }
    std::printf("SUMMARY %s\n", json.dump().c_str());
    std::fflush(stdout);
    if (!in_.summary_path.empty()) {
      std::ofstream out(in_.summary_path);
      out << json.dump(2) << "\n";
    }
    return summary.ready ? 0 : 1;
  }

 private:
  tentacle::app::App& app_;
  transport::Node& node_;
  SessionInputs& in_;
};

}  // namespace

int main(int argc, char** argv) {
  tentacle::app::App app("tentacle-session",
                         "Runs a scripted session on the rig and writes its JSON summary.");
  SessionInputs in;
  app.flags().AddString("scenario", "scenario file (deploy/scenarios/*.txtpb)", &in.scenario_path);
  app.flags().AddString("summary-json", "write the summary here as JSON", &in.summary_path);
  app.flags().AddString("user", "user name of the calibration profile", &in.user);
  app.flags().AddDouble("start-at-ns", "scenario time zero, CLOCK_REALTIME ns (0: now + 3 s)",
                        &in.start_at_ns);
  app.flags().AddString("wait-for", "comma list of processes that must be alive first",
                        &in.wait_for);
  app.flags().AddDouble("timeout-s", "give up after this long", &in.timeout_s);
  app.flags().AddString("recording",
                        "the rig's recording (tentacle-record --output), named in the summary",
                        &in.recording);
  app.flags().AddString("observers",
                        "comma list of processes (the recorder) whose misses and losses are "
                        "summed apart from the loop's",
                        &in.observers);
  app.flags().AddString("motor-csv",
                        "also record the coiling servo as CSV (t_s,current_ma,velocity [the goal],"
                        "rotation_deg,stop_reason,present_velocity; "
                        "tentacle-detect reads it)",
                        &in.motor_csv);
  // The session measures the loop: its readers run below every service (docs/realtime.md), so a
  // busy machine does not make it miss what the rig did.
  app.UseRealtime(30, /*has_loop=*/false);
  return tentacle::app::RunServiceWithoutConfig<SessionService>(
      app, argc, argv, [&in] { return in.Prepare(); }, std::ref(in));
}
