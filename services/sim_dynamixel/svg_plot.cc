// The SVG plotter of tentacle-plant-trace.
#include "svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

namespace tentacle::sim_dynamixel {
namespace {

double NiceStep(double span, int ticks) {
  const double raw = span / ticks;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (raw <= m * power) return m * power;
  }
  return 10.0 * power;
}

std::string Number(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", std::abs(v) < 1e-9 ? 0.0 : v);
  return text;
}
std::string Fixed(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f", v);
  return text;
}

}  // namespace

void Svg::Draw(const Panel& p, const std::vector<Series>& series, double marker_x,
               const std::string& marker_label) {
  auto px = [&](double x) { return p.left + (x - p.x0) / (p.x1 - p.x0) * p.width; };
  auto py = [&](double y) { return p.top + p.height - (y - p.y0) / (p.y1 - p.y0) * p.height; };
  out_ << "<rect x='" << p.left << "' y='" << p.top << "' width='" << p.width << "' height='"
       << p.height << "' fill='white' stroke='#333'/>\n";
  const double xs = NiceStep(p.x1 - p.x0, 8), ys = NiceStep(p.y1 - p.y0, 6);
  for (double x = std::ceil(p.x0 / xs) * xs; x <= p.x1 + 1e-9; x += xs) {
    out_ << "<line x1='" << px(x) << "' y1='" << p.top << "' x2='" << px(x) << "' y2='"
         << p.top + p.height << "' stroke='#e4e4e4'/>\n";
    out_ << "<text x='" << px(x) << "' y='" << p.top + p.height + 16
         << "' font-size='12' text-anchor='middle'>" << Number(x) << "</text>\n";
  }
  for (double y = std::ceil(p.y0 / ys) * ys; y <= p.y1 + 1e-9; y += ys) {
    out_ << "<line x1='" << p.left << "' y1='" << py(y) << "' x2='" << p.left + p.width << "' y2='"
         << py(y) << "' stroke='#e4e4e4'/>\n";
    out_ << "<text x='" << p.left - 6 << "' y='" << py(y) + 4
         << "' font-size='12' text-anchor='end'>" << Number(y) << "</text>\n";
  }
  int legend = 0;
  for (const auto& s : series) {
    out_ << "<polyline fill='none' stroke='" << s.color << "' stroke-width='" << s.width
         << "' points='";
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (s.x[i] < p.x0 || s.x[i] > p.x1) continue;
      const double y = std::clamp(s.y[i], p.y0, p.y1);
      out_ << Fixed(px(s.x[i])) << "," << Fixed(py(y)) << " ";
    }
    out_ << "'/>\n";
    if (!s.label.empty()) {
      const double ly = p.top + 18 + 18 * legend++;
      out_ << "<line x1='" << p.left + 12 << "' y1='" << ly - 4 << "' x2='" << p.left + 36
           << "' y2='" << ly - 4 << "' stroke='" << s.color << "' stroke-width='2.5'/>\n";
      out_ << "<text x='" << p.left + 42 << "' y='" << ly << "' font-size='12'>" << s.label
           << "</text>\n";
    }
  }
  if (std::isfinite(marker_x)) {
    out_ << "<line x1='" << px(marker_x) << "' y1='" << p.top << "' x2='" << px(marker_x)
         << "' y2='" << p.top + p.height
         << "' stroke='#c0392b' stroke-width='1.5' stroke-dasharray='6,4'/>\n";
    out_ << "<text x='" << px(marker_x) + 5 << "' y='" << p.top + 16
         << "' font-size='12' fill='#c0392b'>" << marker_label << "</text>\n";
  }
  out_ << "<text x='" << p.left + p.width / 2 << "' y='" << p.top - 10
       << "' font-size='14' text-anchor='middle'>" << p.title << "</text>\n";
  out_ << "<text x='" << p.left + p.width / 2 << "' y='" << p.top + p.height + 36
       << "' font-size='13' text-anchor='middle'>" << p.x_label << "</text>\n";
  out_ << "<text transform='translate(" << p.left - 48 << "," << p.top + p.height / 2
       << ") rotate(-90)' font-size='13' text-anchor='middle'>" << p.y_label << "</text>\n";
}

void Svg::Caption(double x, double y, const std::string& text) {
  out_ << "<text x='" << x << "' y='" << y << "' font-size='12' fill='#555'>" << text
       << "</text>\n";
}

bool Svg::Save(const std::string& path) const {
  std::ofstream file(path);
  file << "<?xml version='1.0' encoding='UTF-8'?>\n<svg xmlns='http://www.w3.org/2000/svg' "
       << "width='" << width_ << "' height='" << height_ << "' font-family='DejaVu Sans, Arial'>\n"
       << "<rect width='100%' height='100%' fill='white'/>\n"
       << out_.str() << "</svg>\n";
  return static_cast<bool>(file);
}

}  // namespace tentacle::sim_dynamixel
