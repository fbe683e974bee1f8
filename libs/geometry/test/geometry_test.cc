// The design numbers of the paper's device, the shape model against its closed form, and the
// errors of impossible designs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "tentacle/geometry/design.h"
#include "tentacle/geometry/shape.h"
#include "tentacle/geometry/svg.h"

namespace tentacle::geometry {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(Design, ReproducesThePapersDevice) {
  Design d = ComputeDesign(DesignParams{});
  EXPECT_NEAR(d.b, 0.17640, 5e-5);
  EXPECT_NEAR(d.scale_ratio, 1.09676, 5e-5);
  EXPECT_NEAR(TaperForWindingRate(d.b) * 180.0 / kPi, 10.0, 1e-9);
  ASSERT_EQ(d.segments.size(), 24u);
  // "a total length of approximately 47 cm" and "approximately two full rotations".
  EXPECT_NEAR(d.total_length_mm, 474.1, 0.5);
  EXPECT_DOUBLE_EQ(d.max_winding_turns, 2.0);
  EXPECT_NEAR(d.max_motor_rotation_deg, 600.0, 1e-9);
  EXPECT_NEAR(d.tip_width_mm, 10.15, 0.01);
  EXPECT_NEAR(d.segments[0].length_mm, 5.611, 0.001);
  double sum = 0.0;
  for (std::size_t i = 0; i < d.segments.size(); ++i) {
    const Segment& s = d.segments[i];
    EXPECT_EQ(s.index, static_cast<int>(i) + 1);
    sum += s.length_mm;
    EXPECT_NEAR(s.cumulative_length_mm, sum, 1e-9);
    if (i > 0) {
      EXPECT_NEAR(s.length_mm / d.segments[i - 1].length_mm, d.scale_ratio, 1e-12);
      EXPECT_NEAR(s.width_mm / d.segments[i - 1].width_mm, d.scale_ratio, 1e-12);
    }
    EXPECT_LT(s.cable_offset_mm, s.width_mm / 2.0);
  }
  EXPECT_NEAR(d.segments[11].cable_offset_mm, 10.0, 1e-9);  // the model's r
}

TEST(Design, LiteralPaperEquationsDoNotGiveTheDevice) {
  // Read literally, Eq. (3) solved with the 30-degree step and Eq. (5) without the centre-line
  // factor give other tentacles; docs/geometry.md explains the forms used.
  const double b_literal = WindingRateForTaper(30.0 * kPi / 180.0);
  EXPECT_NEAR(b_literal, 0.3534, 1e-3);
  Design d = ComputeDesign(DesignParams{});
  const double literal_first = 5.0 * std::sqrt(d.b * d.b + 1) / (2 * d.b) * (d.scale_ratio - 1);
  const double literal_total =
      literal_first * (std::pow(d.scale_ratio, 24) - 1) / (d.scale_ratio - 1);
  EXPECT_NEAR(literal_total, 117.7, 0.5);  // not 47 cm
  EXPECT_NEAR(d.segments[0].length_mm / literal_first, 1 + std::exp(2 * kPi * d.b), 1e-9);
}

TEST(Design, ImpossibleDesignsNameTheParameter) {
  auto error_of = [](DesignParams p) {
    try {
      ComputeDesign(p);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  DesignParams p;
  p.initial_radius_mm = -1;
  EXPECT_NE(error_of(p).find("initial_radius_mm"), std::string::npos);
  p = {};
  p.taper_angle_deg = 0;
  EXPECT_NE(error_of(p).find("taper_angle_deg"), std::string::npos);
  p = {};
  p.taper_angle_deg = 200;
  EXPECT_NE(error_of(p).find("taper_angle_deg"), std::string::npos);
  p = {};
  p.segment_count = 0;
  EXPECT_NE(error_of(p).find("segment_count"), std::string::npos);
  p = {};
  p.cable_offset_mm = 40;  // wider than half of segment 12
  EXPECT_NE(error_of(p).find("cable_offset_mm"), std::string::npos);
  p = {};
  p.pulley_radius_mm = std::nan("");
  EXPECT_NE(error_of(p).find("pulley_radius_mm"), std::string::npos);
}

TEST(Shape, NumericalIntegrationMatchesClosedForm) {
  Design d = ComputeDesign(DesignParams{});
  ShapeModel model(d);
  ShapePoints points(200, 2);
  for (double rotation : {0.0, 50.0, 150.0, 300.0, 450.0, 600.0}) {
    model.ComputeShape(rotation, points);
    const double s_tip = model.STipMm(model.CableDifferenceMm(rotation));
    double worst = 0.0;
    for (int i = 0; i < points.rows(); ++i) {
      const double u = d.total_length_mm * i / static_cast<double>(points.rows() - 1);
      Eigen::Vector2d exact = ShapeModel::ClosedForm(u, s_tip, d.total_length_mm, d.b);
      worst = std::max(worst, (points.row(i).transpose() - exact).norm());
    }
    EXPECT_LT(worst, 0.1) << "rotation " << rotation;
    std::printf("rotation %.0f deg: largest deviation from the closed form %.2e mm\n", rotation,
                worst);
  }
}

TEST(Shape, StraightAtRestAndTwoTurnsAtTheStop) {
  Design d = ComputeDesign(DesignParams{});
  ShapeModel model(d);
  ShapeSummary rest = model.Summarize(0.0);
  EXPECT_NEAR(rest.tip_mm.x(), 0.0, 1e-9);
  EXPECT_NEAR(rest.tip_mm.y(), d.total_length_mm, 1e-6);
  EXPECT_DOUBLE_EQ(rest.loop_diameter_mm, 0.0);
  ShapeSummary full = model.Summarize(600.0);
  EXPECT_NEAR(full.total_turn_deg, 720.0, 1e-6);
  EXPECT_NEAR(full.cable_pull_mm, 12.0 * 600.0 * kPi / 180.0, 1e-9);
  // At the stop the centre line is the design's own spiral: S_tip is its pole-to-tip arc.
  const double s_design = d.total_length_mm / (std::pow(d.scale_ratio, 24) - 1);
  EXPECT_NEAR(full.s_tip_mm, s_design, 1e-6);
  EXPECT_GT(full.loop_diameter_mm, 10.0);
  EXPECT_LT(full.object_diameter_mm, full.loop_diameter_mm);
  // Turning is proportional to motor rotation: a loop closes from 300 degrees on.
  EXPECT_NEAR(model.Summarize(300.0).total_turn_deg, 360.0, 1e-6);
  EXPECT_DOUBLE_EQ(model.Summarize(299.0).loop_diameter_mm, 0.0);
  EXPECT_GT(model.Summarize(301.0).loop_diameter_mm, 0.0);
  // Coiling is clockwise: the tip moves to +x first.
  EXPECT_GT(model.Summarize(100.0).tip_mm.x(), 0.0);
}

TEST(Shape, ArcLengthIsPreserved) {
  Design d = ComputeDesign(DesignParams{});
  ShapeModel model(d);
  ShapePoints points(1000, 2);
  for (double rotation : {0.0, 200.0, 600.0}) {
    model.ComputeShape(rotation, points);
    double length = 0.0;
    for (int i = 1; i < points.rows(); ++i) length += (points.row(i) - points.row(i - 1)).norm();
    EXPECT_NEAR(length, d.total_length_mm, 0.5) << rotation;  // chords slightly short
  }
}

TEST(Svg, DrawsEveryRotationWithItsZone) {
  ShapeModel model(ComputeDesign(DesignParams{}));
  std::string svg = RenderSvg(model, {0, 200, 400, 600});
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("zone 0"), std::string::npos);
  EXPECT_NE(svg.find("zone 1"), std::string::npos);
  EXPECT_NE(svg.find("zone 2"), std::string::npos);
  EXPECT_NE(svg.find("zone 3"), std::string::npos);
  EXPECT_NE(svg.find("100 mm"), std::string::npos);
  EXPECT_EQ(ZoneOf(0, 200, 3), 0);
  EXPECT_EQ(ZoneOf(199, 200, 3), 1);
  EXPECT_EQ(ZoneOf(201, 200, 3), 2);
  EXPECT_EQ(ZoneOf(650, 200, 3), 3);
}

}  // namespace
}  // namespace tentacle::geometry
