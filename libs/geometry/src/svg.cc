// SVG drawing of segmented tentacle shapes.
#include "tentacle/geometry/svg.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace tentacle::geometry {
namespace {

const char* ZoneColour(int zone) {
  static const char* kColours[] = {"#7f7f7f", "#185FA5", "#BA7517",
                                   "#C0451F", "#534AB7", "#0F6E56"};
  return kColours[std::clamp(zone, 0, 5)];
}

std::string Num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.2f", v);
  return buffer;
}

struct Outline {
  std::vector<Eigen::Vector2d> left, right;  // per segment face, base first
  std::vector<Eigen::Vector2d> centre;
  int zone = 0;
  double rotation_deg = 0.0;
};

std::string Short(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%g", v);
  return buffer;
}

}  // namespace

int ZoneOf(double motor_rotation_deg, double zone_span_deg, int zone_count) {
  if (!(motor_rotation_deg > 0.0)) return 0;
  int zone = static_cast<int>(std::ceil(motor_rotation_deg / zone_span_deg));
  return std::clamp(zone, 1, zone_count);
}

std::string RenderSvg(const ShapeModel& model, const std::vector<double>& motor_rotations_deg,
                      const SvgOptions& options) {
  const Design& design = model.design();
  const double length = design.total_length_mm;
  constexpr int kPoints = 481;
  ShapePoints points(kPoints, 2);
  std::vector<Outline> outlines;
  // One panel per rotation, side by side at a common scale; each panel's box in mm.
  struct Box {
    double min_x, max_x, min_y, max_y;
  };
  std::vector<Box> boxes;
  for (double rotation : motor_rotations_deg) {
    model.ComputeShape(rotation, points);
    const double s_tip = model.STipMm(model.CableDifferenceMm(rotation));
    Outline outline;
    outline.rotation_deg = rotation;
    outline.zone = ZoneOf(rotation, options.zone_span_deg, options.zone_count);
    for (int i = 0; i < kPoints; ++i) outline.centre.emplace_back(points(i, 0), points(i, 1));
    // Segment faces: from the base (segment N) to the tip (segment 1).
    std::vector<double> faces = {0.0};
    for (auto it = design.segments.rbegin(); it != design.segments.rend(); ++it) {
      faces.push_back(std::min(length, faces.back() + it->length_mm));
    }
    Box box{0.0, 0.0, 0.0, 0.0};
    for (double u : faces) {
      const double theta = model.ThetaAt(u, s_tip);
      const Eigen::Vector2d tangent(std::sin(theta), std::cos(theta));
      const Eigen::Vector2d normal(-tangent.y(), tangent.x());  // to the left of the tangent
      const int index = static_cast<int>(std::lround(u / length * (kPoints - 1)));
      const Eigen::Vector2d c = outline.centre[static_cast<std::size_t>(index)];
      const double half = model.NormalWidthAt(u) / 2.0;
      outline.left.push_back(c + half * normal);
      outline.right.push_back(c - half * normal);
      for (const Eigen::Vector2d& p : {outline.left.back(), outline.right.back()}) {
        box.min_x = std::min(box.min_x, p.x());
        box.max_x = std::max(box.max_x, p.x());
        box.min_y = std::min(box.min_y, p.y());
        box.max_y = std::max(box.max_y, p.y());
      }
    }
    boxes.push_back(box);
    outlines.push_back(std::move(outline));
  }
  const double margin_mm = 20.0;
  const double scale = options.pixels_per_mm;
  double height_mm = 0.0;
  std::vector<double> offsets_mm;  // left edge of each panel
  double width_mm = margin_mm;
  for (const Box& box : boxes) {
    offsets_mm.push_back(width_mm - box.min_x);
    width_mm += (box.max_x - box.min_x) + margin_mm;
    height_mm = std::max(height_mm, box.max_y - box.min_y);
  }
  double top_y_mm = 0.0;
  for (const Box& box : boxes) top_y_mm = std::max(top_y_mm, box.max_y);
  const double header_px = 40.0;
  const double footer_px = 50.0;
  const double width_px = std::max(720.0, width_mm * scale);
  const double height_px = (height_mm + 2 * margin_mm) * scale + header_px + footer_px;
  // Model y grows upwards; SVG y grows downwards. All panels share the base line y = 0.
  auto px = [&](const Eigen::Vector2d& p, double offset_mm) {
    return Num((p.x() + offset_mm) * scale) + "," +
           Num((top_y_mm - p.y() + margin_mm) * scale + header_px);
  };
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << Num(width_px) << "\" height=\""
      << Num(height_px) << "\" viewBox=\"0 0 " << Num(width_px) << " " << Num(height_px)
      << "\" font-family=\"sans-serif\">\n";
  svg << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  svg << "<text x=\"10\" y=\"22\" font-size=\"15\">" << options.title
      << ": b = " << Short(std::round(design.b * 1e4) / 1e4) << ", " << design.params.segment_count
      << " segments, " << Short(std::round(design.total_length_mm) / 10.0) << " cm</text>\n";
  for (std::size_t k = 0; k < outlines.size(); ++k) {
    const Outline& outline = outlines[k];
    const double offset = offsets_mm[k];
    const char* colour = ZoneColour(outline.zone);
    svg << "<g stroke=\"" << colour << "\">\n";
    for (std::size_t i = 0; i + 1 < outline.left.size(); ++i) {
      svg << "  <polygon fill=\"" << colour << "\" fill-opacity=\"0.18\" stroke-width=\"0.8\" "
          << "points=\"" << px(outline.left[i], offset) << " " << px(outline.left[i + 1], offset)
          << " " << px(outline.right[i + 1], offset) << " " << px(outline.right[i], offset)
          << "\"/>\n";
    }
    svg << "  <polyline fill=\"none\" stroke-width=\"1.2\" stroke-dasharray=\"4 3\" points=\"";
    for (const auto& p : outline.centre) svg << px(p, offset) << " ";
    svg << "\"/>\n</g>\n";
    const Box& box = boxes[k];
    const double label_x = (box.min_x + offset) * scale;
    const double label_y = (top_y_mm + 2 * margin_mm) * scale + header_px + 4.0;
    svg << "<text x=\"" << Num(label_x) << "\" y=\"" << Num(label_y) << "\" font-size=\"13\" "
        << "fill=\"" << colour << "\">motor " << Short(outline.rotation_deg) << "&#176; - zone "
        << outline.zone << "</text>\n";
  }
  // Scale bar: 100 mm.
  const double bar_y = height_px - 14.0;
  svg << "<line x1=\"10\" y1=\"" << Num(bar_y) << "\" x2=\"" << Num(10 + 100 * scale) << "\" y2=\""
      << Num(bar_y) << "\" stroke=\"black\" stroke-width=\"3\"/>\n";
  svg << "<text x=\"10\" y=\"" << Num(bar_y - 6) << "\" font-size=\"12\">100 mm</text>\n";
  svg << "<text x=\"" << Num(24 + 100 * scale) << "\" y=\"" << Num(bar_y + 4)
      << "\" font-size=\"12\">base at the bottom, coiling clockwise; zones of "
      << Short(options.zone_span_deg) << "&#176; of motor rotation</text>\n";
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace tentacle::geometry
