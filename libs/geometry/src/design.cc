// Spiral design: b from the taper angle, segments along the centre-line spiral.
#include "tentacle/geometry/design.h"

#include <cmath>
#include <stdexcept>

namespace tentacle::geometry {
namespace {
constexpr double kPi = 3.14159265358979323846;
double Rad(double deg) { return deg * kPi / 180.0; }
}  // namespace

std::string DesignParams::Validate() const {
  auto bad = [](double v) { return !std::isfinite(v) || v <= 0.0; };
  if (bad(taper_angle_deg)) return "taper_angle_deg must be a positive number";
  if (taper_angle_deg >= 180.0) return "taper_angle_deg must be below 180 degrees";
  if (bad(initial_radius_mm)) return "initial_radius_mm must be a positive number";
  if (bad(step_deg)) return "step_deg must be a positive number";
  if (step_deg > 360.0) return "step_deg must be at most 360 degrees";
  if (segment_count < 1 || segment_count > 1000) return "segment_count must be in 1..1000";
  if (bad(cable_offset_mm)) return "cable_offset_mm must be a positive number";
  if (bad(pulley_radius_mm)) return "pulley_radius_mm must be a positive number";
  return {};
}

double TaperForWindingRate(double b) {
  const double e = std::exp(2.0 * kPi * b);
  return 2.0 * std::atan(b * (e - 1.0) / (std::sqrt(b * b + 1.0) * (e + 1.0)));
}

double WindingRateForTaper(double taper_rad) {
  // The taper grows monotonically with b, from 0 towards 180 degrees.
  double lo = 1e-9;
  double hi = 1.0;
  while (TaperForWindingRate(hi) < taper_rad) {
    hi *= 2.0;
    if (hi > 1e3) throw std::invalid_argument("taper_angle_deg: no spiral gives this taper");
  }
  if (!(taper_rad > TaperForWindingRate(lo))) {
    throw std::invalid_argument("taper_angle_deg: too small for a logarithmic spiral");
  }
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (TaperForWindingRate(mid) < taper_rad ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

Design ComputeDesign(const DesignParams& params) {
  const std::string problem = params.Validate();
  if (!problem.empty()) throw std::invalid_argument(problem);
  Design design;
  design.params = params;
  const double b = WindingRateForTaper(Rad(params.taper_angle_deg));
  const double step = Rad(params.step_deg);
  const double a = params.initial_radius_mm;
  const double turn = std::exp(2.0 * kPi * b);  // ratio between successive turns
  design.b = b;
  design.scale_ratio = std::exp(b * step);
  // The centre line runs midway between the spiral and its next turn: r_c = a (1 + e^{2 pi b})/2
  // e^{b theta}, itself a logarithmic spiral; its arc over one step from theta is
  // a (1 + e^{2 pi b}) sqrt(b^2 + 1) / (2 b) (e^{b step} - 1) e^{b theta}.
  const double first_length =
      a * (1.0 + turn) * std::sqrt(b * b + 1.0) / (2.0 * b) * (design.scale_ratio - 1.0);
  const double first_width = a * (turn - 1.0);  // delta(0) = a e^{2 pi b} - a
  // The model's constant cable offset is the 12th segment's (or the middle one's when shorter);
  // the other segments' offsets scale with their width.
  const int reference = std::min(12, params.segment_count);
  const double reference_width = first_width * std::pow(design.scale_ratio, reference - 1);
  const double offset_ratio = params.cable_offset_mm / reference_width;
  if (offset_ratio >= 0.5) {
    throw std::invalid_argument("cable_offset_mm: the cable would run outside the segment (" +
                                std::to_string(params.cable_offset_mm) + " mm of a " +
                                std::to_string(reference_width) + " mm wide segment)");
  }
  double cumulative = 0.0;
  for (int i = 0; i < params.segment_count; ++i) {
    Segment segment;
    const double scale = std::pow(design.scale_ratio, i);
    segment.index = i + 1;
    segment.theta_start_deg = params.step_deg * i;
    segment.theta_end_deg = params.step_deg * (i + 1);
    segment.length_mm = first_length * scale;
    segment.width_mm = first_width * scale;
    segment.cable_offset_mm = offset_ratio * segment.width_mm;
    cumulative += segment.length_mm;
    segment.cumulative_length_mm = cumulative;
    design.segments.push_back(segment);
  }
  design.total_length_mm = cumulative;
  design.max_winding_turns = params.segment_count * params.step_deg / 360.0;
  design.tip_width_mm = first_width;
  design.base_width_mm = first_width * std::pow(design.scale_ratio, params.segment_count);
  // Maximum winding: the tangent turns by max_winding_turns * 2 pi; the cable-length difference
  // 2 r theta equals twice the spool pull R phi (one cable reels in, the other pays out).
  const double total_turn_rad = 2.0 * kPi * design.max_winding_turns;
  design.max_motor_rotation_deg =
      params.cable_offset_mm * total_turn_rad / params.pulley_radius_mm * 180.0 / kPi;
  return design;
}

}  // namespace tentacle::geometry
