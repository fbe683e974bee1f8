// tentacle-plant-trace: runs libs/plant through a scenario offline (plant_trace_run.h: the goal
// velocity from libs/control's velocity law, the current through the detector's low-pass) and
// writes the coiling servo's current as CSV and as an SVG drawn like the paper's current figure:
// (a) the raw current, (b) the low-pass filtered current, contact marked. --compare-masses
// overlays the filtered current of several object masses aligned at contact, to show the mass
// dependence. One JSON summary line per run on stdout.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "plant_trace_run.h"
#include "scenario_plant.h"
#include "svg_plot.h"
#include "tentacle/app/cli.h"
#include "tentacle/config/scenario.pb.h"
#include "tentacle/config/text_config.h"
#include "tentacle/plant/plant.h"

namespace tentacle::sim_dynamixel {
namespace {

/// The paper's figure: (a) raw, (b) filtered, time from the end of the calibration.
bool WriteCurrentFigure(const Trace& trace, const std::string& title, const std::string& path) {
  Series raw{{}, {}, "#1f77b4", "", 0.8};
  Series filtered{{}, {}, "#ff7f0e", "", 1.8};
  double lo = 1e9, hi = -1e9;
  for (const auto& r : trace.rows) {
    if (r.t_s < trace.calibration_end_s || r.t_s > trace.plot_end_s) continue;
    const double t = r.t_s - trace.calibration_end_s;
    raw.x.push_back(t);
    raw.y.push_back(r.current_ma);
    filtered.x.push_back(t);
    filtered.y.push_back(r.filtered_ma);
    lo = std::min(lo, r.current_ma);
    hi = std::max(hi, r.current_ma);
  }
  const double span = trace.plot_end_s - trace.calibration_end_s;
  const double y0 = std::floor(std::min(0.0, lo) / 50.0) * 50.0;
  const double y1 = std::ceil((hi + 0.08 * (hi - y0)) / 50.0) * 50.0;
  const double contact = trace.contact_s - trace.calibration_end_s;
  Svg svg(1100, 440);
  svg.Draw({80, 50, 460, 320, 0, span, y0, y1, "(a) raw motor current", "time (s)", "current (mA)"},
           {raw}, contact, "contact");
  svg.Draw({620, 50, 460, 320, 0, span, y0, y1, "(b) low-pass filtered (5 Hz)", "time (s)",
            "current (mA)"},
           {filtered}, contact, "contact");
  svg.Caption(80, 425, title);
  return svg.Save(path);
}

}  // namespace

int Main(int argc, char** argv) {
  std::string scenario_path, csv_path, svg_path, compare, compare_svg;
  double mass_g = -1.0;
  TraceOptions options;
  app::Cli cli("tentacle-plant-trace",
               "The plant through a scenario, offline: current CSV and figures.");
  app::Flags& flags = cli.flags();
  flags.AddString("scenario", "tentacle.config.Scenario text file (required)", &scenario_path);
  flags.AddDouble("mass-g", "override the object's mass (and make it present)", &mass_g);
  flags.AddString("csv", "write the trace here", &csv_path);
  flags.AddString("svg", "write the paper-style current figure here", &svg_path);
  flags.AddString("compare-masses", "comma-separated masses, g, for --compare-svg", &compare);
  flags.AddString("compare-svg", "overlay of the filtered current per mass, aligned at contact",
                  &compare_svg);
  flags.AddDouble("rate-hz", "sample rate of the trace (the driver's read rate)", &options.rate_hz);
  flags.AddDouble("cutoff-hz", "low-pass cutoff of the filtered current", &options.cutoff_hz);
  if (auto code = cli.Parse(argc, argv)) return *code;
  if (scenario_path.empty()) return cli.UsageError("--scenario is required");
  if (!(options.rate_hz > 0.0 && options.rate_hz <= 1000.0) || !(options.cutoff_hz > 0.0) ||
      options.cutoff_hz >= options.rate_hz / 2.0) {
    return cli.UsageError("need 0 < rate-hz <= 1000, 0 < cutoff < rate/2");
  }
  config::Scenario scenario;
  try {
    config::LoadTextFile(scenario_path, scenario);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "tentacle-plant-trace: %s\n", e.what());
    return 1;
  }
  if (mass_g >= 0.0) {
    scenario.mutable_object()->set_present(true);
    scenario.mutable_object()->set_mass_g(mass_g);
  }
  if (const std::string bad = ValidateForPlant(scenario); !bad.empty()) {
    std::fprintf(stderr, "tentacle-plant-trace: %s: %s\n", scenario_path.c_str(), bad.c_str());
    return 1;
  }
  const plant::PlantParams params = PlantParamsFromScenario(scenario);
  const Trace trace = RunTrace(scenario, params, options);

  if (!csv_path.empty()) {
    std::ofstream csv(csv_path);
    csv << "t_s,goal_rad_s,motor_deg,velocity_rad_s,current_ma,filtered_ma,current2_ma,contact\n";
    for (const auto& r : trace.rows) {
      char line[200];
      std::snprintf(line, sizeof(line), "%.3f,%.4f,%.3f,%.4f,%.2f,%.2f,%.2f,%d\n", r.t_s,
                    r.goal_rad_s, r.motor_deg, r.velocity_rad_s, r.current_ma, r.filtered_ma,
                    r.current2_ma, r.contact ? 1 : 0);
      csv << line;
    }
    if (!csv) {
      std::fprintf(stderr, "tentacle-plant-trace: cannot write %s\n", csv_path.c_str());
      return 1;
    }
  }
  const double tc = trace.contact_s;
  auto summary = [&](const Trace& t, double mass) {
    const double c = t.contact_s;
    const double before = MeanOver(t, c - 1.0, c - 0.1, true);
    std::printf(
        "{\"scenario\":\"%s\",\"mass_g\":%.0f,\"contact_s\":%.3f,\"before_ma\":%.1f,"
        "\"rise_0_5s_ma\":%.1f,\"rise_1s_ma\":%.1f,\"slope_0_5s_ma_s\":%.0f,"
        "\"free_slope_ma_s\":%.1f,\"free_noise_ma\":%.2f}\n",
        scenario.name().c_str(), mass, c, before, MeanOver(t, c + 0.45, c + 0.55, true) - before,
        MeanOver(t, c + 0.95, c + 1.05, true) - before, SlopeOver(t, c, c + 0.5),
        SlopeOver(t, c - 2.0, c - 0.1), NoiseOver(t, c - 1.0, c - 0.1));
  };
  if (std::isfinite(tc)) summary(trace, params.object.mass_g);
  if (!svg_path.empty()) {
    char title[200];
    std::snprintf(title, sizeof(title),
                  "tentacle-plant-trace --scenario %s: %s, contact at %.0f deg (t = %.2f s)",
                  scenario.name().c_str(),
                  params.object.present
                      ? (std::to_string(static_cast<int>(params.object.mass_g)) + " g").c_str()
                      : "no object",
                  params.object.contact_motor_deg, tc - trace.calibration_end_s);
    if (!WriteCurrentFigure(trace, title, svg_path)) {
      std::fprintf(stderr, "tentacle-plant-trace: cannot write %s\n", svg_path.c_str());
      return 1;
    }
  }
  if (!compare.empty() && !compare_svg.empty()) {
    const std::array<const char*, 6> colors = {"#2ca02c", "#1f77b4", "#d62728",
                                               "#9467bd", "#8c564b", "#e377c2"};
    std::vector<Series> series;
    std::stringstream list(compare);
    double lo = 1e9, hi = -1e9;
    for (std::string item; std::getline(list, item, ',');) {
      config::Scenario variant = scenario;
      variant.mutable_object()->set_present(true);
      variant.mutable_object()->set_mass_g(std::stod(item));
      const Trace t = RunTrace(variant, PlantParamsFromScenario(variant), options);
      if (!std::isfinite(t.contact_s)) continue;
      summary(t, std::stod(item));
      Series s{{}, {}, colors[series.size() % colors.size()], item + " g", 1.8};
      for (const auto& r : t.rows) {
        const double x = r.t_s - t.contact_s;
        if (x < -2.0 || x > 3.0) continue;
        s.x.push_back(x);
        s.y.push_back(r.filtered_ma);
        lo = std::min(lo, r.filtered_ma);
        hi = std::max(hi, r.filtered_ma);
      }
      series.push_back(s);
    }
    Svg svg(640, 440);
    svg.Draw({80, 50, 520, 320, -2.0, 3.0, std::floor(std::min(0.0, lo) / 50.0) * 50.0,
              std::ceil(hi * 1.05 / 50.0) * 50.0, "Filtered current by object mass",
              "time from contact (s)", "current (mA)"},
             series, 0.0, "contact");
    svg.Caption(
        80, 425,
        "tentacle-plant-trace --scenario " + scenario.name() + " --compare-masses " + compare);
    if (!svg.Save(compare_svg)) {
      std::fprintf(stderr, "tentacle-plant-trace: cannot write %s\n", compare_svg.c_str());
      return 1;
    }
  }
  return 0;
}

}  // namespace tentacle::sim_dynamixel

int main(int argc, char** argv) { return tentacle::sim_dynamixel::Main(argc, argv); }
