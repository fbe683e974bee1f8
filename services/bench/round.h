// One measured round of the publisher process: the paths of the round set up in both
// processes, then published at the configured rate (round.cc).
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "bench.h"
#include "child_process.h"

namespace tentacle::bench {

// One round: the paths of `round` are set up together in both processes and measured for
// --duration-s each. A single path is published in one go; several take turns in slices of
// `slice` (alternating schedule), each slice opened by a short uncounted warm-up so that the
// first samples after the path sat idle do not stand for a continuous stream.
json RunRound(const std::vector<std::string>& round, std::chrono::nanoseconds slice,
              const Config& config, ChildProcess& child, const app::App& app);

}  // namespace tentacle::bench
