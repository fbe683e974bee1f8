// Process states and the two renderings of the monitor.
#include "tentacle/monitor/health_board.h"

#include <cstdio>
#include <sstream>

namespace tentacle::monitor {

namespace {

constexpr double kStaleIntervals = 2.5;

std::string Fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  return buffer;
}

std::string Latency(double us) {
  if (us <= 0) return "-";
  if (us >= 100000) return Fixed(us / 1000.0, 0) + "ms";
  if (us >= 10000) return Fixed(us / 1000.0, 1) + "ms";
  return Fixed(us, 0);
}

std::string Pad(const std::string& text, std::size_t width, bool right = false) {
  if (text.size() >= width) return text.substr(0, width);
  std::string pad(width - text.size(), ' ');
  return right ? pad + text : text + pad;
}

}  // namespace

const char* StateName(ProcessState state) {
  switch (state) {
    case ProcessState::kAlive:
      return "alive";
    case ProcessState::kStale:
      return "stale";
    case ProcessState::kGone:
      return "gone";
  }
  return "?";
}

void HealthBoard::OnReport(ProcessReport report, std::uint64_t publication_id,
                           std::int64_t now_ns) {
  auto& entry = processes_[report.process];
  entry.report = std::move(report);
  entry.last_report_ns = now_ns;
  entry.publication_id = publication_id;
  entry.state = ProcessState::kAlive;
  entry.gone_since_ns = 0;
}

void HealthBoard::OnLiveliness(std::uint64_t publication_id, bool alive, std::int64_t now_ns) {
  for (auto& [name, entry] : processes_) {
    if (entry.publication_id != publication_id) continue;
    if (!alive && entry.state != ProcessState::kGone) {
      entry.state = ProcessState::kGone;
      entry.gone_since_ns = now_ns;
    }
  }
}

void HealthBoard::Tick(std::int64_t now_ns) {
  for (auto& [name, entry] : processes_) {
    if (entry.state == ProcessState::kGone) continue;
    const double age_s = static_cast<double>(now_ns - entry.last_report_ns) / 1e9;
    const double limit_s = kStaleIntervals * std::max(0.1, entry.report.report_interval_s);
    entry.state = age_s > limit_s ? ProcessState::kStale : ProcessState::kAlive;
  }
}

nlohmann::json HealthBoard::ToJson(int domain, std::int64_t now_ns) const {
  nlohmann::json out;
  out["domain"] = domain;
  out["processes"] = nlohmann::json::array();
  for (const auto& [name, entry] : processes_) {
    const ProcessReport& r = entry.report;
    nlohmann::json p;
    p["process"] = r.process;
    p["host"] = r.host;
    p["pid"] = r.pid;
    p["state"] = StateName(entry.state);
    p["alive"] = entry.state == ProcessState::kAlive;
    p["uptime_s"] = r.uptime_s;
    if (!r.lifecycle.empty()) p["lifecycle"] = r.lifecycle;
    p["last_report_age_s"] = static_cast<double>(now_ns - entry.last_report_ns) / 1e9;
    if (entry.state == ProcessState::kGone) {
      p["gone_for_s"] = static_cast<double>(now_ns - entry.gone_since_ns) / 1e9;
    }
    p["endpoints"] = nlohmann::json::array();
    for (const auto& e : r.endpoints) {
      nlohmann::json j;
      j["topic"] = e.topic;
      j["role"] = e.role == telemetry::EndpointRole::kWriter ? "writer" : "reader";
      j["deadline_ms"] = e.deadline_ms;
      j["rate_hz"] = e.rate_hz;
      j["samples_total"] = e.samples_total;
      j["latency_us"] = {
          {"p50", e.latency_p50_us}, {"p99", e.latency_p99_us}, {"max", e.latency_max_us}};
      j["chain_latency_us"] = {{"p50", e.chain_latency_p50_us},
                               {"p99", e.chain_latency_p99_us},
                               {"max", e.chain_latency_max_us}};
      j["deadline_missed_total"] = e.deadline_missed_total;
      j["deadline_missed_last_s"] = e.deadline_missed_last_s;
      j["dds_deadline_missed_total"] = e.dds_deadline_missed_total;
      j["samples_lost_total"] = e.samples_lost_total;
      j["matched"] = e.matched;
      j["alive_writers"] = e.alive_writers;
      j["liveliness_lost_total"] = e.liveliness_lost_total;
      p["endpoints"].push_back(std::move(j));
    }
    p["metrics"] = nlohmann::json::array();
    for (const auto& m : r.metrics) {
      p["metrics"].push_back(
          {{"name", m.name},
           {"latency_us", {{"p50", m.p50_us}, {"p99", m.p99_us}, {"max", m.max_us}}},
           {"window_count", m.window_count},
           {"total", m.total}});
    }
    out["processes"].push_back(std::move(p));
  }
  return out;
}

std::string HealthBoard::ToTable(int domain, std::int64_t now_ns) const {
  std::ostringstream out;
  std::size_t alive = 0;
  for (const auto& [name, entry] : processes_) alive += entry.state == ProcessState::kAlive;
  out << "Tentacle monitor - domain " << domain << " - " << processes_.size() << " process(es), "
      << alive << " alive\n";
  out << Pad("PROCESS", 16) << Pad("STATE", 7) << Pad("TOPIC", 34) << Pad("ROLE", 4)
      << Pad("RATE/s", 8, true) << Pad("LAT p50", 9, true) << Pad("p99", 8, true)
      << Pad("max", 8, true) << Pad("CHAIN p99", 11, true) << Pad("MISS", 7, true)
      << Pad("1s", 5, true) << Pad("LOST", 7, true) << Pad("LIVE", 6, true) << "\n";
  for (const auto& [name, entry] : processes_) {
    const ProcessReport& r = entry.report;
    std::string state = StateName(entry.state);
    if (entry.state == ProcessState::kGone) {
      state = "GONE";
    }
    if (r.endpoints.empty()) {
      out << Pad(r.process, 16) << Pad(state, 7) << "(no endpoints)\n";
      continue;
    }
    bool first = true;
    for (const auto& e : r.endpoints) {
      const bool writer = e.role == telemetry::EndpointRole::kWriter;
      std::string topic = e.topic.rfind("tentacle/", 0) == 0 ? e.topic.substr(9) : e.topic;
      out << Pad(first ? r.process : "", 16) << Pad(first ? state : "", 7) << Pad(topic, 34)
          << Pad(writer ? "W" : "R", 4) << Pad(Fixed(e.rate_hz, 0), 8, true)
          << Pad(writer ? "" : Latency(e.latency_p50_us), 9, true)
          << Pad(writer ? "" : Latency(e.latency_p99_us), 8, true)
          << Pad(writer ? "" : Latency(e.latency_max_us), 8, true)
          << Pad(writer ? "" : Latency(e.chain_latency_p99_us), 11, true)
          << Pad(std::to_string(e.deadline_missed_total), 7, true)
          << Pad(std::to_string(e.deadline_missed_last_s), 5, true)
          << Pad(writer ? "" : std::to_string(e.samples_lost_total), 7, true)
          << Pad(writer ? std::to_string(e.matched) + "m"
                        : std::to_string(e.alive_writers) + "/" + std::to_string(e.matched),
                 6, true)
          << "\n";
      first = false;
    }
    for (const auto& m : r.metrics) {
      out << Pad(first ? r.process : "", 16) << Pad(first ? state : "", 7)
          << Pad("metric: " + m.name, 34) << Pad("M", 4)
          << Pad(std::to_string(m.window_count / 2), 8, true) << Pad(Latency(m.p50_us), 9, true)
          << Pad(Latency(m.p99_us), 8, true) << Pad(Latency(m.max_us), 8, true) << "\n";
      first = false;
    }
    if (!r.lifecycle.empty()) {
      out << Pad("", 16) << Pad("", 7) << "lifecycle: " << r.lifecycle << "\n";
    }
  }
  (void)now_ns;
  out << "latencies in us unless marked; MISS = deadline periods missed (total, last second); "
         "LIVE = alive writers/matched (R), matched readers (W); M = a latency the process "
         "measures "
         "itself (RATE = samples/s over the window)\n";
  return out.str();
}

}  // namespace tentacle::monitor
