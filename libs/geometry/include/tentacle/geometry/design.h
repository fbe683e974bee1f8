// The tentacle's logarithmic-spiral design (paper section "Biomimetic Design of the Tentacle"):
// from the taper angle, the initial radius, the discretisation step and the segment count, the
// winding rate b, the scale ratio between segments and the table of every segment.
//
// Two of the paper's equations do not reproduce its device when read literally; docs/geometry.md
// derives the forms used here (taper angle in the b equation, centre-line segment length).
#pragma once

#include <string>
#include <vector>

namespace tentacle::geometry {

/// Design parameters. Defaults reproduce the paper's device.
struct DesignParams {
  double taper_angle_deg = 10.0;   ///< angle between the two edges of the tapered tentacle
  double initial_radius_mm = 5.0;  ///< a: radius of the inner spiral at theta = 0
  double step_deg = 30.0;          ///< discretisation step: spiral angle spanned by one segment
  int segment_count = 24;
  /// Cable offset from the centre line at the 12th segment (the model's constant r), mm.
  double cable_offset_mm = 10.0;
  /// Radius of the cable spool on each servo horn, mm. With r = 10 mm, 12 mm puts maximum
  /// coiling (two turns) at 600 degrees of motor rotation (docs/geometry.md).
  double pulley_radius_mm = 12.0;

  /// Empty when the design is possible, otherwise what is wrong with which parameter.
  std::string Validate() const;
};

/// One segment, numbered from the tip (1) to the base (segment_count).
struct Segment {
  int index = 0;
  double theta_start_deg = 0.0;  ///< spiral angle where the segment starts (tip side)
  double theta_end_deg = 0.0;
  double length_mm = 0.0;             ///< along the centre line
  double width_mm = 0.0;              ///< thickness delta at the segment's tip-side face
  double cable_offset_mm = 0.0;       ///< cable distance from the centre line, scaled with width
  double cumulative_length_mm = 0.0;  ///< from the tip to this segment's base-side face
};

struct Design {
  DesignParams params;
  double b = 0.0;            ///< winding rate of r = a e^{b theta}
  double scale_ratio = 0.0;  ///< beta = e^{b step}: each segment is beta times the previous one
  double total_length_mm = 0.0;
  double max_winding_turns = 0.0;       ///< segment_count * step / 360
  double max_motor_rotation_deg = 0.0;  ///< motor rotation that reaches maximum winding
  double tip_width_mm = 0.0;
  double base_width_mm = 0.0;
  std::vector<Segment> segments;  ///< tip first
};

/// Winding rate b for a taper angle (rad): solves
/// taper = 2 atan(b (e^{2 pi b} - 1) / (sqrt(b^2 + 1) (e^{2 pi b} + 1))) by bisection.
/// Throws std::invalid_argument for a taper outside what the spiral can give.
double WindingRateForTaper(double taper_rad);

/// The taper angle (rad) a winding rate gives (the inverse of WindingRateForTaper).
double TaperForWindingRate(double b);

/// Computes the design; throws std::invalid_argument naming the bad parameter.
Design ComputeDesign(const DesignParams& params);

}  // namespace tentacle::geometry
