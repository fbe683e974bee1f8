// The plant through a scenario offline (no pty, no clock), for tentacle-plant-trace: the user's
// effort becomes a goal velocity through libs/control's velocity law, as in the paper (nothing
// below 30 % of MVC, then proportional up to the velocity limit at 100 %, stopped at the travel
// limits); phases labelled "uncoil" drive the other way, "flick" phases (the one-channel
// direction toggle) and the calibration at the start do not move the tentacle. The coiling
// servo's current is recorded at the driver's read rate, raw and through the detector's
// low-pass (detection::ButterworthLowPass).
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "tentacle/config/scenario.pb.h"
#include "tentacle/plant/plant.h"

namespace tentacle::sim_dynamixel {

struct TraceOptions {
  double max_velocity_rad_s = 7.9;  ///< Velocity Limit 330 x 0.229 rpm
  double rate_hz = 500.0;           ///< the actuation loop's read rate
  double cutoff_hz = 5.0;           ///< low-pass of the plotted current
  double travel_limit_deg = 600.0;  ///< maximum winding
};

/// One sample at the read rate.
struct TraceRow {
  double t_s, goal_rad_s, motor_deg, velocity_rad_s, current_ma, filtered_ma, current2_ma;
  bool contact;
};

struct Trace {
  std::vector<TraceRow> rows;
  double calibration_end_s = 0.0;
  double plot_end_s = 0.0;          ///< the first "relax" after the calibration, or the end
  double contact_s = std::nan("");  ///< first contact, NaN without one
};

/// Steps the plant through every phase of `scenario` at 1 kHz.
Trace RunTrace(const config::Scenario& scenario, const plant::PlantParams& params,
               const TraceOptions& options);

/// Mean of the raw (or filtered) current over [t0, t1), mA; NaN without samples.
double MeanOver(const Trace& trace, double t0, double t1, bool filtered);

/// Least-squares slope of the raw current over [t0, t1), mA/s.
double SlopeOver(const Trace& trace, double t0, double t1);

/// RMS of raw minus filtered current over [t0, t1), mA (the noise the filter takes away).
double NoiseOver(const Trace& trace, double t0, double t1);

}  // namespace tentacle::sim_dynamixel
