// tentaclectl study zones (study_zones.h).
#include "study_zones.h"

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <istream>
#include <mutex>
#include <optional>
#include <ostream>
#include <thread>

#include "tentacle/config/text_config.h"
#include "tentacle/experiment/zones.h"
#include "tentacle/transport/writer.h"

namespace tentacle::tentaclectl {

namespace {

using Clock = std::chrono::steady_clock;

std::string UtcNow() {
  const std::time_t now = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return text;
}

// The coiling servo's latest state.
struct Servo {
  std::mutex mutex;
  std::condition_variable changed;
  bool seen = false;
  double rotation_deg = 0, velocity_rad_s = 0;
};

// Waits until `done(rotation, still_for_s)` holds or `timeout_s` passes; false on the timeout.
template <class Done>
bool WaitFor(Servo& servo, double timeout_s, Done&& done) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  std::optional<Clock::time_point> still_since;
  std::unique_lock<std::mutex> lock(servo.mutex);
  while (Clock::now() < deadline) {
    servo.changed.wait_for(lock, std::chrono::milliseconds(50));
    const auto now = Clock::now();
    if (std::fabs(servo.velocity_rad_s) < 0.05) {
      if (!still_since) still_since = now;
    } else {
      still_since.reset();
    }
    const double still_s =
        still_since ? std::chrono::duration<double>(now - *still_since).count() : 0.0;
    if (done(servo.rotation_deg, still_s)) return true;
  }
  return false;
}

}  // namespace

std::string DryRunScenario(const StudyOptions& options) {
  return config::ToText(experiment::PlanZoneTrials(options.trials, options.seed).scenario);
}

int StudyZones(transport::Node& node, const StudyOptions& o, std::istream& in, std::ostream& out) {
  Servo servo;
  auto reader = node.CreateReader<msg::MotorState>(
      transport::topic::kMotorState,
      [&servo](const msg::MotorState& m, const transport::ReceiveInfo&) {
        if (m.motor_id() != 1) return;
        std::lock_guard<std::mutex> lock(servo.mutex);
        servo.seen = true;
        servo.rotation_deg = m.rotation_deg();
        servo.velocity_rad_s = m.velocity_rad_s();
        servo.changed.notify_all();
      });
  {
    std::unique_lock<std::mutex> lock(servo.mutex);
    if (!servo.changed.wait_for(lock, std::chrono::seconds(10), [&] { return servo.seen; })) {
      out << "no motor state on domain " << node.domain_id()
          << " within 10 s (is the rig running, with tentacle-actuation?)\n";
      return 1;
    }
  }
  const bool fresh = !std::filesystem::exists(o.output);
  std::ofstream csv(o.output, std::ios::app);
  if (!csv) {
    out << "cannot write " << o.output << "\n";
    return 1;
  }
  if (fresh) {
    csv << "participant,trial,target_zone,actual_zone,stop_rotation_deg,answer,correct,"
           "stopped_at_utc\n";
  }
  const std::vector<int> targets = experiment::ZoneTargets(o.trials, o.seed);
  out << "Zone study: participant " << o.participant << ", " << o.trials << " trials (seed "
      << o.seed << "), answers to " << o.output
      << ". Keep this screen out of the participant's sight.\n";
  int correct = 0, answered = 0;
  for (int i = 0; i < o.trials; ++i) {
    const int target = targets[static_cast<std::size_t>(i)];
    out << "\nTrial " << i + 1 << " of " << o.trials << ": ask the participant to coil into zone "
        << target << " and stop there.\n"
        << std::flush;
    double stop_rotation = 0;
    const bool stopped = WaitFor(servo, o.timeout_s, [&](double rotation, double still_s) {
      stop_rotation = rotation;
      return rotation >= experiment::kZoneRestBandDeg && still_s >= o.stop_s;
    });
    if (!stopped) {
      out << "the tentacle did not stop out of rest within " << o.timeout_s
          << " s; trial skipped\n";
      csv << o.participant << ',' << i + 1 << ',' << target << ",,,skipped,,\n" << std::flush;
      continue;
    }
    const int actual = experiment::ZoneOf(stop_rotation);
    const std::string stopped_at = UtcNow();
    int answer = 0;
    bool quit = false, skip = false;
    for (;;) {
      out << "The participant's answer (1-3; s skips the trial, q ends the study): " << std::flush;
      std::string line;
      if (!std::getline(in, line)) {
        quit = true;
        break;
      }
      if (line == "q") {
        quit = true;
        break;
      }
      if (line == "s") {
        skip = true;
        break;
      }
      if (line.size() == 1 && line[0] >= '1' && line[0] <= '3') {
        answer = line[0] - '0';
        break;
      }
      out << "'" << line << "' is not 1, 2, 3, s or q\n";
    }
    if (quit) {
      out << "study ended by the operator after " << i << " trial(s)\n";
      break;
    }
    char rotation_text[32];
    std::snprintf(rotation_text, sizeof rotation_text, "%.1f", stop_rotation);
    if (skip) {
      csv << o.participant << ',' << i + 1 << ',' << target << ',' << actual << ',' << rotation_text
          << ",skipped,," << stopped_at << '\n'
          << std::flush;
    } else {
      ++answered;
      if (answer == actual) ++correct;
      csv << o.participant << ',' << i + 1 << ',' << target << ',' << actual << ',' << rotation_text
          << ',' << answer << ',' << (answer == actual ? 1 : 0) << ',' << stopped_at << '\n'
          << std::flush;
      out << "Reference (hidden LED): zone " << actual << " at " << rotation_text
          << " deg: " << (answer == actual ? "correct" : "wrong") << ".\n";
    }
    out << "Ask the participant to uncoil back to rest.\n" << std::flush;
    if (!WaitFor(servo, o.timeout_s, [&](double rotation, double) {
          return rotation < experiment::kZoneRestBandDeg;
        })) {
      out << "the tentacle did not return to rest within " << o.timeout_s << " s\n";
    }
  }
  out << "\n"
      << correct << " of " << answered << " answers correct; the trials are in " << o.output
      << "\n";
  return 0;
}

}  // namespace tentacle::tentaclectl
