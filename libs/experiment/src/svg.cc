// SVG figures (svg.h).
#include "tentacle/experiment/svg.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tentacle/textio/lines.h"

namespace tentacle::experiment {

using textio::XmlEscape;

namespace {

constexpr const char* kColours[] = {"#4c78a8", "#f58518", "#54a24b", "#e45756", "#72b7b2"};

std::string Num(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", v);
  return text;
}

// A round step for about six ticks over [0, span].
double TickStep(double span) {
  const double raw = span / 6;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double f : {1.0, 2.0, 5.0, 10.0}) {
    if (raw <= f * magnitude) return f * magnitude;
  }
  return 10 * magnitude;
}

}  // namespace

std::string StackedBars(const std::string& title, const std::vector<std::string>& segment_names,
                        const std::vector<BarRow>& rows, const std::string& unit,
                        const std::vector<Band>& bands) {
  // Room for the longest row label (about 6.2 px per character at 11 px sans-serif).
  std::size_t label_chars = 0;
  for (const BarRow& row : rows) label_chars = std::max(label_chars, row.label.size());
  const double left = std::max(150.0, 16 + 6.2 * static_cast<double>(label_chars));
  const double right = 30, top = 60, row_h = 14, width = 900 + left - 150;
  const double plot_w = width - left - right;
  const double height = top + row_h * static_cast<double>(rows.size()) + 70;
  double max_total = 1e-9;
  for (const BarRow& row : rows) {
    double total = 0;
    for (double s : row.segments) total += std::max(0.0, s);
    max_total = std::max(max_total, total);
  }
  for (const Band& band : bands) max_total = std::max(max_total, band.high);
  const double step = TickStep(max_total);
  const double axis_max = std::ceil(max_total / step) * step;
  const auto x = [&](double v) { return left + plot_w * v / axis_max; };
  const double bottom = top + row_h * static_cast<double>(rows.size());

  std::string svg = "<svg xmlns='http://www.w3.org/2000/svg' width='" + Num(width) + "' height='" +
                    Num(height) + "' font-family='sans-serif' font-size='11'>\n";
  svg += "<rect width='100%' height='100%' fill='white'/>\n";
  svg += "<text x='" + Num(left) + "' y='20' font-size='14'>" + XmlEscape(title) + "</text>\n";
  double legend_x = left;
  for (std::size_t k = 0; k < segment_names.size(); ++k) {
    svg += "<rect x='" + Num(legend_x) + "' y='30' width='10' height='10' fill='" +
           kColours[k % 5] + "'/><text x='" + Num(legend_x + 14) + "' y='39'>" +
           XmlEscape(segment_names[k]) + "</text>\n";
    legend_x += 14 + 6.5 * static_cast<double>(segment_names[k].size()) + 16;
  }
  for (const Band& band : bands) {
    svg += "<rect x='" + Num(x(band.low)) + "' y='" + Num(top) + "' width='" +
           Num(x(band.high) - x(band.low)) + "' height='" + Num(bottom - top) +
           "' fill='#999' fill-opacity='0.18'/>\n";
  }
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const double y = top + row_h * static_cast<double>(r);
    svg += "<text x='" + Num(left - 6) + "' y='" + Num(y + row_h - 4) + "' text-anchor='end'>" +
           XmlEscape(rows[r].label) + "</text>\n";
    double at = 0;
    for (std::size_t k = 0; k < rows[r].segments.size(); ++k) {
      const double length = std::max(0.0, rows[r].segments[k]);
      svg += "<rect x='" + Num(x(at)) + "' y='" + Num(y + 2) + "' width='" +
             Num(std::max(0.5, x(at + length) - x(at))) + "' height='" + Num(row_h - 4) +
             "' fill='" + kColours[k % 5] + "'/>\n";
      at += length;
    }
  }
  // The bands' marks over the bars.
  for (const Band& band : bands) {
    svg += "<line x1='" + Num(x(band.mark)) + "' x2='" + Num(x(band.mark)) + "' y1='" + Num(top) +
           "' y2='" + Num(bottom) + "' stroke='#333' stroke-dasharray='4 3'/>\n";
    svg += "<rect x='" + Num(x(band.low)) + "' y='" + Num(top) + "' width='" +
           Num(x(band.high) - x(band.low)) + "' height='" + Num(bottom - top) +
           "' fill='none' stroke='#777' stroke-dasharray='2 2'/>\n";
    svg += "<text x='" + Num(x(band.mark) + 3) + "' y='" + Num(bottom + 32) + "' fill='#333'>" +
           XmlEscape(band.label) + "</text>\n";
  }
  svg += "<line x1='" + Num(left) + "' x2='" + Num(left + plot_w) + "' y1='" + Num(bottom) +
         "' y2='" + Num(bottom) + "' stroke='black'/>\n";
  for (double v = 0; v <= axis_max + step / 2; v += step) {
    svg += "<line x1='" + Num(x(v)) + "' x2='" + Num(x(v)) + "' y1='" + Num(bottom) + "' y2='" +
           Num(bottom + 4) + "' stroke='black'/><text x='" + Num(x(v)) + "' y='" +
           Num(bottom + 16) + "' text-anchor='middle'>" + Num(v) + "</text>\n";
  }
  svg += "<text x='" + Num(left + plot_w / 2) + "' y='" + Num(bottom + 50) +
         "' text-anchor='middle'>" + XmlEscape(unit) + "</text>\n";
  svg += "</svg>\n";
  return svg;
}

}  // namespace tentacle::experiment
