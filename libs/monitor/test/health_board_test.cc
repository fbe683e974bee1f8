// The monitor's process states and renderings, without a network.
#include <gtest/gtest.h>

#include "tentacle/monitor/health_board.h"

namespace tentacle::monitor {
namespace {

constexpr std::int64_t kS = 1'000'000'000;

ProcessReport Report(const std::string& name, std::uint64_t missed) {
  ProcessReport r;
  r.process = name;
  r.host = "host";
  r.pid = 7;
  r.report_interval_s = 1.0;
  telemetry::EndpointSnapshot e;
  e.topic = "tentacle/emg/raw";
  e.role = telemetry::EndpointRole::kReader;
  e.rate_hz = 1000;
  e.latency_p50_us = 80;
  e.latency_p99_us = 200;
  e.latency_max_us = 400;
  e.deadline_missed_total = missed;
  e.deadline_missed_last_s = static_cast<std::uint32_t>(missed);
  e.matched = 1;
  e.alive_writers = 1;
  r.endpoints.push_back(e);
  return r;
}

TEST(HealthBoard, AliveThenGoneOnLivelinessLoss) {
  HealthBoard board;
  board.OnReport(Report("sub", 0), 11, 1 * kS);
  board.Tick(1 * kS);
  EXPECT_EQ(board.processes().at("sub").state, ProcessState::kAlive);
  board.OnLiveliness(99, false, 2 * kS);  // someone else's writer
  EXPECT_EQ(board.processes().at("sub").state, ProcessState::kAlive);
  board.OnLiveliness(11, false, 2 * kS);
  EXPECT_EQ(board.processes().at("sub").state, ProcessState::kGone);
  board.Tick(3 * kS);
  EXPECT_EQ(board.processes().at("sub").state, ProcessState::kGone);
  auto json = board.ToJson(5, 3 * kS);
  EXPECT_EQ(json["processes"][0]["state"], "gone");
  EXPECT_EQ(json["processes"][0]["alive"], false);
  EXPECT_DOUBLE_EQ(json["processes"][0]["gone_for_s"].get<double>(), 1.0);
  // A restarted process (new writer) is alive again.
  board.OnReport(Report("sub", 0), 12, 4 * kS);
  EXPECT_EQ(board.processes().at("sub").state, ProcessState::kAlive);
}

TEST(HealthBoard, StaleWithoutReports) {
  HealthBoard board;
  board.OnReport(Report("pub", 0), 1, 0);
  board.Tick(2 * kS);
  EXPECT_EQ(board.processes().at("pub").state, ProcessState::kAlive);
  board.Tick(3 * kS);
  EXPECT_EQ(board.processes().at("pub").state, ProcessState::kStale);
  board.OnReport(Report("pub", 0), 1, 3 * kS);
  EXPECT_EQ(board.processes().at("pub").state, ProcessState::kAlive);
}

TEST(HealthBoard, JsonCarriesEndpointFigures) {
  HealthBoard board;
  board.OnReport(Report("sub", 51), 1, 0);
  auto json = board.ToJson(9, 0);
  EXPECT_EQ(json["domain"], 9);
  const auto& e = json["processes"][0]["endpoints"][0];
  EXPECT_EQ(e["topic"], "tentacle/emg/raw");
  EXPECT_EQ(e["role"], "reader");
  EXPECT_EQ(e["deadline_missed_total"], 51);
  EXPECT_EQ(e["deadline_missed_last_s"], 51);
  EXPECT_DOUBLE_EQ(e["latency_us"]["p99"].get<double>(), 200.0);
  EXPECT_DOUBLE_EQ(e["rate_hz"].get<double>(), 1000.0);
}

TEST(HealthBoard, MetricsInJsonAndTable) {
  HealthBoard board;
  ProcessReport r = Report("actuation", 0);
  telemetry::MetricSnapshot m;
  m.name = "emg_to_bus";
  m.p50_us = 400;
  m.p99_us = 800;
  m.max_us = 1200;
  m.window_count = 60;
  r.metrics.push_back(m);
  board.OnReport(r, 1, 0);
  auto json = board.ToJson(1, 0);
  EXPECT_EQ(json["processes"][0]["metrics"][0]["name"], "emg_to_bus");
  EXPECT_DOUBLE_EQ(json["processes"][0]["metrics"][0]["latency_us"]["p99"].get<double>(), 800.0);
  EXPECT_NE(board.ToTable(1, 0).find("metric: emg_to_bus"), std::string::npos);
  EXPECT_FALSE(json["processes"][0].contains("lifecycle"));  // a service without one
  r.lifecycle = "FAULT";
  board.OnReport(r, 1, 0);
  EXPECT_EQ(board.ToJson(1, 0)["processes"][0]["lifecycle"], "FAULT");
  EXPECT_NE(board.ToTable(1, 0).find("lifecycle: FAULT"), std::string::npos);
}

TEST(HealthBoard, TableShowsEveryProcessAndTopic) {
  HealthBoard board;
  board.OnReport(Report("alpha", 3), 1, 0);
  board.OnReport(Report("beta", 0), 2, 0);
  board.OnLiveliness(2, false, 0);
  std::string table = board.ToTable(4, 0);
  EXPECT_NE(table.find("domain 4"), std::string::npos);
  EXPECT_NE(table.find("alpha"), std::string::npos);
  EXPECT_NE(table.find("beta"), std::string::npos);
  EXPECT_NE(table.find("GONE"), std::string::npos);
  EXPECT_NE(table.find("emg/raw"), std::string::npos);
  EXPECT_NE(table.find("2 process(es), 1 alive"), std::string::npos);
}

}  // namespace
}  // namespace tentacle::monitor
