// Health translator.
#include "tentacle/transport/health_translate.h"

namespace tentacle::transport {

void ToHealthMsg(const telemetry::ProcessHealth& health, msg::Health& out) {
  out.process(health.process);
  out.host(health.host);
  out.pid(static_cast<std::int32_t>(health.pid));
  out.uptime_s(static_cast<float>(health.uptime_s));
  out.report_interval_s(static_cast<float>(health.report_interval_s));
  out.lifecycle(health.lifecycle.substr(0, 31));  // the IDL bound
  out.endpoints().clear();
  for (const auto& snap : health.endpoints) {
    if (out.endpoints().size() >= 64) break;  // the IDL bound
    msg::EndpointHealth e;
    e.topic(snap.topic);
    e.role(snap.role == telemetry::EndpointRole::kWriter ? msg::ROLE_WRITER : msg::ROLE_READER);
    e.deadline_ms(static_cast<float>(snap.deadline_ms));
    e.rate_hz(static_cast<float>(snap.rate_hz));
    e.samples_total(snap.samples_total);
    e.latency_p50_us(static_cast<float>(snap.latency_p50_us));
    e.latency_p99_us(static_cast<float>(snap.latency_p99_us));
    e.latency_max_us(static_cast<float>(snap.latency_max_us));
    e.chain_latency_p50_us(static_cast<float>(snap.chain_latency_p50_us));
    e.chain_latency_p99_us(static_cast<float>(snap.chain_latency_p99_us));
    e.chain_latency_max_us(static_cast<float>(snap.chain_latency_max_us));
    e.deadline_missed_total(snap.deadline_missed_total);
    e.deadline_missed_last_s(snap.deadline_missed_last_s);
    e.dds_deadline_missed_total(snap.dds_deadline_missed_total);
    e.samples_lost_total(snap.samples_lost_total);
    e.matched(snap.matched);
    e.alive_writers(snap.alive_writers);
    e.liveliness_lost_total(snap.liveliness_lost_total);
    out.endpoints().push_back(std::move(e));
  }
  out.metrics().clear();
  for (const auto& metric : health.metrics) {
    if (out.metrics().size() >= 16) break;  // the IDL bound
    msg::MetricHealth m;
    m.name(metric.name);
    m.p50_us(static_cast<float>(metric.p50_us));
    m.p99_us(static_cast<float>(metric.p99_us));
    m.max_us(static_cast<float>(metric.max_us));
    m.window_count(metric.window_count);
    m.total(metric.total);
    out.metrics().push_back(std::move(m));
  }
}

telemetry::ProcessHealth FromHealthMsg(const msg::Health& health) {
  telemetry::ProcessHealth out;
  out.process = health.process();
  out.host = health.host();
  out.pid = health.pid();
  out.uptime_s = health.uptime_s();
  out.report_interval_s = health.report_interval_s();
  out.lifecycle = health.lifecycle();
  for (const auto& e : health.endpoints()) {
    telemetry::EndpointSnapshot snap;
    snap.topic = e.topic();
    snap.role = e.role() == msg::ROLE_WRITER ? telemetry::EndpointRole::kWriter
                                             : telemetry::EndpointRole::kReader;
    snap.deadline_ms = e.deadline_ms();
    snap.rate_hz = e.rate_hz();
    snap.samples_total = e.samples_total();
    snap.latency_p50_us = e.latency_p50_us();
    snap.latency_p99_us = e.latency_p99_us();
    snap.latency_max_us = e.latency_max_us();
    snap.chain_latency_p50_us = e.chain_latency_p50_us();
    snap.chain_latency_p99_us = e.chain_latency_p99_us();
    snap.chain_latency_max_us = e.chain_latency_max_us();
    snap.deadline_missed_total = e.deadline_missed_total();
    snap.deadline_missed_last_s = e.deadline_missed_last_s();
    snap.dds_deadline_missed_total = e.dds_deadline_missed_total();
    snap.samples_lost_total = e.samples_lost_total();
    snap.matched = e.matched();
    snap.alive_writers = e.alive_writers();
    snap.liveliness_lost_total = e.liveliness_lost_total();
    out.endpoints.push_back(std::move(snap));
  }
  for (const auto& m : health.metrics()) {
    telemetry::MetricSnapshot metric;
    metric.name = m.name();
    metric.p50_us = m.p50_us();
    metric.p99_us = m.p99_us();
    metric.max_us = m.max_us();
    metric.window_count = m.window_count();
    metric.total = m.total();
    out.metrics.push_back(std::move(metric));
  }
  return out;
}

}  // namespace tentacle::transport
