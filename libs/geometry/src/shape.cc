// Shape from cable pull: numerical integration of the tangent, and the closed form for checks.
#include "tentacle/geometry/shape.h"

#include <cmath>
#include <limits>
#include <vector>

namespace tentacle::geometry {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

ShapeModel::ShapeModel(const Design& design) : design_(design) {}

double ShapeModel::CableDifferenceMm(double motor_rotation_deg) const {
  return 2.0 * design_.params.pulley_radius_mm * motor_rotation_deg * kPi / 180.0;
}

double ShapeModel::STipMm(double cable_difference_mm) const {
  const double exponent = design_.b * cable_difference_mm / (2.0 * design_.params.cable_offset_mm);
  if (!(exponent > 1e-12)) return std::numeric_limits<double>::infinity();
  return design_.total_length_mm / std::expm1(exponent);
}

double ShapeModel::ThetaAt(double u_mm, double s_tip_mm) const {
  if (!std::isfinite(s_tip_mm)) return 0.0;
  // Seen from the base, the arc length from the pole is s = S_tip + L - u; the tangent has
  // turned by the integral of kappa = 1 / (b s) from the base: (1/b) ln((S_tip + L) / s).
  const double length = design_.total_length_mm;
  return std::log((s_tip_mm + length) / (s_tip_mm + length - u_mm)) / design_.b;
}

double ShapeModel::WidthAt(double u_mm) const {
  // The width scales with the spiral like the arc length from the pole: at the tip it is the
  // tip width, at the base the base width, in between proportional to the distance from the pole
  // of the undeformed design.
  const double length = design_.total_length_mm;
  const double beta_n = design_.base_width_mm / design_.tip_width_mm;
  const double s_tip_design = length / (beta_n - 1.0);  // pole -> tip of the designed spiral
  const double s = s_tip_design + length - u_mm;
  return design_.tip_width_mm * s / s_tip_design;
}

double ShapeModel::NormalWidthAt(double u_mm) const {
  return WidthAt(u_mm) / std::sqrt(1.0 + design_.b * design_.b);
}

Eigen::Vector2d ShapeModel::ClosedForm(double u_mm, double s_tip_mm, double length_mm, double b) {
  if (!std::isfinite(s_tip_mm)) return {0.0, u_mm};
  // With S = S_tip + L and theta = (1/b) ln(S / (S - u)):
  //   x = S b / (1 + b^2) [1 - e^{-b theta} (b sin theta + cos theta)]
  //   y = S b / (1 + b^2) [e^{-b theta} (sin theta - b cos theta) + b]
  const double big_s = s_tip_mm + length_mm;
  const double theta = std::log(big_s / (big_s - u_mm)) / b;
  const double k = big_s * b / (1.0 + b * b);
  const double decay = std::exp(-b * theta);
  return {k * (1.0 - decay * (b * std::sin(theta) + std::cos(theta))),
          k * (decay * (std::sin(theta) - b * std::cos(theta)) + b)};
}

void ShapeModel::ComputeShape(double motor_rotation_deg, Eigen::Ref<ShapePoints> points,
                              int substeps) const {
  const Eigen::Index n = points.rows();
  if (n < 1) return;
  const double s_tip = STipMm(CableDifferenceMm(motor_rotation_deg));
  const double length = design_.total_length_mm;
  points(0, 0) = 0.0;
  points(0, 1) = 0.0;
  if (n == 1) return;
  const double du = length / static_cast<double>(n - 1);
  // Simpson needs an even count; coarse outputs get more substeps so the accuracy does not
  // depend on how many points the caller asks for (at least 400 subintervals in all; the test
  // bounds the error against the closed form).
  int m = substeps < 1 ? 2 : 2 * substeps;
  const int wanted = static_cast<int>((400 + (n - 2)) / (n - 1));
  if (m < wanted) m = wanted + (wanted % 2);
  const double h = du / m;
  double x = 0.0;
  double y = 0.0;
  // The node shared by two intervals is evaluated once.
  double sin_start = 0.0;
  double cos_start = 1.0;
  for (Eigen::Index i = 1; i < n; ++i) {
    const double u0 = du * static_cast<double>(i - 1);
    double sx = sin_start;
    double sy = cos_start;
    for (int j = 1; j <= m; ++j) {
      const double theta = ThetaAt(std::min(u0 + h * j, length), s_tip);
      const double sin_t = std::sin(theta);
      const double cos_t = std::cos(theta);
      const double weight = j == m ? 1.0 : (j % 2 == 1 ? 4.0 : 2.0);
      sx += weight * sin_t;
      sy += weight * cos_t;
      if (j == m) {
        sin_start = sin_t;
        cos_start = cos_t;
      }
    }
    x += sx * h / 3.0;
    y += sy * h / 3.0;
    points(i, 0) = x;
    points(i, 1) = y;
  }
}

ShapeSummary ShapeModel::Summarize(double motor_rotation_deg) const {
  ShapeSummary summary;
  summary.motor_rotation_deg = motor_rotation_deg;
  summary.cable_difference_mm = CableDifferenceMm(motor_rotation_deg);
  summary.cable_pull_mm = summary.cable_difference_mm / 2.0;
  summary.s_tip_mm = STipMm(summary.cable_difference_mm);
  const double length = design_.total_length_mm;
  const double total_turn = ThetaAt(length, summary.s_tip_mm);
  summary.total_turn_deg = total_turn * 180.0 / kPi;
  constexpr int kPoints = 721;
  ShapePoints points(kPoints, 2);
  ComputeShape(motor_rotation_deg, points);
  summary.tip_mm = points.row(kPoints - 1).transpose();
  if (total_turn >= 2.0 * kPi) {
    // The last full turn of the centre line (tangent turning 2 pi up to the tip) closes a loop:
    // its area by the shoelace formula, closed by the chord, gives an equivalent diameter.
    const double s_tip = summary.s_tip_mm;
    const double big_s = s_tip + length;
    // u where the remaining turn to the tip is 2 pi: theta(L) - theta(u) = 2 pi.
    const double u_loop = big_s - s_tip * std::exp(2.0 * kPi * design_.b);
    double area = 0.0;
    double width_sum = 0.0;
    constexpr int kLoop = 2000;
    Eigen::Vector2d first = ClosedForm(std::max(0.0, u_loop), s_tip, length, design_.b);
    Eigen::Vector2d previous = first;
    for (int i = 1; i <= kLoop; ++i) {
      const double u = u_loop + (length - u_loop) * i / kLoop;
      Eigen::Vector2d p = ClosedForm(u, s_tip, length, design_.b);
      area += previous.x() * p.y() - p.x() * previous.y();
      width_sum += NormalWidthAt(u);
      previous = p;
    }
    area += previous.x() * first.y() - first.x() * previous.y();
    area = std::fabs(area) / 2.0;
    summary.loop_diameter_mm = 2.0 * std::sqrt(area / kPi);
    summary.object_diameter_mm = std::max(0.0, summary.loop_diameter_mm - width_sum / kLoop);
  }
  return summary;
}

}  // namespace tentacle::geometry
