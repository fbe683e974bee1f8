// tentacle-actuation's config file (tentacle.config.ActuationServiceConfig, deploy/<rig>/
// actuation.txtpb) into the plain configs of the Actuator and the XM430 servo pair.
#pragma once

#include <string>

#include "tentacle/actuation/actuator.h"
#include "tentacle/config/actuation_service.pb.h"
#include "tentacle/dynamixel/xm430_servo_pair.h"

namespace tentacle::actuation {

/// Fills both; returns empty when the config is valid, otherwise the offending field (as the
/// file names it) and its range. `command_deadline_s`: the velocity_command topic's deadline,
/// the command timeout when command_timeout_ms is 0.
std::string FromConfig(const config::ActuationServiceConfig& in, double command_deadline_s,
                       ActuatorConfig& actuator, dynamixel::Xm430ServoPairConfig& servos);

struct PlainConfigs {
  ActuatorConfig actuator;
  dynamixel::Xm430ServoPairConfig servos;
};
/// The same, throwing config::ConfigError naming the field (after "defaults: " when `path`, the
/// config file, is empty).
PlainConfigs ToPlainConfigs(const config::ActuationServiceConfig& in, double command_deadline_s,
                            const std::string& path);

}  // namespace tentacle::actuation
