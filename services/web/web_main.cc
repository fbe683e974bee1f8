// tentacle-web: the live view of a domain in a browser, off the real-time path (docs/web.md). One
// port serves the dashboard's files (--assets) over HTTP and the Foxglove WebSocket protocol
// (libs/web), which advertises every Tentacle topic of the catalog generated from idl/ as a `cdr`
// channel with its omgidl schema, so Foxglove and Lichtblick decode the live samples with nothing
// of ours installed. While a client watches a topic, one observer reader of it (the recorder's
// QoS: nothing in the rig ever waits for it) hands each sample's payload, as received, to the
// server, which sends it to the clients subscribed to that topic; an unwatched topic has no
// reader at all. The dashboard (the page at /) is one more channel, `tentacle/web/dashboard`,
// of JSON frames at 25 Hz made by libs/dashboard from the drawn topics (dashboard_feed.h);
// with --recording FILE it plays that recording instead of the live domain.
#include <unistd.h>

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "dashboard_feed.h"
#include "tentacle/app/service.h"
#include "tentacle/config/detection_service.pb.h"
#include "tentacle/config/text_config.h"
#include "tentacle/detection/contact_detector_settings.h"
#include "tentacle/msg/topic_catalog.h"
#include "tentacle/recording/delivery_batcher.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/node.h"
#include "tentacle/web/server.h"

namespace {

namespace transport = tentacle::transport;
namespace web = tentacle::web;
namespace web_service = tentacle::web_service;

struct WebOptions {
  std::string bind = "127.0.0.1";
  int port = 8765;
  std::string assets;
  std::string recording;         // --recording: play this MCAP file instead of the live domain
  std::string detection_config;  // --detection-config: the rig's tentacle-detection file
};

// The mirrored detector of the dashboard: tentacle-detection's, from its config file (its
// defaults without one).
tentacle::dashboard::ModelOptions ModelOptionsOf(const WebOptions& o) {
  tentacle::dashboard::ModelOptions options;
  // 40 ms buckets: 50 points/s per signal (its lowest and highest of each bucket), about one per
  // pixel of a 10 s plot 500-600 px wide, which keeps a tab redrawing its plots 25 times a second
  // light, in software rendering too (docs/web.md).
  options.bucket_s = 0.04;
  tentacle::config::DetectionServiceConfig config;
  if (!o.detection_config.empty()) tentacle::config::LoadTextFile(o.detection_config, config);
  options.detector = tentacle::detection::ContactDetectorConfigFromSettings(config.detector());
  options.coil_only = config.coil_only();
  if (config.motor_ids_size() > 0) {
    options.detector_motors.assign(config.motor_ids().begin(), config.motor_ids().end());
  }
  return options;
}

// The build's (or the installation's) share folder beside bin/: <bin>/../share/tentacle-web.
std::string DefaultAssets() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  return (exe.parent_path().parent_path() / "share" / "tentacle-web").lexically_normal().string();
}

std::string CheckOptions(const WebOptions& o) {
  if (o.port < 0 || o.port > 65535) return "--port: 0..65535 (0: any free port)";
  std::error_code ec;
  if (!o.assets.empty() && !std::filesystem::is_directory(o.assets, ec)) {
    return "--assets: '" + o.assets + "' is not a folder";
  }
  if (!o.recording.empty() && !std::filesystem::is_regular_file(o.recording, ec)) {
    return "--recording: '" + o.recording + "' is not a file";
  }
  return "";
}

class WebService {
 public:
  WebService(tentacle::app::App& app, transport::Node& node, const WebOptions& o)
      : app_(app),
        node_(node),
        model_options_(ModelOptionsOf(o)),
        live_(o.recording.empty() ? std::make_unique<web_service::LiveSource>(node) : nullptr),
        recording_(o.recording.empty()
                       ? nullptr
                       : std::make_unique<web_service::RecordingSource>(o.recording)),
        server_(ServerOptionsOf(o, this)) {
    // Held while the channels are added: a client's subscribe that comes in between waits here.
    std::lock_guard<std::mutex> lock(readers_mutex_);
    web_service::FeedClock& clock =
        live_ ? static_cast<web_service::FeedClock&>(*live_) : *recording_;
    feed_ = std::make_unique<web_service::DashboardFeed>(server_, model_options_, clock,
                                                         node.domain_id());
    if (live_) live_->Attach(*feed_);
    if (recording_) recording_->Attach(*feed_);
    // A recording shows on the dashboard only: the live topics would be another session's.
    if (live_) {
      for (const auto& entry : tentacle::msg::kTopicCatalog) {
        const std::uint32_t channel =
            server_.AddChannel(entry.topic, "cdr", entry.type_name, entry.idl, "omgidl");
        topics_[channel] = entry.topic;
      }
    }
    const std::string host = o.bind == "0.0.0.0" ? "127.0.0.1" : o.bind;
    const std::string where = host + ":" + std::to_string(server_.port());
    spdlog::info("tentacle-web: http://{}/ (Foxglove: ws://{}) serving {}{}", where, where,
                 live_ ? std::to_string(topics_.size()) + " topic(s) and the dashboard"
                       : "the dashboard of " + o.recording,
                 o.assets.empty() ? "" : ", files from " + o.assets);
  }

  void Run() {
    while (!app_.WaitFor(std::chrono::milliseconds(200))) {
    }
    {
      std::lock_guard<std::mutex> lock(readers_mutex_);
      stopping_ = true;
      readers_.clear();  // no Publish after this
    }
    // Nothing feeds the dashboard, then its frames stop: the sources and the feed end before
    // the server does.
    if (live_) live_->Stop();
    if (recording_) recording_->Stop();
    feed_->SetWatched(false);
    spdlog::info("tentacle-web: {} dashboard frame(s) sent{}", feed_->frames_sent(),
                 feed_->undecodable() > 0
                     ? fmt::format(", {} sample(s) not of their type ignored", feed_->undecodable())
                     : std::string());
    const auto c = server_.counts();
    const double cpu_s = transport::ProcessCpuSeconds();
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
    spdlog::info(
        "tentacle-web: {} client(s) served ({} refused, {} closed for not reading, {} for bad "
        "input), {} message(s) sent, {} dropped, {} HTTP request(s); CPU {:.2f} s in {:.1f} s "
        "({:.1f} % of a core)",
        c.clients_connected, c.clients_refused, c.clients_closed_slow, c.clients_closed_bad_input,
        c.messages_sent, c.samples_dropped, c.http_requests, cpu_s, wall_s, 100.0 * cpu_s / wall_s);
  }

 private:
  static web::ServerOptions ServerOptionsOf(const WebOptions& o, WebService* service) {
    web::ServerOptions options;
    options.bind_address = o.bind;
    options.port = static_cast<std::uint16_t>(o.port);
    options.assets_dir = o.assets;
    options.on_demand = [service](std::uint32_t channel, bool watched) {
      service->OnDemand(channel, watched);
    };
    if (!o.recording.empty()) {
      options.http_api = [service](std::string_view method, std::string_view resource,
                                   const std::string& body) {
        const std::string_view path = resource.substr(0, resource.find('?'));
        if (path != "/api/playback") {
          web::HttpReply reply;
          reply.status = 404;
          reply.body = "not found: the API is /api/playback\n";
          return reply;
        }
        return service->recording_->Control(method, body);
      };
    }
    return options;
  }

  // A topic's reader exists only while a client watches it: unwatched, the rig's samples never
  // reach this process (no delivery, no wake-up), so an idle live view costs nearly nothing.
  // On the server's thread; creating a reader takes a few ms there.
  void OnDemand(std::uint32_t channel, bool watched) {
    std::lock_guard<std::mutex> lock(readers_mutex_);
    if (stopping_ || !feed_) return;
    if (channel == feed_->channel()) {
      // The readers first, then the frames; the frames stop before the readers go.
      if (watched && live_) live_->SetWatched(true);
      if (watched && recording_) recording_->SetWatched(true);
      feed_->SetWatched(watched);
      if (!watched && live_) live_->SetWatched(false);
      return;
    }
    const auto topic = topics_.find(channel);
    if (topic == topics_.end()) return;  // not a DDS channel of ours
    if (!watched) {
      readers_.erase(channel);
      return;
    }
    readers_[channel] = node_.CreateRawReader(
        topic->second,
        [this, channel](const transport::SerializedSample& sample, const transport::ReceiveInfo&) {
          const std::int64_t start_ns = transport::MonotonicNs();
          server_.Publish(channel, static_cast<std::uint64_t>(transport::RealtimeNs()), sample.data,
                          sample.size);
          // The recorder's batching of the receive threads' wake-ups (libs/recording): one per
          // 20 ms instead of one per sample, for at most 20 ms of delay on a screen.
          tentacle::recording::DeliveryBatcher::ForThisThread(std::chrono::milliseconds(20))
              .AfterDelivery(start_ns);
        },
        transport::ObserverReaderOptions(topic->second));
  }

  tentacle::app::App& app_;
  transport::Node& node_;
  const std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
  std::mutex readers_mutex_;
  std::map<std::uint32_t, std::string_view> topics_;  // channel id -> catalog topic
  std::map<std::uint32_t, std::unique_ptr<transport::RawReader>> readers_;  // watched channels
  bool stopping_ = false;
  tentacle::dashboard::ModelOptions model_options_;
  std::unique_ptr<web_service::LiveSource> live_;            // the live domain, or
  std::unique_ptr<web_service::RecordingSource> recording_;  // --recording
  // Its thread (on_demand, http_api) uses the members above; Run() empties readers_ and stops
  // the sources and the feed before it goes.
  web::FoxgloveServer server_;
  std::unique_ptr<web_service::DashboardFeed> feed_;  // publishes on server_: made after it
};

}  // namespace

int main(int argc, char** argv) {
  tentacle::app::App app("tentacle-web",
                         "Serves the live rig to a browser: the dashboard and the Foxglove "
                         "WebSocket protocol on one port.");
  WebOptions o;
  o.assets = DefaultAssets();
  auto& f = app.flags();
  f.AddString("bind", "address to listen on (0.0.0.0: every interface; default loopback only)",
              &o.bind);
  f.AddInt("port", "TCP port of HTTP and WebSocket (0: any free port, printed)", &o.port);
  f.AddString("assets",
              "folder of the files served over HTTP (default: <bin>/../share/tentacle-web)",
              &o.assets);
  f.AddString("recording",
              "serve the dashboard of this MCAP recording (tentacle-record's), with play, pause, "
              "seek and rate, instead of the live domain",
              &o.recording);
  f.AddString("detection-config",
              "tentacle-detection's config file, for the detector the dashboard mirrors to draw "
              "the slope and threshold (default: the detector's defaults)",
              &o.detection_config);
  // No real time: a browser's view is never part of the loop, and its threads (Asio's, the DDS
  // readers') must not take a core from the loop's processes.
  return tentacle::app::RunServiceWithoutConfig<WebService>(
      app, argc, argv, [&] { return CheckOptions(o); }, o);
}
