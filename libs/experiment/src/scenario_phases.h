// Writing a session's phases (the experiments' plans): one phase of one channel's timeline.
#pragma once

#include <string>

#include "tentacle/config/scenario.pb.h"

namespace tentacle::experiment {

/// Appends a phase ramping from `start` to `end` activation over `duration_s` on `channel`, and
/// advances that channel's time `*t_s`.
inline void AddPhase(config::Scenario& scenario, int channel, const std::string& label,
                     double duration_s, double start, double end, double* t_s) {
  auto* phase = scenario.add_phases();
  phase->set_label(label);
  phase->set_channel(static_cast<std::uint32_t>(channel));
  phase->set_duration_s(duration_s);
  phase->set_start_activation(start);
  phase->set_end_activation(end);
  *t_s += duration_s;
}

}  // namespace tentacle::experiment
