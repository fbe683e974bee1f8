// A minimal SVG plotter for tentacle-plant-trace's figures: panels with axes, grid, ticks,
// polylines with a legend, a dashed marker line and a caption.
#pragma once

#include <sstream>
#include <string>
#include <vector>

namespace tentacle::sim_dynamixel {

struct Series {
  std::vector<double> x, y;
  std::string color;
  std::string label;  ///< in the legend when not empty
  double width = 1.2;
};

struct Panel {
  double left, top, width, height;  ///< pixels
  double x0, x1, y0, y1;            ///< data range
  std::string title, x_label, y_label;
};

class Svg {
 public:
  Svg(double width, double height) : width_(width), height_(height) {}
  /// Draws `series` in panel `p`, with a dashed vertical marker at `marker_x` (none when not
  /// finite).
  void Draw(const Panel& p, const std::vector<Series>& series, double marker_x,
            const std::string& marker_label);
  void Caption(double x, double y, const std::string& text);
  /// False when the file cannot be written.
  bool Save(const std::string& path) const;

 private:
  double width_, height_;
  std::ostringstream out_;
};

}  // namespace tentacle::sim_dynamixel
