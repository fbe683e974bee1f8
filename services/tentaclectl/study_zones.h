// tentaclectl study zones: the paper's haptic test with a real band and a real participant
// (docs/experiments.md, "The human study"). The operator sees the randomised target zone of each
// trial and asks the participant to coil into it; when the tentacle has stopped, the operator
// types the zone the participant names; the hidden reference (the paper's LED: the zone of the
// coiling servo's rotation, from tentacle/actuation/motor_state) is shown only after the answer,
// and every trial goes to a CSV.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

#include "tentacle/transport/node.h"

namespace tentacle::tentaclectl {

struct StudyOptions {
  std::string participant;
  int trials = 30;
  std::uint64_t seed = 1;
  std::string output;        ///< the CSV (appended to when it exists)
  double stop_s = 1.0;       ///< still this long: the tentacle has stopped
  double timeout_s = 120.0;  ///< longest wait for a stop or a return to rest
};

/// Runs the study on `node`'s domain, prompting on `out` and reading answers from `in`.
/// Returns the exit code: 0 done (or quit by the operator), 1 no motor state or the CSV cannot be
/// written.
int StudyZones(transport::Node& node, const StudyOptions& options, std::istream& in,
               std::ostream& out);

/// The sim-rig session in which a simulated participant follows the same targets (the study's
/// dry run: SCENARIO=FILE bash deploy/quickstart.sh, then the study beside it).
std::string DryRunScenario(const StudyOptions& options);

}  // namespace tentacle::tentaclectl
