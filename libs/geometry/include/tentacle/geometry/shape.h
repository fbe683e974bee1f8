// The shape of the tentacle in the xy plane from the motor rotation (paper section "Kinematic
// Modeling in the XY Plane"): motor rotation -> cable-length difference -> S_tip -> theta(u) ->
// x(u), y(u), with the curvature kappa(s) = 1 / (b s) of a logarithmic spiral and s measured from
// the spiral's pole (the virtual tip).
//
// Frame: the base is at the origin with its tangent along +y; coiling turns the tentacle
// clockwise (towards +x). The paper writes theta(u) from the tip; here u runs from the base,
// which is the same curve seen from the fixed end (docs/geometry.md).
#pragma once

#include <Eigen/Core>

#include "tentacle/geometry/design.h"

namespace tentacle::geometry {

/// Points of a centre line: row i is (x_mm, y_mm), base first.
using ShapePoints = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

struct ShapeSummary {
  double motor_rotation_deg = 0.0;
  double cable_difference_mm = 0.0;  ///< delta l: difference of the two cable lengths
  double cable_pull_mm = 0.0;        ///< spool pull of one cable: delta l / 2
  double s_tip_mm = 0.0;             ///< arc length pole -> tip; infinite when straight
  double total_turn_deg = 0.0;       ///< tangent rotation base -> tip
  Eigen::Vector2d tip_mm = Eigen::Vector2d::Zero();
  /// Diameter of the loop the coiled tentacle encloses (centre line, equivalent-area circle of
  /// its last full turn); 0 while the tentacle turns by less than 360 degrees.
  double loop_diameter_mm = 0.0;
  /// The loop minus the tentacle's own width along it: the smallest object it can wrap.
  double object_diameter_mm = 0.0;
};

class ShapeModel {
 public:
  explicit ShapeModel(const Design& design);

  const Design& design() const { return design_; }

  /// Cable-length difference for a motor rotation: 2 R phi (one cable in, one out), mm.
  double CableDifferenceMm(double motor_rotation_deg) const;
  /// Arc length from the pole to the tip, S_tip = L / (e^{b dl / 2r} - 1); +inf at dl <= 0.
  double STipMm(double cable_difference_mm) const;

  /// Centre line at `motor_rotation_deg`, sampled at points.rows() points evenly along the arc,
  /// base first, by numerical integration of (sin theta, cos theta) (Simpson, `substeps` per
  /// interval). Allocates nothing: `points` is the caller's (at least 2 rows).
  void ComputeShape(double motor_rotation_deg, Eigen::Ref<ShapePoints> points,
                    int substeps = 1) const;

  /// Tip position, total turn, and the enclosed loop at `motor_rotation_deg`.
  ShapeSummary Summarize(double motor_rotation_deg) const;

  /// Tangent angle from +y at arc length u from the base, rad.
  double ThetaAt(double u_mm, double s_tip_mm) const;
  /// Width of the tentacle at arc length u from the base, mm (linear in the spiral's scale):
  /// the design's thickness delta, measured radially in the spiral.
  double WidthAt(double u_mm) const;
  /// The same thickness measured across the centre line (delta / sqrt(1 + b^2)): with it the
  /// turns of the fully coiled tentacle touch without overlapping.
  double NormalWidthAt(double u_mm) const;

  /// The closed form of the same centre line (independent of the integration), for checks.
  static Eigen::Vector2d ClosedForm(double u_mm, double s_tip_mm, double length_mm, double b);

 private:
  Design design_;
};

}  // namespace tentacle::geometry
