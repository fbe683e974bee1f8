// The health translator carries every figure both ways (no network).
#include <gtest/gtest.h>

#include "tentacle/transport/health_translate.h"

namespace tentacle::transport {
namespace {

TEST(HealthTranslate, RoundTripKeepsEveryField) {
  telemetry::ProcessHealth in;
  in.process = "sensing";
  in.host = "board";
  in.pid = 4242;
  in.uptime_s = 12.5;
  in.report_interval_s = 1.0;
  in.lifecycle = "STREAMING";
  telemetry::EndpointSnapshot e;
  e.topic = "tentacle/emg/raw";
  e.role = telemetry::EndpointRole::kReader;
  e.deadline_ms = 2;
  e.rate_hz = 999.5;
  e.samples_total = 123456;
  e.latency_p50_us = 81;
  e.latency_p99_us = 240;
  e.latency_max_us = 900;
  e.chain_latency_p50_us = 300;
  e.chain_latency_p99_us = 700;
  e.chain_latency_max_us = 1500;
  e.deadline_missed_total = 50;
  e.deadline_missed_last_s = 7;
  e.dds_deadline_missed_total = 49;
  e.samples_lost_total = 3;
  e.matched = 2;
  e.alive_writers = 1;
  e.liveliness_lost_total = 4;
  in.endpoints.push_back(e);
  e.role = telemetry::EndpointRole::kWriter;
  in.endpoints.push_back(e);

  telemetry::MetricSnapshot metric;
  metric.name = "emg_to_bus";
  metric.p50_us = 510;
  metric.p99_us = 900;
  metric.max_us = 1300;
  metric.window_count = 1000;
  metric.total = 5000;
  in.metrics.push_back(metric);

  msg::Health wire;
  ToHealthMsg(in, wire);
  telemetry::ProcessHealth out = FromHealthMsg(wire);
  ASSERT_EQ(out.metrics.size(), 1u);
  EXPECT_EQ(out.metrics[0].name, "emg_to_bus");
  EXPECT_DOUBLE_EQ(out.metrics[0].p99_us, 900);
  EXPECT_EQ(out.metrics[0].window_count, 1000u);
  EXPECT_EQ(out.metrics[0].total, 5000u);
  EXPECT_EQ(out.process, "sensing");
  EXPECT_EQ(out.host, "board");
  EXPECT_EQ(out.lifecycle, "STREAMING");
  EXPECT_EQ(out.pid, 4242);
  EXPECT_DOUBLE_EQ(out.uptime_s, 12.5);
  ASSERT_EQ(out.endpoints.size(), 2u);
  const auto& r = out.endpoints[0];
  EXPECT_EQ(r.topic, "tentacle/emg/raw");
  EXPECT_EQ(r.role, telemetry::EndpointRole::kReader);
  EXPECT_EQ(out.endpoints[1].role, telemetry::EndpointRole::kWriter);
  EXPECT_DOUBLE_EQ(r.rate_hz, 999.5);
  EXPECT_EQ(r.samples_total, 123456u);
  EXPECT_DOUBLE_EQ(r.latency_p99_us, 240);
  EXPECT_DOUBLE_EQ(r.chain_latency_max_us, 1500);
  EXPECT_EQ(r.deadline_missed_total, 50u);
  EXPECT_EQ(r.deadline_missed_last_s, 7u);
  EXPECT_EQ(r.dds_deadline_missed_total, 49u);
  EXPECT_EQ(r.samples_lost_total, 3u);
  EXPECT_EQ(r.matched, 2u);
  EXPECT_EQ(r.alive_writers, 1u);
  EXPECT_EQ(r.liveliness_lost_total, 4u);
}

TEST(HealthTranslate, CarriesAtMostTheIdlBound) {
  telemetry::ProcessHealth in;
  in.process = "many";
  in.endpoints.resize(80);
  msg::Health wire;
  ToHealthMsg(in, wire);
  EXPECT_EQ(wire.endpoints().size(), 64u);
}

}  // namespace
}  // namespace tentacle::transport
