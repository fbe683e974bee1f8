// Drawing of the tentacle at several motor rotations as SVG, coloured by haptic zone, with a
// scale bar: the picture of the paper's winding figure, for docs and for labs checking a design.
#pragma once

#include <string>
#include <vector>

#include "tentacle/geometry/shape.h"

namespace tentacle::geometry {

struct SvgOptions {
  double zone_span_deg = 200.0;  ///< motor rotation per haptic zone
  int zone_count = 3;
  double pixels_per_mm = 1.6;
  std::string title = "Tentacle centre line and segments by motor rotation";
};

/// Zone of a motor rotation: 0 at rest, 1..zone_count while coiling (the last zone extends to
/// the stop).
int ZoneOf(double motor_rotation_deg, double zone_span_deg, int zone_count);

/// An SVG document with one drawing of the segmented tentacle per rotation.
std::string RenderSvg(const ShapeModel& model, const std::vector<double>& motor_rotations_deg,
                      const SvgOptions& options = {});

}  // namespace tentacle::geometry
