// tentacle-geometry: the tentacle's design and shape for labs that design and print their own.
// --json prints the design, --csv the segment table for CAD, --shape the centre line at a motor
// rotation, --svg draws the tentacle at several rotations coloured by haptic zone.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "tentacle/app/cli.h"
#include "tentacle/geometry/design.h"
#include "tentacle/geometry/shape.h"
#include "tentacle/geometry/svg.h"

namespace {

std::vector<double> ParseList(const std::string& text) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v)) {
      throw std::invalid_argument("--motor-deg: '" + item + "' is not a number");
    }
    if (v < 0) throw std::invalid_argument("--motor-deg: " + item + " is negative");
    values.push_back(v);
  }
  if (values.empty()) throw std::invalid_argument("--motor-deg: no rotation given");
  return values;
}

nlohmann::json DesignJson(const tentacle::geometry::Design& d) {
  nlohmann::json j;
  j["b"] = d.b;
  j["scale_ratio"] = d.scale_ratio;
  j["taper_angle_deg"] = d.params.taper_angle_deg;
  j["initial_radius_mm"] = d.params.initial_radius_mm;
  j["step_deg"] = d.params.step_deg;
  j["segment_count"] = d.params.segment_count;
  j["total_length_mm"] = d.total_length_mm;
  j["max_winding_turns"] = d.max_winding_turns;
  j["max_motor_rotation_deg"] = d.max_motor_rotation_deg;
  j["pulley_radius_mm"] = d.params.pulley_radius_mm;
  j["cable_offset_mm"] = d.params.cable_offset_mm;
  j["tip_width_mm"] = d.tip_width_mm;
  j["base_width_mm"] = d.base_width_mm;
  j["segments"] = nlohmann::json::array();
  for (const auto& s : d.segments) {
    j["segments"].push_back({{"index", s.index},
                             {"theta_start_deg", s.theta_start_deg},
                             {"theta_end_deg", s.theta_end_deg},
                             {"length_mm", s.length_mm},
                             {"width_mm", s.width_mm},
                             {"cable_offset_mm", s.cable_offset_mm},
                             {"cumulative_length_mm", s.cumulative_length_mm}});
  }
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  tentacle::app::Cli cli("tentacle-geometry",
                         "Design, segment table, shape and drawing of the tentacle.");
  tentacle::app::Flags& flags = cli.flags();
  tentacle::geometry::DesignParams params;
  bool json = false, csv = false, shape = false;
  std::string svg_path, motor_deg = "0";
  int points = 100;
  double zone_deg = 200.0;
  int zones = 3;
  flags.AddBool("json", "print the design (or, with --shape, the centre line) as JSON", &json);
  flags.AddBool("csv", "print the segment table as CSV (for CAD)", &csv);
  flags.AddBool("shape", "the centre line at --motor-deg instead of the design", &shape);
  flags.AddString("motor-deg", "motor rotation(s), degrees; a comma list for --svg", &motor_deg);
  flags.AddInt("points", "points of the centre line with --shape", &points);
  flags.AddString("svg", "draw the tentacle at each --motor-deg into this SVG file", &svg_path);
  flags.AddDouble("taper-deg", "taper angle, degrees", &params.taper_angle_deg);
  flags.AddDouble("initial-radius-mm", "initial radius a of the spiral, mm",
                  &params.initial_radius_mm);
  flags.AddDouble("step-deg", "discretisation step per segment, degrees", &params.step_deg);
  flags.AddInt("segments", "number of segments", &params.segment_count);
  flags.AddDouble("cable-offset-mm", "cable offset from the centre line at segment 12, mm",
                  &params.cable_offset_mm);
  flags.AddDouble("pulley-radius-mm", "cable spool radius on the servo, mm",
                  &params.pulley_radius_mm);
  flags.AddDouble("zone-deg", "motor rotation per haptic zone (for --svg colours), degrees",
                  &zone_deg);
  flags.AddInt("zones", "number of haptic zones", &zones);
  if (auto code = cli.Parse(argc, argv)) return *code;
  try {
    if (points < 2 || points > 100000) throw std::invalid_argument("--points must be 2..100000");
    if (!(zone_deg > 0) || zones < 1) throw std::invalid_argument("--zone-deg/--zones must be > 0");
    const auto design = tentacle::geometry::ComputeDesign(params);
    const tentacle::geometry::ShapeModel model(design);
    const std::vector<double> rotations = ParseList(motor_deg);
    if (!svg_path.empty()) {
      tentacle::geometry::SvgOptions options;
      options.zone_span_deg = zone_deg;
      options.zone_count = zones;
      std::ofstream out(svg_path);
      if (!out) throw std::invalid_argument("--svg: cannot write '" + svg_path + "'");
      out << tentacle::geometry::RenderSvg(model, rotations, options);
      if (!json && !csv && !shape) return 0;
    }
    if (shape) {
      const double rotation = rotations.front();
      tentacle::geometry::ShapePoints centre(points, 2);
      model.ComputeShape(rotation, centre);
      const auto summary = model.Summarize(rotation);
      if (json) {
        nlohmann::json j;
        j["motor_deg"] = rotation;
        j["cable_pull_mm"] = summary.cable_pull_mm;
        j["cable_difference_mm"] = summary.cable_difference_mm;
        j["s_tip_mm"] = std::isfinite(summary.s_tip_mm) ? nlohmann::json(summary.s_tip_mm)
                                                        : nlohmann::json(nullptr);
        j["total_turn_deg"] = summary.total_turn_deg;
        j["tip_mm"] = {summary.tip_mm.x(), summary.tip_mm.y()};
        j["loop_diameter_mm"] = summary.loop_diameter_mm;
        j["object_diameter_mm"] = summary.object_diameter_mm;
        j["points"] = nlohmann::json::array();
        for (int i = 0; i < centre.rows(); ++i) j["points"].push_back({centre(i, 0), centre(i, 1)});
        std::cout << j.dump(2) << "\n";
      } else {
        std::cout << "x_mm,y_mm\n";
        for (int i = 0; i < centre.rows(); ++i)
          std::cout << centre(i, 0) << "," << centre(i, 1) << "\n";
      }
      return 0;
    }
    if (csv) {
      std::cout << "index,theta_start_deg,theta_end_deg,length_mm,width_mm,cable_offset_mm,"
                   "cumulative_length_mm\n";
      for (const auto& s : design.segments) {
        std::printf("%d,%.3f,%.3f,%.4f,%.4f,%.4f,%.4f\n", s.index, s.theta_start_deg,
                    s.theta_end_deg, s.length_mm, s.width_mm, s.cable_offset_mm,
                    s.cumulative_length_mm);
      }
      return 0;
    }
    if (json) {
      std::cout << DesignJson(design).dump(2) << "\n";
      return 0;
    }
    std::printf(
        "b = %.5f, scale ratio = %.5f, %d segments, total length %.1f mm, %.2f turns at "
        "%.0f deg of motor rotation\n(--json, --csv, --shape or --svg for more)\n",
        design.b, design.scale_ratio, design.params.segment_count, design.total_length_mm,
        design.max_winding_turns, design.max_motor_rotation_deg);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tentacle-geometry: %s\n", e.what());
    return 1;
  }
  return 0;
}
