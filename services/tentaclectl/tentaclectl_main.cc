// tentaclectl: the operator's commands to a running rig.
//   tentaclectl calibrate --user NAME [--method mvc|rvc] [--channel N] [--rest-s S]
//                         [--contraction-s S] [--reference-activation A] [--yes]
//   tentaclectl load --user NAME
//   tentaclectl security init DIR [--manifest FILE]... [--days N]
//   tentaclectl security add NAME --writes TOPIC,... --reads TOPIC,... [--security DIR] [--days N]
//   tentaclectl security list [--security DIR]
// `calibrate` guides the rest and contraction phases with prompts and a countdown, and ends with
// the stored levels (exit 0) or the reason the calibration was rejected (exit 1). --yes skips the
// "press Enter" prompt, for scripted sessions. `security` makes and extends a DDS Security
// folder (docs/security.md): no domain is joined.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include <spdlog/spdlog.h>

#include "study_zones.h"
#include "tentacle/app/app.h"
#include "tentacle/config/text_config.h"
#include "tentacle/security/folder.h"
#include "tentacle/security/manifest_grants.h"
#include "tentacle/translate/calibration.h"
#include "tentacle/transport/writer.h"

namespace {

namespace msg = tentacle::msg;
namespace transport = tentacle::transport;
namespace translate = tentacle::translate;
using tentacle::calibration::Phase;

struct StateBox {
  std::mutex mutex;
  std::condition_variable changed;
  std::optional<tentacle::calibration::CalibrationStatus> state;
  std::uint64_t version = 0;
};

const char* PhaseName(Phase phase) {
  switch (phase) {
    case Phase::kIdle:
      return "idle";
    case Phase::kRest:
      return "rest";
    case Phase::kContraction:
      return "contraction";
    case Phase::kDone:
      return "done";
    case Phase::kRejected:
      return "rejected";
  }
  return "?";
}

// The operator's line to tentacle-control: requests out, the calibration state back into `box`.
struct ControlLink {
  std::unique_ptr<transport::Reader<msg::CalibrationState>> reader;
  std::unique_ptr<transport::Writer<msg::CalibrationRequest>> writer;
};

// Connects to control; logs and returns nullopt when it does not answer within 10 s.
std::optional<ControlLink> Connect(transport::Node& node, StateBox& box) {
  ControlLink link;
  link.reader = node.CreateReader<msg::CalibrationState>(
      transport::topic::kCalibrationState,
      [&box](const msg::CalibrationState& s, const transport::ReceiveInfo&) {
        std::lock_guard<std::mutex> lock(box.mutex);
        box.state = translate::FromMsg(s);
        ++box.version;
        box.changed.notify_all();
      });
  link.writer = node.CreateWriter<msg::CalibrationRequest>(transport::topic::kCalibrationRequest);
  if (!link.writer->WaitForMatched(1, std::chrono::seconds(10)) ||
      !link.reader->WaitForMatched(1, std::chrono::seconds(10))) {
    spdlog::error("tentacle-control does not answer on domain {} (is the rig running?)",
                  node.domain_id());
    return std::nullopt;
  }
  return link;
}

// Asks control to load the stored profiles of `user` and reports whether every channel has one.
int Load(transport::Node& node, const std::string& user) {
  StateBox box;
  auto link = Connect(node, box);
  if (!link) return 1;
  auto& writer = link->writer;
  // The state control published before (transient local) arrives right after matching; the
  // answer is the one after it. (A control that never published has no state to deliver.)
  std::unique_lock<std::mutex> lock(box.mutex);
  box.changed.wait_for(lock, std::chrono::seconds(1), [&] { return box.version > 0; });
  const std::uint64_t before = box.version;
  lock.unlock();
  tentacle::calibration::Request load;
  load.command = tentacle::calibration::Command::kLoad;
  load.user = user;
  msg::CalibrationRequest request;
  translate::ToMsg(load, request);
  writer->Write(request);
  lock.lock();
  const bool answered = box.changed.wait_for(lock, std::chrono::seconds(5), [&] {
    return box.version > before && box.state && box.state->user == user;
  });
  if (!answered) {
    spdlog::error("tentacle-control did not answer the request to load the profiles of {}", user);
    return 1;
  }
  if (!box.state->ready) {
    spdlog::error("tentacle-control has no usable profile: {}", box.state->reason);
    return 1;
  }
  std::printf("tentacle-control uses the stored profiles of %s\n", user.c_str());
  return 0;
}

int Calibrate(tentacle::app::App& app, transport::Node& node, const std::string& user,
              const std::string& method, int channel, double rest_s, double contraction_s,
              double reference_activation, bool yes) {
  StateBox box;
  auto link = Connect(node, box);
  if (!link) return 1;
  auto& writer = link->writer;
  const bool rvc = method == "rvc";
  std::printf("Calibration of %s, channel %d (%s)\n", user.c_str(), channel,
              rvc ? "submaximal reference, RVC" : "maximal voluntary contraction, MVC");
  std::printf("1. Rest: relax the arm completely for %g s.\n", rest_s);
  std::printf("2. Then %s for %g s.\n",
              rvc ? "hold the reference contraction (e.g. the forearm against gravity)"
                  : "contract as hard as you can",
              contraction_s);
  if (!yes && isatty(STDIN_FILENO)) {
    std::printf("Press Enter to start...");
    std::fflush(stdout);
    std::string line;
    std::getline(std::cin, line);
  }
  tentacle::calibration::Request start;
  start.command = tentacle::calibration::Command::kStart;
  start.method = rvc ? tentacle::calibration::Method::kRvc : tentacle::calibration::Method::kMvc;
  start.user = user;
  start.channel = static_cast<std::uint32_t>(channel);
  start.rest_duration_s = rest_s;
  start.contraction_duration_s = contraction_s;
  start.reference_activation = reference_activation;
  msg::CalibrationRequest request;
  translate::ToMsg(start, request);
  std::uint64_t seen = 0;
  {
    std::lock_guard<std::mutex> lock(box.mutex);
    seen = box.version;
  }
  writer->Write(request);
  const auto deadline =
      std::chrono::steady_clock::now() +
      std::chrono::milliseconds(static_cast<int>((rest_s + contraction_s + 10) * 1000));
  Phase last_phase = Phase::kIdle;
  int last_second = -1;
  bool started = false;
  while (!app.StopRequested()) {
    std::unique_lock<std::mutex> lock(box.mutex);
    box.changed.wait_for(lock, std::chrono::milliseconds(200), [&] { return box.version != seen; });
    if (std::chrono::steady_clock::now() > deadline) {
      std::printf("\nNo answer from tentacle-control within the calibration time.\n");
      return 1;
    }
    if (box.version == seen || !box.state) continue;
    seen = box.version;
    const tentacle::calibration::CalibrationStatus s = *box.state;
    lock.unlock();
    if (s.user != user && s.phase != Phase::kRejected) continue;
    if (s.phase == Phase::kRest || s.phase == Phase::kContraction) started = true;
    if (s.phase != last_phase) {
      if (s.phase == Phase::kRest) std::printf("REST - relax...\n");
      if (s.phase == Phase::kContraction) {
        std::printf("\nCONTRACT NOW%s\n", rvc ? " (hold the reference)" : " - as hard as you can!");
      }
      last_phase = s.phase;
      last_second = -1;
    }
    if (s.phase == Phase::kRest || s.phase == Phase::kContraction) {
      const int second = static_cast<int>(std::ceil(s.phase_remaining_s));
      if (second != last_second) {
        std::printf(" %d", second);
        std::fflush(stdout);
        last_second = second;
      }
    } else if (s.phase == Phase::kDone && started) {
      std::printf(
          "\nAccepted: rest level %.1f, %s level %.1f (ADC counts of the envelope). The "
          "profile is stored and in use.\n",
          s.rest_level, rvc ? "reference" : "MVC", s.reference_level);
      return 0;
    } else if (s.phase == Phase::kRejected) {
      std::printf("\nRejected: %s\n", s.reason.c_str());
      return 1;
    } else {
      spdlog::debug("phase {}", PhaseName(s.phase));
    }
  }
  return 130;
}

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> items;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    if (end > start) items.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return items;
}

// tentaclectl security init|add|list; exit 0, 1 (the folder could not be made), 2 (usage).
int Security(const std::vector<std::string>& args, const std::vector<std::string>& manifests,
             std::string dir, int days, const std::string& writes, const std::string& reads) {
  namespace security = tentacle::security;
  if (dir.empty()) {
    if (const char* env = std::getenv("TENTACLE_SECURITY"); env != nullptr) dir = env;
  }
  const std::string sub = args.size() > 1 ? args[1] : "";
  if (days < 1) {
    std::fprintf(stderr, "tentaclectl: --days must be at least 1\n");
    return 2;
  }
  try {
    if (sub == "init" && args.size() == 3) {
      std::vector<security::Grant> grants;
      if (manifests.empty()) grants = security::ShippedGrants();
      for (const auto& path : manifests) {
        tentacle::config::LaunchManifest manifest;
        tentacle::config::LoadTextFile(path, manifest);
        for (auto& g : security::GrantsOfManifest(manifest, path)) {
          if (std::none_of(grants.begin(), grants.end(),
                           [&](const auto& have) { return have.name == g.name; })) {
            grants.push_back(std::move(g));
          }
        }
      }
      security::InitFolder(args[2], grants, days);
      std::printf("%s: identity CA, permissions CA, governance and %zu identities:",
                  args[2].c_str(), grants.size());
      for (const auto& g : grants) std::printf(" %s", g.name.c_str());
      std::printf(
          "\nprivate/ holds the CA keys: keep it with the operator, copy the rest "
          "(docs/security.md)\n");
      return 0;
    }
    if (sub == "add" && args.size() == 3) {
      if (dir.empty()) {
        std::fprintf(stderr, "tentaclectl: security add: --security DIR (or TENTACLE_SECURITY)\n");
        return 2;
      }
      const security::Grant grant{args[2], SplitList(writes), SplitList(reads)};
      security::AddIdentity(dir, grant, days);
      std::printf("%s: identity %s, writes %zu topic(s), reads %zu\n", dir.c_str(),
                  grant.name.c_str(), grant.publish.size(), grant.subscribe.size());
      return 0;
    }
    if (sub == "list" && args.size() == 2) {
      if (dir.empty()) {
        std::fprintf(stderr, "tentaclectl: security list: --security DIR (or TENTACLE_SECURITY)\n");
        return 2;
      }
      const std::time_t now = std::time(nullptr);
      for (const auto& name : security::IdentitiesOf(dir)) {
        try {
          security::ParticipantProperties(dir, name, now);
          std::ifstream cert(dir + "/identities/" + name + "/cert.pem");
          std::ostringstream pem;
          pem << cert.rdbuf();
          std::printf("%-16s ok, certificate valid until %s UTC\n", name.c_str(),
                      security::IsoUtc(security::ValidityOf(pem.str()).not_after).c_str());
        } catch (const security::SecurityError& e) {
          std::printf("%-16s REFUSED: %s\n", name.c_str(), e.what());
        }
      }
      return 0;
    }
  } catch (const std::exception& error) {
    std::fprintf(stderr, "tentaclectl: security %s: %s\n", sub.c_str(), error.what());
    return 1;
  }
  std::fprintf(stderr,
               "tentaclectl: security init DIR [--manifest FILE] | add NAME --writes ... --reads "
               "... | list (see --help)\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  tentacle::app::App app("tentaclectl",
                         "Operator commands: calibrate, load, security, study zones.");
  std::vector<std::string> positional;
  std::string user;
  std::string method = "mvc";
  int channel = 0;
  double rest_s = 5.0;
  double contraction_s = 5.0;
  double reference_activation = 0.5;
  bool yes = false;
  app.flags().AllowPositional(
      "COMMAND",
      "calibrate | load | security init DIR | security add NAME | security list | study zones",
      &positional);
  app.flags().AddString("user", "user name of the profile", &user);
  app.flags().AddString("method", "mvc | rvc", &method);
  app.flags().AddInt("channel", "EMG channel to calibrate", &channel);
  app.flags().AddDouble("rest-s", "length of the rest phase, s", &rest_s);
  app.flags().AddDouble("contraction-s", "length of the contraction phase, s", &contraction_s);
  app.flags().AddDouble("reference-activation", "RVC: activation the reference maps to",
                        &reference_activation);
  app.flags().AddBool("yes", "do not wait for Enter before starting", &yes);
  std::vector<std::string> manifests;
  std::string manifest;
  int days = 3650;
  std::string writes, reads;
  app.flags().AddString("manifest",
                        "security init: the identities of this launch manifest's services "
                        "(comma-separated files; default: every shipped process)",
                        &manifest);
  app.flags().AddInt("days", "security init/add: validity of certificates and grants, days", &days);
  app.flags().AddString("writes", "security add: topics the identity may write, comma-separated",
                        &writes);
  app.flags().AddString("reads", "security add: topics the identity may read, comma-separated",
                        &reads);
  std::string participant, study_output, dry_run;
  int trials = 30, seed = 1;
  app.flags().AddString("participant", "study zones: the participant's id (in every CSV row)",
                        &participant);
  app.flags().AddInt("trials", "study zones: trials (the paper: more than 30)", &trials);
  app.flags().AddInt("seed", "study zones: seed of the target zones' order", &seed);
  app.flags().AddString("output",
                        "study zones: the CSV the trials go to (default: zones-PARTICIPANT.csv)",
                        &study_output);
  app.flags().AddString("dry-run-scenario",
                        "study zones: write the sim-rig session of a simulated participant who "
                        "follows the same targets to this file, and exit",
                        &dry_run);
  if (auto code = app.Parse(argc, argv)) return *code;
  if (!positional.empty() && positional[0] == "study") {
    if (positional.size() != 2 || positional[1] != "zones") {
      std::fprintf(stderr, "tentaclectl: the study is 'study zones'\n");
      return 2;
    }
    if (trials < 1 || trials > 300) {
      std::fprintf(stderr, "tentaclectl: --trials must be in 1..300\n");
      return 2;
    }
    if (seed < 0) {
      std::fprintf(stderr, "tentaclectl: --seed must be >= 0\n");
      return 2;
    }
    tentacle::tentaclectl::StudyOptions study;
    study.participant = participant;
    study.trials = trials;
    study.seed = static_cast<std::uint64_t>(seed);
    if (!dry_run.empty()) {
      std::ofstream(dry_run) << tentacle::tentaclectl::DryRunScenario(study);
      return 0;
    }
    if (participant.empty() ||
        participant.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                      "0123456789_-") != std::string::npos) {
      std::fprintf(stderr,
                   "tentaclectl: --participant is required: letters, digits, _ and - only\n");
      return 2;
    }
    study.output = study_output.empty() ? "zones-" + participant + ".csv" : study_output;
    try {
      auto options = app.NodeOptions();
      options.publish_health = false;
      transport::Node node(options);
      return tentacle::tentaclectl::StudyZones(node, study, std::cin, std::cout);
    } catch (const std::exception& error) {
      spdlog::error("{}", error.what());
      return 1;
    }
  }
  if (!positional.empty() && positional[0] == "security") {
    manifests = SplitList(manifest);
    return Security(positional, manifests, app.NodeOptions().security_dir, days, writes, reads);
  }
  if (positional.size() != 1 || (positional[0] != "calibrate" && positional[0] != "load")) {
    std::fprintf(stderr,
                 "tentaclectl: give one command: calibrate, load or security (see --help)\n");
    return 2;
  }
  if (user.empty()) {
    std::fprintf(stderr, "tentaclectl: --user is required\n");
    return 2;
  }
  if (method != "mvc" && method != "rvc") {
    std::fprintf(stderr, "tentaclectl: --method: '%s' is not mvc or rvc\n", method.c_str());
    return 2;
  }
  try {
    auto options = app.NodeOptions();
    options.publish_health = false;
    transport::Node node(options);
    if (positional[0] == "load") return Load(node, user);
    return Calibrate(app, node, user, method, channel, rest_s, contraction_s, reference_activation,
                     yes);
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return 1;
  }
}
