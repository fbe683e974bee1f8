// The report's figures as plain SVG (no plotting library): horizontal stacked bars, one row per
// trial, with an optional reference band (the paper's mean +- SD).
#pragma once

#include <string>
#include <vector>

namespace tentacle::experiment {

struct BarRow {
  std::string label;
  std::vector<double> segments;  ///< consecutive lengths, in the axis' unit
};

struct Band {
  double low = 0, high = 0, mark = 0;  ///< the band and a line inside it
  std::string label;
};

/// An SVG document: a title, one stacked bar per row (segments coloured and named in the
/// legend), an x axis in `unit` from 0 to the largest total (or the band's end), and `bands`.
std::string StackedBars(const std::string& title, const std::vector<std::string>& segment_names,
                        const std::vector<BarRow>& rows, const std::string& unit,
                        const std::vector<Band>& bands);

}  // namespace tentacle::experiment
