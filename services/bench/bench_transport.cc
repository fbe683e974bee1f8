// tentacle-bench-transport: measures what the transport library costs on the data path. One
// binary, two processes on one host: the parent publishes a small sample (EmgFrame, with the QoS
// of tentacle/emg/raw) at a fixed rate and starts itself again as the subscriber, which takes
// each sample, computes receive time minus source time on the shared CLOCK_REALTIME and counts
// lost samples from a per-path sequence number. One run measures two paths, each on its own
// topic: the transport library (Node, Writer, Reader) and a hand-written program on the bare
// Fast DDS DDS-layer API with the same QoS and the same participant transports. By default the
// two paths take turns in 1 s slices with the endpoints of both set up throughout, so that the
// load of a shared machine falls on both alike; --schedule sequential measures the library,
// then the bare program, each continuously and with fresh participants. The subscriber reports
// on its stdout pipe; the parent prints one JSON line on stdout.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <nlohmann/json.hpp>

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include "emgPubSubTypes.h"
#include "tentacle/app/app.h"
#include "tentacle/telemetry/latency_window.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/qos_convert.h"
#include "tentacle/transport/writer.h"

namespace {

namespace dds = eprosima::fastdds::dds;
namespace transport = tentacle::transport;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;
using tentacle::msg::EmgFrame;

// Topics of their own, so a rig running on the same domain never sees benchmark samples.
const std::string kLibraryTopic = "tentacle/bench/library";
const std::string kBareTopic = "tentacle/bench/bare";
const std::string kLibraryPath = "library";
const std::string kBarePath = "bare";

constexpr std::chrono::milliseconds kWarmUp{200};
// Alternating schedule: each path publishes for kSlice, then rests while the other one does.
constexpr std::chrono::seconds kSlice{1};
constexpr std::chrono::milliseconds kSliceWarmUp{20};
constexpr std::chrono::seconds kMatchTimeout{15};
// After the last sample the subscriber waits this long for stragglers (reliable repairs come
// with the 100 ms heartbeat) before it calls the rest lost.
constexpr std::chrono::seconds kDrainTimeout{3};
// Slack for the subscriber's reply beyond the drain, and for process start and teardown.
constexpr std::chrono::seconds kReplyTimeout{10};
constexpr std::chrono::seconds kReapTimeout{5};
constexpr std::chrono::seconds kKillTimeout{2};
constexpr double kCheckRatio = 1.10;
constexpr double kMaxSamplesPerPath = 10'000'000;  // keeps the subscriber's buffer bounded

enum ExitCode : int { kOk = 0, kError = 1, kBadFlags = 2, kLost = 3, kCheckFailed = 4 };

class BenchError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Config {
  std::string name;
  int domain = 0;
  transport::TransportKind transport = transport::TransportKind::kLocal;
  std::string profiles_file;
  double rate_hz = 1000.0;
  double duration_s = 10.0;

  std::uint32_t samples() const {
    return static_cast<std::uint32_t>(std::llround(rate_hz * duration_s));
  }
  std::chrono::nanoseconds period() const {
    return std::chrono::nanoseconds(std::llround(1e9 / rate_hz));
  }
};

// Rounds to 1/`per_unit` (dividing by the exact integer keeps JSON free of 2827.7000000000003).
double Round(double value, double per_unit) { return std::round(value * per_unit) / per_unit; }

// ---------------------------------------------------------------------------------------------
// Pipes between the two processes: newline-terminated JSON, read with timeouts so that neither
// process can hang on the other.

bool WriteAll(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

bool WriteLine(int fd, const json& message) { return WriteAll(fd, message.dump() + "\n"); }

// A string field of a message, empty when absent or not a string. (json::value() with a string
// default trips GCC 12's -Wnull-dereference inside nlohmann's headers.)
std::string StringField(const json& message, const char* key) {
  const auto found = message.find(key);
  if (found == message.end()) return {};
  const auto* text = found->get_ptr<const std::string*>();
  return text != nullptr ? *text : std::string();
}

class LineReader {
 public:
  enum class Status { kLine, kTimeout, kEof };

  explicit LineReader(int fd) : fd_(fd) {}

  Status Read(std::chrono::milliseconds timeout, std::string* line) {
    const auto end = Clock::now() + timeout;
    for (;;) {
      if (const auto newline = buffer_.find('\n'); newline != std::string::npos) {
        *line = buffer_.substr(0, newline);
        buffer_.erase(0, newline + 1);
        return Status::kLine;
      }
      if (eof_) return Status::kEof;
      const auto left = std::max(std::chrono::milliseconds(0),
                                 std::chrono::ceil<std::chrono::milliseconds>(end - Clock::now()));
      pollfd pfd{fd_, POLLIN, 0};
      const int ready = ::poll(&pfd, 1, static_cast<int>(left.count()));
      if (ready < 0 && errno == EINTR) continue;
      if (ready == 0) return Status::kTimeout;
      char chunk[4096];
      const ssize_t n = ready < 0 ? -1 : ::read(fd_, chunk, sizeof(chunk));
      if (n > 0) {
        buffer_.append(chunk, static_cast<std::size_t>(n));
      } else if (n == 0 || (errno != EINTR && errno != EAGAIN)) {
        eof_ = true;
      }
    }
  }

 private:
  int fd_;
  std::string buffer_;
  bool eof_ = false;
};

std::string DescribeStatus(int status) {
  if (status < 0) return "unknown status";
  if (WIFEXITED(status)) return "exit code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "signal " + std::to_string(WTERMSIG(status));
  return "status " + std::to_string(status);
}

// The subscriber process. Whatever happens, the parent ends it and reaps it: politely (stdin
// closed), then SIGTERM, then SIGKILL.
class ChildProcess {
 public:
  static std::unique_ptr<ChildProcess> Spawn(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    for (const auto& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
    argv.push_back(nullptr);
    int to_child[2];
    int from_child[2];
    if (::pipe2(to_child, O_CLOEXEC) != 0) throw BenchError("pipe2 failed");
    if (::pipe2(from_child, O_CLOEXEC) != 0) {
      ::close(to_child[0]);
      ::close(to_child[1]);
      throw BenchError("pipe2 failed");
    }
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) {
      for (int fd : {to_child[0], to_child[1], from_child[0], from_child[1]}) ::close(fd);
      throw BenchError("fork failed");
    }
    if (pid == 0) {
      // The parent is multi-threaded: only async-signal-safe calls until exec.
      ::dup2(to_child[0], STDIN_FILENO);
      ::dup2(from_child[1], STDOUT_FILENO);
      // App blocks SIGINT/SIGTERM for its signal thread; exec would keep them blocked.
      sigset_t none;
      sigemptyset(&none);
      sigprocmask(SIG_SETMASK, &none, nullptr);
      // Dies with the parent even if the parent is SIGKILLed before it can reap us.
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) ::_exit(127);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::close(to_child[0]);
    ::close(from_child[1]);
    return std::unique_ptr<ChildProcess>(new ChildProcess(pid, to_child[1], from_child[0]));
  }

  ~ChildProcess() {
    Finish(std::chrono::milliseconds(0));
    if (out_fd_ >= 0) ::close(out_fd_);
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  LineReader& out() { return reader_; }
  /// True once the child has ended (it is reaped then); cheap enough to poll while publishing.
  bool Exited() { return status_.has_value() || WaitExit(std::chrono::milliseconds(0)); }
  int status() const { return status_.value_or(-1); }
  bool Send(const json& message) { return in_fd_ >= 0 && WriteLine(in_fd_, message); }

  /// Waits up to `grace` for the child to exit on its own, then terminates it; returns the
  /// waitpid status (-1 when it cannot be known).
  int Finish(std::chrono::milliseconds grace) {
    if (status_.has_value()) return *status_;
    if (in_fd_ >= 0) {
      ::close(in_fd_);  // EOF on its stdin: the child's cue that the parent is done or gone
      in_fd_ = -1;
    }
    if (WaitExit(grace)) return *status_;
    spdlog::warn("subscriber process {} still running; sending SIGTERM", pid_);
    ::kill(pid_, SIGTERM);
    if (WaitExit(kKillTimeout)) return *status_;
    spdlog::warn("subscriber process {} ignored SIGTERM; sending SIGKILL", pid_);
    ::kill(pid_, SIGKILL);
    int status = 0;
    pid_t reaped = 0;
    do {
      reaped = ::waitpid(pid_, &status, 0);
    } while (reaped < 0 && errno == EINTR);
    status_ = reaped == pid_ ? status : -1;
    return *status_;
  }

 private:
  ChildProcess(pid_t pid, int in_fd, int out_fd)
      : pid_(pid), in_fd_(in_fd), out_fd_(out_fd), reader_(out_fd) {}

  bool WaitExit(std::chrono::milliseconds timeout) {
    const auto end = Clock::now() + timeout;
    for (;;) {
      int status = 0;
      const pid_t reaped = ::waitpid(pid_, &status, WNOHANG);
      if (reaped == pid_) {
        status_ = status;
        return true;
      }
      if (reaped < 0 && errno != EINTR) {
        status_ = -1;
        return true;
      }
      if (Clock::now() >= end) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  pid_t pid_;
  int in_fd_;
  int out_fd_;
  LineReader reader_;
  std::optional<int> status_;
};

// Hard limit on the whole run, independent of the main thread: a DDS call that never returns
// must not leave the benchmark (and its child) hanging in CI.
class Watchdog {
 public:
  Watchdog(Clock::time_point deadline, std::function<void()> on_expiry)
      : thread_([this, deadline, on_expiry = std::move(on_expiry)] {
          std::unique_lock<std::mutex> lock(mutex_);
          if (!wake_.wait_until(lock, deadline, [this] { return cancelled_; })) on_expiry();
        }) {}
  ~Watchdog() { Cancel(); }
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;

  void Cancel() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      cancelled_ = true;
    }
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

 private:
  std::mutex mutex_;
  std::condition_variable wake_;
  bool cancelled_ = false;
  std::thread thread_;  // last: starts once the members it uses exist
};

// ---------------------------------------------------------------------------------------------
// What both paths share: the sample, its QoS, the participant setup of the bare path.

// The raw-EMG entry of the QoS table, the topic the library's 1 kHz streams are built for.
transport::TopicQos BenchQos(const std::string& topic) {
  transport::TopicQos qos = transport::QosFor(transport::topic::kEmgRaw);
  qos.topic = topic;
  return qos;
}

transport::EndpointOptions LibraryEndpoint() {
  transport::EndpointOptions options;
  options.use_table = false;
  options.qos = BenchQos(kLibraryTopic);
  return options;
}

transport::NodeOptions LibraryNode(const Config& config) {
  transport::NodeOptions options;
  options.name = config.name;
  options.domain_id = config.domain;
  options.transport = std::string(transport::TransportName(config.transport));
  options.profiles_file = config.profiles_file;
  return options;
}

EmgFrame MakeFrame(const Config& config) {
  EmgFrame frame;
  frame.sample_rate_hz(static_cast<std::uint16_t>(std::min(65535.0, std::round(config.rate_hz))));
  frame.channel_count(8);
  frame.samples_per_channel(1);
  frame.adc_bits(12);
  for (std::size_t c = 0; c < 8; ++c) frame.samples_raw()[c] = static_cast<std::uint16_t>(2048 + c);
  return frame;
}

// The participant transports the library gives each --transport when no XML profile names the
// process, written out by hand so the bare program is a stand-alone Fast DDS program.
void ConfigureBareTransport(dds::DomainParticipantQos& qos, transport::TransportKind kind) {
  using eprosima::fastdds::rtps::SharedMemTransportDescriptor;
  using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
  using transport::TransportKind;
  auto& transports = qos.transport();
  if (kind == TransportKind::kUdp) {
    transports.use_builtin_transports = true;
    return;
  }
  transports.use_builtin_transports = false;
  if (kind == TransportKind::kLocal || kind == TransportKind::kShm) {
    auto shm = std::make_shared<SharedMemTransportDescriptor>();
    shm->segment_size(4 * 1024 * 1024);
    transports.user_transports.push_back(shm);
  }
  if (kind == TransportKind::kLocal || kind == TransportKind::kLoopback) {
    auto udp = std::make_shared<UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.emplace_back("127.0.0.1");
    udp->maxInitialPeersRange = 64;
    transports.user_transports.push_back(udp);
    eprosima::fastrtps::rtps::Locator_t localhost;
    localhost.kind = LOCATOR_KIND_UDPv4;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(localhost, 127, 0, 0, 1);
    qos.wire_protocol().builtin.initialPeersList.push_back(localhost);
  }
}

// A bare participant with the EmgFrame type and one topic; owns everything created in it.
class BareParticipant {
 public:
  BareParticipant(const Config& config, const std::string& topic_name) {
    auto* factory = dds::DomainParticipantFactory::get_instance();
    factory->load_profiles();
    dds::DomainParticipantQos qos = factory->get_default_participant_qos();
    ConfigureBareTransport(qos, config.transport);
    qos.name(config.name);
    participant_ = factory->create_participant(static_cast<dds::DomainId_t>(config.domain), qos);
    if (participant_ == nullptr) {
      throw BenchError("bare: cannot create a participant on domain " +
                       std::to_string(config.domain));
    }
    try {
      dds::TypeSupport type(new tentacle::msg::EmgFramePubSubType());
      if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
        throw BenchError("bare: cannot register the EmgFrame type");
      }
      topic_ = participant_->create_topic(topic_name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
      if (topic_ == nullptr) throw BenchError("bare: cannot create topic " + topic_name);
    } catch (...) {
      Destroy();
      throw;
    }
  }
  ~BareParticipant() { Destroy(); }
  BareParticipant(const BareParticipant&) = delete;
  BareParticipant& operator=(const BareParticipant&) = delete;

  dds::DomainParticipant* participant() const { return participant_; }
  dds::Topic* topic() const { return topic_; }

 private:
  void Destroy() {
    if (participant_ == nullptr) return;
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    participant_ = nullptr;
  }

  dds::DomainParticipant* participant_ = nullptr;
  dds::Topic* topic_ = nullptr;
};

// ---------------------------------------------------------------------------------------------
// Subscriber side.

// Latencies and sequence accounting of one path. Samples numbered 0 are warm-up and ignored.
class Collector {
 public:
  explicit Collector(std::size_t expected) { latencies_us_.reserve(expected + 16); }

  void Add(std::uint32_t sequence, std::int64_t source_time_ns, std::int64_t receive_time_ns) {
    if (sequence == 0) return;
    std::lock_guard<std::mutex> lock(mutex_);
    if (sequence <= last_) {
      ++out_of_order_;  // reliable delivery is in order: this would be a transport bug
      return;
    }
    last_ = sequence;
    latencies_us_.push_back(static_cast<double>(receive_time_ns - source_time_ns) / 1e3);
  }

  std::uint32_t last() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_;
  }

  json Result(std::uint64_t sent) const {
    std::vector<double> values;
    json result;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      values = latencies_us_;
      result["out_of_order"] = out_of_order_;
    }
    const std::uint64_t received = values.size();
    result["samples"] = received;
    result["lost"] = sent > received ? sent - received : 0;
    if (values.empty()) {
      result["p50_us"] = nullptr;
      result["p99_us"] = nullptr;
      result["max_us"] = nullptr;
    } else {
      result["max_us"] = Round(*std::max_element(values.begin(), values.end()), 10.0);
      result["p50_us"] = Round(tentacle::telemetry::Quantile(values, 0.50), 10.0);
      result["p99_us"] = Round(tentacle::telemetry::Quantile(values, 0.99), 10.0);
    }
    return result;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<double> latencies_us_;
  std::uint32_t last_ = 0;
  std::uint64_t out_of_order_ = 0;
};

class SubscriberPath {
 public:
  virtual ~SubscriberPath() = default;
  virtual bool matched() const = 0;
  /// Figures of this path besides the collector's.
  virtual json Extra() const { return json::object(); }
};

// The receive time is taken where the application gets the sample: in the user callback for
// the library (after its own bookkeeping), right after take for the bare program.
class LibrarySubscriber final : public SubscriberPath {
 public:
  LibrarySubscriber(const Config& config, Collector* collector)
      : collector_(collector),
        node_(LibraryNode(config)),
        reader_(node_.CreateReader<EmgFrame>(
            kLibraryTopic,
            [this](const EmgFrame& frame, const transport::ReceiveInfo& info) {
              const std::int64_t now = transport::RealtimeNs();
              collector_->Add(frame.board_sequence(), frame.header().source_time_ns(), now);
              if (frame.board_sequence() != 0) reported_lost_ += info.lost_before;
            },
            LibraryEndpoint())) {}

  bool matched() const override { return reader_->matched() > 0; }
  // The library's own loss count, to cross-check it against ours.
  json Extra() const override { return {{"reported_lost", reported_lost_.load()}}; }

 private:
  Collector* collector_;
  std::atomic<std::uint64_t> reported_lost_{0};
  transport::Node node_;
  std::unique_ptr<transport::Reader<EmgFrame>> reader_;  // after node_: destroyed first
};

class BareSubscriber final : public SubscriberPath, private dds::DataReaderListener {
 public:
  BareSubscriber(const Config& config, Collector* collector)
      : collector_(collector), bare_(config, kBareTopic) {
    subscriber_ = bare_.participant()->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    if (subscriber_ == nullptr) throw BenchError("bare: cannot create a subscriber");
    // Same listener mask as the library's readers, so both take samples on the same thread.
    reader_ = subscriber_->create_datareader(
        bare_.topic(), transport::ToReaderQos(BenchQos(kBareTopic)), this, dds::StatusMask::all());
    if (reader_ == nullptr) throw BenchError("bare: cannot create a reader on " + kBareTopic);
  }
  ~BareSubscriber() override {
    // Before the listener (this object) goes away; the participant deletes the rest.
    reader_->set_listener(nullptr);
    subscriber_->delete_datareader(reader_);
  }

  bool matched() const override { return matched_.load() > 0; }

 private:
  void on_data_available(dds::DataReader* reader) override {
    dds::SampleInfo info;
    while (reader->take_next_sample(&frame_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const std::int64_t now = transport::RealtimeNs();
      collector_->Add(frame_.board_sequence(), frame_.header().source_time_ns(), now);
    }
  }
  void on_subscription_matched(dds::DataReader*,
                               const dds::SubscriptionMatchedStatus& status) override {
    matched_.store(status.current_count);
  }

  Collector* collector_;
  std::atomic<int> matched_{0};
  EmgFrame frame_;  // only touched on the listener thread
  BareParticipant bare_;
  dds::Subscriber* subscriber_ = nullptr;
  dds::DataReader* reader_ = nullptr;
};

std::unique_ptr<SubscriberPath> MakeSubscriber(const std::string& path, const Config& config,
                                               Collector* collector) {
  if (path == kLibraryPath) return std::make_unique<LibrarySubscriber>(config, collector);
  if (path == kBarePath) return std::make_unique<BareSubscriber>(config, collector);
  throw BenchError("unknown path '" + path + "'");
}

struct SubscriberStream {
  std::string path;
  std::unique_ptr<Collector> collector;
  std::unique_ptr<SubscriberPath> subscriber;  // after collector: destroyed first
};

// The child: a small state machine driven by the parent's commands on stdin ("start" a round of
// one or more paths, "end" it after N samples of each, "quit"), replying with events on the
// pipe ("matched", "result", "error"). EOF on stdin means the parent is gone.
int RunSubscriber(const Config& config, const tentacle::app::App& app) {
  // The pipe carries our JSON lines only; anything else printing to stdout (Fast DDS's default
  // log consumer, when no Node has routed it to spdlog yet) goes to stderr with the logs.
  const int reply_fd = ::dup(STDOUT_FILENO);
  ::dup2(STDERR_FILENO, STDOUT_FILENO);
  auto reply = [reply_fd](const json& message) { WriteLine(reply_fd, message); };

  LineReader commands(STDIN_FILENO);
  std::vector<SubscriberStream> streams;
  bool announced = false;
  auto all_matched = [&streams] {
    return std::all_of(streams.begin(), streams.end(),
                       [](const SubscriberStream& s) { return s.subscriber->matched(); });
  };
  try {
    while (!app.StopRequested()) {
      if (!streams.empty() && !announced && all_matched()) {
        reply({{"event", "matched"}});
        announced = true;
      }
      std::string line;
      const auto status =
          commands.Read(std::chrono::milliseconds(!streams.empty() && !announced ? 5 : 100), &line);
      if (status == LineReader::Status::kEof) {
        spdlog::error("the publisher process went away");
        return kError;
      }
      if (status == LineReader::Status::kTimeout) continue;
      const json command = json::parse(line, nullptr, false);
      if (command.is_discarded() || !command.is_object()) {
        spdlog::warn("ignoring malformed command '{}'", line);
        continue;
      }
      const std::string what = StringField(command, "cmd");
      if (what == "start") {
        streams.clear();
        announced = false;
        for (const auto& path : command.at("paths")) {
          SubscriberStream stream;
          stream.path = path.get<std::string>();
          stream.collector = std::make_unique<Collector>(config.samples());
          stream.subscriber = MakeSubscriber(stream.path, config, stream.collector.get());
          streams.push_back(std::move(stream));
          spdlog::debug("{}: reader created", streams.back().path);
        }
      } else if (what == "end") {
        if (streams.empty()) throw BenchError("'end' without a running round");
        const json& sent = command.at("sent");
        auto complete = [&] {
          return std::all_of(streams.begin(), streams.end(), [&](const SubscriberStream& s) {
            return s.collector->last() >= sent.at(s.path).get<std::uint64_t>();
          });
        };
        const auto drain_end = Clock::now() + kDrainTimeout;
        while (!complete() && Clock::now() < drain_end &&
               !app.WaitFor(std::chrono::milliseconds(2))) {
        }
        json results = json::object();
        for (const auto& stream : streams) {
          results[stream.path] =
              stream.collector->Result(sent.at(stream.path).get<std::uint64_t>());
          results[stream.path].update(stream.subscriber->Extra());
        }
        // Torn down before replying, so the next round starts on a quiet host.
        streams.clear();
        reply({{"event", "result"}, {"results", results}});
      } else if (what == "quit") {
        return kOk;
      } else {
        spdlog::warn("ignoring unknown command '{}'", what);
      }
    }
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    reply({{"event", "error"}, {"message", error.what()}});
    return kError;
  }
  return kError;  // stopped by a signal
}

// ---------------------------------------------------------------------------------------------
// Publisher side.

class PublisherPath {
 public:
  virtual ~PublisherPath() = default;
  virtual bool matched() const = 0;
  virtual bool Write(EmgFrame& frame) = 0;
};

class LibraryPublisher final : public PublisherPath {
 public:
  explicit LibraryPublisher(const Config& config)
      : node_(LibraryNode(config)),
        writer_(node_.CreateWriter<EmgFrame>(kLibraryTopic, LibraryEndpoint())) {}

  bool matched() const override { return writer_->matched() > 0; }
  bool Write(EmgFrame& frame) override { return writer_->Write(frame); }

 private:
  transport::Node node_;
  std::unique_ptr<transport::Writer<EmgFrame>> writer_;  // after node_: destroyed first
};

// What a user would write without the library: the header is filled by hand.
class BarePublisher final : public PublisherPath, private dds::DataWriterListener {
 public:
  explicit BarePublisher(const Config& config)
      : source_id_(config.name), bare_(config, kBareTopic) {
    publisher_ = bare_.participant()->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    if (publisher_ == nullptr) throw BenchError("bare: cannot create a publisher");
    // A listener is mandatory: 2.9.1 calls the writer's own listener on an offered-deadline miss
    // whatever the mask says, and the raw-EMG QoS has a 2 ms deadline.
    writer_ = publisher_->create_datawriter(
        bare_.topic(), transport::ToWriterQos(BenchQos(kBareTopic)), this, dds::StatusMask::all());
    if (writer_ == nullptr) throw BenchError("bare: cannot create a writer on " + kBareTopic);
  }
  ~BarePublisher() override {
    writer_->set_listener(nullptr);
    publisher_->delete_datawriter(writer_);
  }

  bool matched() const override { return matched_.load() > 0; }
  bool Write(EmgFrame& frame) override {
    auto& header = frame.header();
    if (header.source_id() != source_id_) header.source_id(source_id_);
    header.sequence_number(++sequence_);
    const std::int64_t now = transport::RealtimeNs();
    header.source_time_ns(now);
    header.origin_time_ns(now);
    return writer_->write(&frame);
  }

 private:
  void on_publication_matched(dds::DataWriter*,
                              const dds::PublicationMatchedStatus& status) override {
    matched_.store(status.current_count);
  }

  std::string source_id_;
  std::uint64_t sequence_ = 0;
  std::atomic<int> matched_{0};
  BareParticipant bare_;
  dds::Publisher* publisher_ = nullptr;
  dds::DataWriter* writer_ = nullptr;
};

// Absolute schedule on the monotonic clock, so the time spent writing does not slow the rate.
class Pacer {
 public:
  explicit Pacer(std::chrono::nanoseconds period) : period_(period), next_(Clock::now()) {}

  void Wait() {
    next_ += period_;
    std::this_thread::sleep_until(next_);
    // After a stall (a preempted process) resume the cadence instead of bursting to catch up.
    const auto now = Clock::now();
    if (now > next_ + 10 * period_) {
      next_ = now;
      ++stalls_;
    }
  }
  int stalls() const { return stalls_; }

 private:
  std::chrono::nanoseconds period_;
  Clock::time_point next_;
  int stalls_ = 0;
};

// Reads the child's replies until event `want`; an "error" reply, EOF or the deadline throw.
json AwaitEvent(ChildProcess& child, const std::string& want, Clock::time_point deadline,
                const tentacle::app::App& app) {
  for (;;) {
    if (app.StopRequested()) throw BenchError("interrupted");
    const auto now = Clock::now();
    if (now >= deadline) throw BenchError("no '" + want + "' from the subscriber process in time");
    std::string line;
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - now);
    const auto status = child.out().Read(std::min(left, std::chrono::milliseconds(100)), &line);
    if (status == LineReader::Status::kEof) {
      throw BenchError("the subscriber process ended unexpectedly");
    }
    if (status == LineReader::Status::kTimeout) continue;
    json message = json::parse(line, nullptr, false);
    if (message.is_discarded() || !message.is_object()) {
      spdlog::debug("subscriber printed: {}", line);
      continue;
    }
    const std::string event = StringField(message, "event");
    if (event == "error") throw BenchError("subscriber: " + StringField(message, "message"));
    if (event == want) return message;
  }
}

void SendOrThrow(ChildProcess& child, const json& command) {
  if (child.Send(command)) return;
  if (child.Exited()) {
    throw BenchError("the subscriber process ended (" + DescribeStatus(child.status()) + ")");
  }
  throw BenchError("cannot reach the subscriber process");
}

std::unique_ptr<PublisherPath> MakePublisher(const std::string& path, const Config& config) {
  if (path == kLibraryPath) return std::make_unique<LibraryPublisher>(config);
  return std::make_unique<BarePublisher>(config);
}

struct PublisherStream {
  std::string path;
  std::unique_ptr<PublisherPath> publisher;
  std::uint32_t sent = 0;
  std::uint64_t refused = 0;
};

// One round: the paths of `round` are set up together in both processes and measured for
// --duration-s each. A single path is published in one go; several take turns in slices of
// `slice` (alternating schedule), each slice opened by a short uncounted warm-up so that the
// first samples after the path sat idle do not stand for a continuous stream.
json RunRound(const std::vector<std::string>& round, std::chrono::nanoseconds slice,
              const Config& config, ChildProcess& child, const tentacle::app::App& app) {
  SendOrThrow(child, {{"cmd", "start"}, {"paths", round}});
  std::vector<PublisherStream> streams;
  for (const auto& path : round) streams.push_back({path, MakePublisher(path, config)});
  // Reliable volatile delivery starts once both sides know each other.
  const auto match_deadline = Clock::now() + kMatchTimeout;
  AwaitEvent(child, "matched", match_deadline, app);
  for (const auto& stream : streams) {
    while (!stream.publisher->matched()) {
      if (Clock::now() >= match_deadline) {
        throw BenchError(stream.path + ": the writer did not match the reader");
      }
      if (app.WaitFor(std::chrono::milliseconds(5))) throw BenchError("interrupted");
    }
  }
  const std::uint32_t samples = config.samples();
  auto samples_in = [&config](std::chrono::nanoseconds span) {
    return std::max<long long>(
        1, std::llround(config.rate_hz * std::chrono::duration<double>(span).count()));
  };
  const long long slice_samples = streams.size() > 1 ? samples_in(slice) : samples;
  spdlog::info("{}: matched; {} samples each at {} Hz{}", fmt::join(round, " + "), samples,
               config.rate_hz,
               streams.size() > 1 ? fmt::format(", alternating every {} samples", slice_samples)
                                  : std::string());

  EmgFrame frame = MakeFrame(config);
  Pacer pacer(config.period());
  std::uint64_t ticks = 0;
  // Between samples: a stop request or a dead subscriber ends the round now, not at its end.
  auto tick = [&] {
    pacer.Wait();
    if (app.StopRequested()) throw BenchError("interrupted");
    if (++ticks % 100 == 0 && child.Exited()) {
      throw BenchError("the subscriber process ended (" + DescribeStatus(child.status()) + ")");
    }
  };
  auto warm_up = [&](PublisherStream& stream, long long count) {
    frame.board_sequence(0);
    for (long long i = 0; i < count; ++i) {
      stream.publisher->Write(frame);
      tick();
    }
  };
  for (auto& stream : streams) warm_up(stream, samples_in(kWarmUp));
  for (std::size_t turn = 0;; ++turn) {
    const bool left = std::any_of(streams.begin(), streams.end(),
                                  [samples](const PublisherStream& s) { return s.sent < samples; });
    if (!left) break;
    PublisherStream& stream = streams[turn % streams.size()];
    if (stream.sent >= samples) continue;
    if (streams.size() > 1) warm_up(stream, samples_in(kSliceWarmUp));
    const auto end = static_cast<std::uint32_t>(
        std::min<long long>(samples, static_cast<long long>(stream.sent) + slice_samples));
    while (stream.sent < end) {
      frame.board_sequence(++stream.sent);
      // A refused write is not retried: the subscriber will count that sample as lost.
      if (!stream.publisher->Write(frame)) ++stream.refused;
      tick();
    }
  }
  if (pacer.stalls() > 0) spdlog::warn("the publisher stalled {} times", pacer.stalls());

  json sent = json::object();
  for (const auto& stream : streams) sent[stream.path] = stream.sent;
  SendOrThrow(child, {{"cmd", "end"}, {"sent", sent}});
  json reply = AwaitEvent(child, "result", Clock::now() + kDrainTimeout + kReplyTimeout, app);
  json results = json::object();
  for (const auto& stream : streams) {
    json result = reply.at("results").at(stream.path);
    result["sent"] = stream.sent;
    if (stream.refused > 0) {
      spdlog::warn("{}: DDS refused {} writes", stream.path, stream.refused);
      result["write_refused"] = stream.refused;
    }
    results[stream.path] = std::move(result);
  }
  return results;
}

std::string SelfPath() {
  std::vector<char> buffer(PATH_MAX + 1, '\0');
  const ssize_t n = ::readlink("/proc/self/exe", buffer.data(), PATH_MAX);
  if (n <= 0) throw BenchError("cannot find this executable (/proc/self/exe)");
  return std::string(buffer.data(), static_cast<std::size_t>(n));
}

std::vector<std::string> SubscriberArgs(const Config& config) {
  const auto level = spdlog::level::to_string_view(spdlog::get_level());
  // A name of its own, so both processes are told apart on the domain (63 characters at most).
  std::vector<std::string> args = {SelfPath(), "--role", "subscriber"};
  auto add = [&args](const char* flag, std::string value) {
    args.emplace_back(flag);
    args.push_back(std::move(value));
  };
  add("--name", config.name.substr(0, 59) + "-sub");
  add("--domain", std::to_string(config.domain));
  add("--transport", std::string(transport::TransportName(config.transport)));
  add("--rate-hz", std::to_string(config.rate_hz));
  add("--duration-s", std::to_string(config.duration_s));
  add("--log-level", std::string(level.data(), level.size()));
  if (!config.profiles_file.empty()) add("--qos-profiles", config.profiles_file);
  return args;
}

bool HasLatency(const json& report, const std::string& path) {
  return report.contains(path) && report[path].contains("p50_us") &&
         report[path]["p50_us"].is_number();
}

int RunPublisher(const Config& config, const std::vector<std::string>& paths, bool alternating,
                 bool check, const tentacle::app::App& app, int json_fd) {
  json report = json::object();
  std::string failure;
  std::unique_ptr<ChildProcess> child;
  try {
    child = ChildProcess::Spawn(SubscriberArgs(config));
  } catch (const std::exception& error) {
    failure = error.what();
  }

  if (child != nullptr) {
    // Slice warm-ups add 2 %; the rest is the worst case of every wait of a round.
    const double path_budget_s =
        1.05 * config.duration_s +
        std::chrono::duration<double>(kWarmUp + kMatchTimeout + kDrainTimeout + kReplyTimeout)
            .count();
    const auto hard_deadline =
        Clock::now() +
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
            static_cast<double>(paths.size()) * path_budget_s +
            std::chrono::duration<double>(kReapTimeout + kKillTimeout).count() + 10.0));
    const pid_t pid = child->pid();
    Watchdog watchdog(hard_deadline, [pid, json_fd] {
      spdlog::error("hard timeout: killing subscriber process {} and giving up", pid);
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
      WriteLine(json_fd, {{"ok", false}, {"error", "hard timeout"}});
      std::_Exit(kError);
    });

    std::vector<std::vector<std::string>> rounds;
    if (alternating) {
      rounds.push_back(paths);
    } else {
      for (const auto& path : paths) rounds.push_back({path});
    }
    for (const auto& round : rounds) {
      try {
        const json results = RunRound(round, kSlice, config, *child, app);
        for (const auto& path : round) {
          report[path] = results.at(path);
          spdlog::info("{}: {}", path, report[path].dump());
        }
      } catch (const std::exception& error) {
        spdlog::error("{}: {}", fmt::join(round, " + "), error.what());
        for (const auto& path : round) report[path] = {{"error", error.what()}};
        failure = error.what();
        break;  // the child's state is unknown now
      }
    }
    if (failure.empty()) child->Send({{"cmd", "quit"}});
    // After a failure the child only has to notice EOF on its stdin (within 100 ms).
    const int status = child->Finish(failure.empty() ? std::chrono::milliseconds(kReapTimeout)
                                                     : std::chrono::milliseconds(1000));
    watchdog.Cancel();
    if (failure.empty() && !(status >= 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
      failure = "subscriber process failed (" + DescribeStatus(status) + ")";
      spdlog::error("{}", failure);
    }
  }

  report["rate_hz"] = config.rate_hz;
  report["duration_s"] = config.duration_s;
  report["transport"] = std::string(transport::TransportName(config.transport));
  report["schedule"] = alternating ? "alternating" : "sequential";
  report["p50_ratio"] = nullptr;
  if (HasLatency(report, kLibraryPath) && HasLatency(report, kBarePath) &&
      report[kBarePath]["p50_us"].get<double>() > 0) {
    report["p50_ratio"] = Round(
        report[kLibraryPath]["p50_us"].get<double>() / report[kBarePath]["p50_us"].get<double>(),
        1000.0);
  }

  int code = kOk;
  if (!failure.empty()) {
    report["error"] = failure;
    code = kError;
  }
  for (const std::string& path : paths) {
    if (code != kOk || !report.contains(path)) break;
    const json& figures = report[path];
    if (figures.value("lost", std::uint64_t{0}) > 0 ||
        figures.value("out_of_order", std::uint64_t{0}) > 0) {
      spdlog::error("{}: {} of {} samples lost, {} out of order", path,
                    figures.value("lost", std::uint64_t{0}),
                    figures.value("sent", std::uint64_t{0}),
                    figures.value("out_of_order", std::uint64_t{0}));
      code = kLost;
    }
  }
  if (code == kOk && check && report["p50_ratio"].is_number() &&
      report["p50_ratio"].get<double>() > kCheckRatio) {
    spdlog::error("library p50 is {} x the bare p50 (limit {})", report["p50_ratio"].dump(),
                  kCheckRatio);
    code = kCheckFailed;
  }
  report["ok"] = code == kOk;
  WriteLine(json_fd, report);
  return code;
}

int DomainFromEnvironment() {
  const char* env = std::getenv("TENTACLE_DOMAIN");
  if (env == nullptr || *env == '\0') return 0;
  char* end = nullptr;
  const long value = std::strtol(env, &end, 10);
  if (*end != '\0' || value < 0 || value > 232) return -1;
  return static_cast<int>(value);
}

}  // namespace

int main(int argc, char** argv) {
  tentacle::app::App app(
      "tentacle-bench-transport",
      "Measures one-way latency and loss of a small sample (EmgFrame with the QoS of\n"
      "tentacle/emg/raw) between this process and a subscriber process it starts, through the\n"
      "transport library and through the bare Fast DDS API with identical QoS and transports,\n"
      "and prints one JSON line on stdout (logs go to stderr). The alternating schedule gives\n"
      "both paths the same machine load; sequential runs each path continuously, one after the\n"
      "other. --qos-profiles only affects the library path. Exit codes: 0 ok, 1 error or\n"
      "subscriber failure, 2 bad flags, 3 samples lost, 4 --check: library p50 above 1.10 x\n"
      "bare p50.");
  std::string role = "publisher";
  std::string mode = "both";
  std::string schedule = "alternating";
  double duration_s = 10.0;
  double rate_hz = 1000.0;
  bool check = false;
  app.flags().AddDouble("duration-s", "measured seconds per path", &duration_s);
  app.flags().AddDouble("rate-hz", "publication rate, Hz", &rate_hz);
  app.flags().AddString("mode", "both | library | bare: the paths to measure", &mode);
  app.flags().AddString("schedule",
                        "alternating (1 s turns, both paths set up throughout) | sequential "
                        "(library, then bare)",
                        &schedule);
  app.flags().AddBool("check", "also fail (exit 4) when library p50 > 1.10 x bare p50 (mode both)",
                      &check);
  app.flags().AddString("role", "publisher | subscriber (internal: the subscriber process)", &role);
  if (auto code = app.Parse(argc, argv)) return *code;
  // A vanished peer must show up as a failed write, not kill the process.
  (void)::signal(SIGPIPE, SIG_IGN);

  if (role != "publisher" && role != "subscriber") {
    spdlog::error("--role '{}' is neither publisher nor subscriber", role);
    return kBadFlags;
  }
  std::vector<std::string> paths;
  if (mode == "both") {
    paths = {kLibraryPath, kBarePath};
  } else if (mode == kLibraryPath || mode == kBarePath) {
    paths = {mode};
  } else {
    spdlog::error("--mode '{}' is not both, library or bare", mode);
    return kBadFlags;
  }
  if (schedule != "sequential" && schedule != "alternating") {
    spdlog::error("--schedule '{}' is not sequential or alternating", schedule);
    return kBadFlags;
  }
  if (check && paths.size() != 2) {
    spdlog::error("--check compares both paths: it needs --mode both");
    return kBadFlags;
  }
  if (!(rate_hz > 0 && rate_hz <= 20000)) {
    spdlog::error("--rate-hz {} is outside (0, 20000]", rate_hz);
    return kBadFlags;
  }
  if (!(duration_s > 0) || rate_hz * duration_s > kMaxSamplesPerPath || rate_hz * duration_s < 1) {
    spdlog::error("--duration-s {} at {} Hz must give 1 to {} samples", duration_s, rate_hz,
                  kMaxSamplesPerPath);
    return kBadFlags;
  }

  Config config;
  const transport::NodeOptions node_options = app.NodeOptions();
  config.name = node_options.name;
  config.profiles_file = node_options.profiles_file;
  config.rate_hz = rate_hz;
  config.duration_s = duration_s;
  // Resolved once here, so both processes and both paths use the same domain and transports.
  config.domain = node_options.domain_id >= 0 ? node_options.domain_id : DomainFromEnvironment();
  if (config.domain < 0 || config.domain > 232) {
    spdlog::error("the domain id must be in 0..232 (--domain or $TENTACLE_DOMAIN)");
    return kBadFlags;
  }
  try {
    const char* env_transport = std::getenv("TENTACLE_TRANSPORT");
    config.transport = transport::ParseTransport(
        !node_options.transport.empty()                        ? node_options.transport
        : (env_transport != nullptr && *env_transport != '\0') ? std::string(env_transport)
                                                               : std::string("local"));
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return kBadFlags;
  }
  const transport::TopicQos qos = BenchQos(kLibraryTopic);
  if (qos.deadline_ms > 0 && 1000.0 / rate_hz > qos.deadline_ms) {
    spdlog::warn("at {} Hz every sample misses the {} ms deadline of the raw-EMG QoS", rate_hz,
                 qos.deadline_ms);
  }

  try {
    if (role == "subscriber") return RunSubscriber(config, app);
    // stdout carries exactly one JSON line; anything else that prints there goes to stderr.
    const int json_fd = ::dup(STDOUT_FILENO);
    ::dup2(STDERR_FILENO, STDOUT_FILENO);
    spdlog::info("tentacle-bench-transport: {} ({}) on domain {} ({}), {} s per path at {} Hz",
                 mode, schedule, config.domain, transport::TransportName(config.transport),
                 duration_s, rate_hz);
    return RunPublisher(config, paths, schedule == "alternating", check, app, json_fd);
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return kError;
  }
}
