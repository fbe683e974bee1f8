// tentacle-haptics and tentacle-sim-band as processes on loopback (domain 81), this test playing
// actuation (the coiling servo's state) and detection (contact events): a detected contact plays
// the cue on the band within 50 ms of the event (the band's CSV log and the acknowledged
// TactorState), as three pulses of all three tactors at once with gaps of all off, then the zone
// feedback returns; a second detection of the held contact, a release event and a detection from
// the topic's history play nothing; after uncoiling away from the object a new contact plays again.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

#include "process.h"
#include "sim_band_process.h"
#include "tentacle/translate/contact.h"
#include "tentacle/translate/motor_state.h"
#include "tentacle/translate/tactor.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/node.h"

namespace tentacle::testing {
namespace {

using sim_band::testing::CsvRow;
using std::chrono::milliseconds;

constexpr int kDomain = 81;
constexpr double kMaxLatencyS = 0.05;  // issue 12: contact event -> the band's first cue frame

bool WaitUntil(const std::function<bool()>& done, milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(milliseconds(5));
  }
  return true;
}

// The CSV rows at or after `from_s`, grouped by command (the rows of one command share a time).
std::vector<std::vector<CsvRow>> CommandsSince(const std::string& log, double from_s) {
  std::vector<std::vector<CsvRow>> commands;
  for (const CsvRow& row : sim_band::testing::ReadCsv(log)) {
    if (row.t_s < from_s) continue;
    if (commands.empty() || commands.back().front().t_s != row.t_s) commands.emplace_back();
    commands.back().push_back(row);
  }
  return commands;
}

// The command sets every one of `tactors` (1-based) to `intensity`.
void ExpectCommand(const std::vector<CsvRow>& command, const std::vector<int>& tactors,
                   int intensity, const std::string& what) {
  ASSERT_EQ(command.size(), tactors.size()) << what;
  for (std::size_t i = 0; i < tactors.size(); ++i) {
    EXPECT_EQ(command[i].tactor, tactors[i]) << what;
    EXPECT_EQ(command[i].intensity, intensity) << what;
    EXPECT_EQ(command[i].cause, "command") << what;
  }
}

// Counts `needle` in the text of `path`.
int Count(const std::string& path, const std::string& needle) {
  std::ifstream file(path);
  std::stringstream text;
  text << file.rdbuf();
  const std::string all = text.str();
  int count = 0;
  for (auto at = all.find(needle); at != std::string::npos; at = all.find(needle, at + 1)) ++count;
  return count;
}

class Rig {
 public:
  Rig() : sim_(sim_band::testing::StartSim("haptics_cue")) {
    dir_ = ::testing::TempDir() + "/haptics_cue";
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    haptics_ = std::make_unique<ChildProcess>(
        BinPath("tentacle-haptics"),
        std::vector<std::string>{"--device", sim_.link, "--domain", std::to_string(kDomain),
                                 "--log-level", "debug"},
        std::vector<std::string>{}, log());
    transport::NodeOptions options;
    options.name = "haptics-cue-test";
    options.domain_id = kDomain;
    options.publish_health = false;
    node_ = std::make_unique<transport::Node>(options);
    motor_writer_ = node_->CreateWriter<msg::MotorState>(transport::topic::kMotorState);
    contact_writer_ = node_->CreateWriter<msg::ContactEvent>(transport::topic::kContact);
    state_reader_ = node_->CreateReader<msg::TactorState>(
        transport::topic::kTactorState,
        [this](const msg::TactorState& m, const transport::ReceiveInfo&) {
          std::lock_guard<std::mutex> lock(mutex_);
          states_.push_back(translate::FromMsg(m));
        });
    motors_ = std::thread([this] {
      msg::MotorState m;
      while (running_) {
        actuation::MotorSample sample;
        sample.motor_id = 1;
        sample.lifecycle = actuation::Lifecycle::kActive;
        sample.rotation_deg = rotation_deg_;
        translate::ToMsg(sample, m);
        motor_writer_->Write(m);
        std::this_thread::sleep_for(milliseconds(10));
      }
    });
  }
  ~Rig() {
    running_ = false;
    motors_.join();
  }

  const std::string& band_log() const { return sim_.log; }
  std::string log() const { return dir_ + "/haptics.stderr"; }
  void SetRotation(double deg) { rotation_deg_ = deg; }
  bool WaitForContactReader() { return contact_writer_->WaitForMatched(1, milliseconds(10000)); }

  // Publishes a contact event of servo 1 at `deg`, detected at `detection_ns`.
  void Contact(translate::ContactKind kind, double deg, std::int64_t detection_ns) {
    translate::ContactEvent event;
    event.kind = kind;
    event.motor_id = 1;
    event.detection_time_ns = detection_ns;
    event.motor_rotation_deg = deg;
    msg::ContactEvent m;
    translate::ToMsg(event, m);
    contact_writer_->Write(m);
  }

  // The tactor states received so far, or only those whose ack is at or after `from_ns`.
  std::vector<translate::TactorState> States(std::int64_t from_ns = 0) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<translate::TactorState> out;
    for (const auto& s : states_) {
      if (s.last_ack_time_ns >= from_ns) out.push_back(s);
    }
    return out;
  }

 private:
  sim_band::testing::Sim sim_;
  std::string dir_;
  std::unique_ptr<ChildProcess> haptics_;
  std::unique_ptr<transport::Node> node_;
  std::unique_ptr<transport::Writer<msg::MotorState>> motor_writer_;
  std::unique_ptr<transport::Writer<msg::ContactEvent>> contact_writer_;
  std::unique_ptr<transport::Reader<msg::TactorState>> state_reader_;
  std::mutex mutex_;
  std::vector<translate::TactorState> states_;
  std::atomic<double> rotation_deg_{450.0};
  std::atomic<bool> running_{true};
  std::thread motors_;
};

// Checks the band played one whole cue since `from_ns`, its first frame within kMaxLatencyS, then
// the zone frame with `zone_tactors` on at 0.6 (153).
void ExpectCueSince(Rig& rig, std::int64_t from_ns, const std::vector<int>& zone_tactors,
                    const std::string& what) {
  const double from_s = static_cast<double>(from_ns) / 1e9;
  std::vector<std::vector<CsvRow>> commands;
  ASSERT_TRUE(WaitUntil(
      [&] {
        commands = CommandsSince(rig.band_log(), from_s);
        return commands.size() >= 7;
      },
      milliseconds(3000)))
      << what << ": " << commands.size() << " band commands since the contact, 7 expected";
  EXPECT_LT(commands[0].front().t_s - from_s, kMaxLatencyS) << what << ": first cue frame late";
  for (int k = 0; k < 6; ++k) {
    const bool pulse = k % 2 == 0;
    ExpectCommand(commands[k], {1, 2, 3}, pulse ? 255 : 0,
                  what + ", cue frame " + std::to_string(k));
    if (k > 0) {
      // On the cue's schedule (a frame every 0.1 s from the first), within what the band loop's
      // 50 Hz tick and a busy machine's scheduling delay allow; not judged by the gap to the
      // frame before, which one late frame shortens (83 ms in a fresh-clone CI beside a build).
      const double offset_s = commands[k].front().t_s - commands[0].front().t_s;
      EXPECT_NEAR(offset_s, 0.1 * k, 0.04) << what << ", cue frame " << k;
      const double step_s = commands[k].front().t_s - commands[k - 1].front().t_s;
      EXPECT_GT(step_s, 0.05) << what << ", cue frame " << k << ": pulses run together";
    }
  }
  ExpectCommand(commands[6], zone_tactors, 153, what + ", the zones again");
  // The acknowledged state says which frames were the cue; the first came within the target.
  std::vector<translate::TactorState> states;
  ASSERT_TRUE(WaitUntil(
      [&] {
        states = rig.States(from_ns);
        return !states.empty() && !states.back().contact_cue && states.size() > 1;
      },
      milliseconds(2000)));
  const auto first_cue =
      std::find_if(states.begin(), states.end(), [](const auto& s) { return s.contact_cue; });
  ASSERT_NE(first_cue, states.end()) << what << ": no TactorState with contact_cue";
  const double ack_s = static_cast<double>(first_cue->last_ack_time_ns - from_ns) / 1e9;
  EXPECT_LT(ack_s, kMaxLatencyS);
  std::printf("%s: contact event -> first cue frame %.2f ms (band log), %.2f ms (acknowledged)\n",
              what.c_str(), (commands[0].front().t_s - from_s) * 1e3, ack_s * 1e3);
  EXPECT_FLOAT_EQ(first_cue->intensity[0], 1.0F);
}

TEST(HapticsContactCue, PlaysOncePerHeldContactWithin50Ms) {
  Rig rig;
  // Zone 3 on the band, steady (all three at 0.6, the onset pulse over), once haptics is
  // connected and sees the servo.
  ASSERT_TRUE(WaitUntil(
      [&] {
        const auto states = rig.States();
        return !states.empty() && states.back().band_connected &&
               std::fabs(states.back().intensity[2] - 0.6F) < 0.01F;
      },
      milliseconds(20000)))
      << "tentacle-haptics never showed zone 3 on the band (" << rig.log() << ")";
  ASSERT_TRUE(rig.WaitForContactReader());

  // A detection from the topic's history (5 s old) plays nothing.
  rig.Contact(translate::ContactKind::kDetected, 450.0, transport::RealtimeNs() - 5'000'000'000);
  ASSERT_TRUE(
      WaitUntil([&] { return Count(rig.log(), "the topic's history") == 1; }, milliseconds(2000)));

  const std::int64_t first_ns = transport::RealtimeNs();
  rig.Contact(translate::ContactKind::kDetected, 450.0, first_ns);
  ExpectCueSince(rig, first_ns, {1, 2, 3}, "first contact");

  // Held: the detector restarts and detects the same object again, then the motion stops.
  const std::int64_t held_ns = transport::RealtimeNs();
  rig.Contact(translate::ContactKind::kDetected, 452.0, held_ns);
  rig.Contact(translate::ContactKind::kReleased, 452.0, held_ns);
  ASSERT_TRUE(WaitUntil([&] { return Count(rig.log(), "is held") == 1; }, milliseconds(2000)));
  std::this_thread::sleep_for(milliseconds(800));  // longer than a whole cue
  EXPECT_TRUE(CommandsSince(rig.band_log(), static_cast<double>(held_ns) / 1e9).empty())
      << "the band changed after a detection of the held contact";
  for (const auto& state : rig.States(held_ns)) EXPECT_FALSE(state.contact_cue);
  EXPECT_EQ(Count(rig.log(), "contact cue:"), 1);

  // Uncoiled away (zone 2, 150 degrees below the detection): the next contact plays again.
  rig.SetRotation(300.0);
  const double uncoil_s = static_cast<double>(transport::RealtimeNs()) / 1e9;
  ASSERT_TRUE(WaitUntil(
      [&] {
        const auto commands = CommandsSince(rig.band_log(), uncoil_s);
        return !commands.empty() && commands.back().back().event == "off";
      },
      milliseconds(2000)))
      << "tactor 3 did not go off in zone 2";
  std::this_thread::sleep_for(milliseconds(100));
  const std::int64_t second_ns = transport::RealtimeNs();
  rig.Contact(translate::ContactKind::kDetected, 300.0, second_ns);
  ExpectCueSince(rig, second_ns, {1, 2}, "contact after the release");
  EXPECT_EQ(Count(rig.log(), "contact cue:"), 2);
}

}  // namespace
}  // namespace tentacle::testing
