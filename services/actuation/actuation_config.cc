// Config file -> Actuator and XM430 configs.
#include "actuation_config.h"

#include <algorithm>

#include "tentacle/config/text_config.h"

namespace tentacle::actuation {

std::string FromConfig(const config::ActuationServiceConfig& c, double command_deadline_s,
                       ActuatorConfig& actuator, dynamixel::Xm430ServoPairConfig& servos) {
  if (!(c.command_timeout_ms() >= 0 && c.command_timeout_ms() <= 1000)) {
    return "command_timeout_ms: outside [0, 1000] (0: the topic's deadline)";
  }
  if (!(c.max_coil_deg() > 0 && c.max_coil_deg() <= 3600)) return "max_coil_deg: outside (0, 3600]";
  servos.device = c.device();
  servos.baud = static_cast<int>(std::min<std::uint32_t>(c.baud(), 0x7FFFFFFF));
  // IDs above 255 become 255, which Validate() refuses.
  servos.ids = {static_cast<std::uint8_t>(std::min<std::uint32_t>(c.coil_id(), 255)),
                static_cast<std::uint8_t>(std::min<std::uint32_t>(c.release_id(), 255))};
  servos.reply_timeout_ms = c.reply_timeout_ms();
  servos.bus_watchdog_ms = c.bus_watchdog_ms();
  servos.velocity_limit_rad_s = c.velocity_limit_rad_s();
  servos.profile_acceleration_rad_s2 = c.profile_acceleration_rad_s2();
  servos.fast_sync_read = c.fast_sync_read();
  servos.return_delay_us = c.return_delay_us();

  GateConfig& g = actuator.gate;
  g.command_timeout_s =
      c.command_timeout_ms() > 0 ? c.command_timeout_ms() / 1000.0 : command_deadline_s;
  g.max_coil_deg = c.max_coil_deg();
  g.extension_tolerance_deg = c.extension_tolerance_deg();
  g.velocity_limit_rad_s = c.velocity_limit_rad_s();
  g.coil_servo_sign = c.coil_servo_sign();
  g.release_servo_sign = c.release_servo_sign();
  actuator.bus_rate_hz = c.bus_rate_hz();
  actuator.max_consecutive_bus_errors = c.max_consecutive_bus_errors();
  actuator.bus_fault_after_ms = c.bus_fault_after_ms();
  actuator.reconnect_period_s = c.reconnect_period_s();
  actuator.slow_read_period_s = c.slow_read_period_s();
  actuator.auto_activate = c.auto_activate();

  std::string problem = servos.Validate();
  if (problem.empty()) problem = actuator.Validate();
  return problem;
}

PlainConfigs ToPlainConfigs(const config::ActuationServiceConfig& in, double command_deadline_s,
                            const std::string& path) {
  PlainConfigs out;
  const std::string problem = FromConfig(in, command_deadline_s, out.actuator, out.servos);
  if (!problem.empty()) throw config::ConfigError((path.empty() ? "defaults: " : "") + problem);
  return out;
}

}  // namespace tentacle::actuation
