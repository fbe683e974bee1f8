// tentacle-plant-trace: runs libs/plant through a scenario offline (no pty, no clock) and writes
// the coiling servo's current as CSV and as an SVG drawn like the paper's current figure: (a) the
// raw current, (b) the low-pass filtered current, contact marked. --compare-masses overlays the
// filtered current of several object masses aligned at contact, to show the mass dependence.
//
// The user's effort becomes a goal velocity as in the paper: nothing below 30 % of MVC, then
// proportional up to the velocity limit at 100 %; phases labelled "uncoil" drive the other way,
// "flick" phases (the one-channel direction toggle) and the calibration at the start do not move
// the tentacle, and the controller's travel limit stops coiling at maximum winding (600 deg).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "scenario_plant.h"
#include "tentacle/app/app.h"
#include "tentacle/config/scenario.pb.h"
#include "tentacle/config/text_config.h"
#include "tentacle/plant/plant.h"

namespace tentacle::sim_dynamixel {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kThreshold = 0.3;  // paper: 30 % of MVC before anything moves
constexpr double kStepS = 1e-3;

struct Options {
  double max_velocity_rad_s = 7.9;  // Velocity Limit 330 x 0.229 rpm
  double rate_hz = 500.0;           // the actuation loop's read rate
  double cutoff_hz = 5.0;           // low-pass of the plotted current
  double travel_limit_deg = 600.0;
};

struct Row {
  double t_s, goal_rad_s, motor_deg, velocity_rad_s, current_ma, filtered_ma, current2_ma;
  bool contact;
};

struct Trace {
  std::vector<Row> rows;
  double calibration_end_s = 0.0;
  double plot_end_s = 0.0;
  double contact_s = std::nan("");
};

/// Second-order Butterworth low-pass (bilinear transform, prewarped), primed on the first input.
class LowPass {
 public:
  LowPass(double cutoff_hz, double rate_hz) {
    const double k = std::tan(kPi * cutoff_hz / rate_hz);
    const double q = 1.0 / std::sqrt(2.0);
    const double norm = 1.0 / (1.0 + k / q + k * k);
    b0_ = k * k * norm;
    b1_ = 2.0 * b0_;
    b2_ = b0_;
    a1_ = 2.0 * (k * k - 1.0) * norm;
    a2_ = (1.0 - k / q + k * k) * norm;
  }
  double Step(double x) {
    if (!primed_) {
      x1_ = x2_ = y1_ = y2_ = x;
      primed_ = true;
    }
    const double y = b0_ * x + b1_ * x1_ + b2_ * x2_ - a1_ * y1_ - a2_ * y2_;
    x2_ = x1_;
    x1_ = x;
    y2_ = y1_;
    y1_ = y;
    return y;
  }

 private:
  double b0_, b1_, b2_, a1_, a2_;
  double x1_ = 0, x2_ = 0, y1_ = 0, y2_ = 0;
  bool primed_ = false;
};

Trace Run(const config::Scenario& scenario, const plant::PlantParams& params,
          const Options& options) {
  plant::Plant plant(params);
  LowPass low_pass(options.cutoff_hz, options.rate_hz);
  Trace trace;
  trace.calibration_end_s = scenario.calibration_rest_s() + scenario.calibration_mvc_s();
  const int decimation =
      std::max(1, static_cast<int>(std::lround(1.0 / (options.rate_hz * kStepS))));
  double t_phase = 0.0;
  int step = 0;
  bool relax_seen = false;
  for (const auto& phase : scenario.phases()) {
    const double start = phase.start_activation();
    const double end = phase.has_end_activation() ? phase.end_activation() : start;
    const int steps = static_cast<int>(std::lround(phase.duration_s() / kStepS));
    if (!relax_seen && phase.label() == "relax" && t_phase > trace.calibration_end_s) {
      trace.plot_end_s = t_phase;
      relax_seen = true;
    }
    for (int i = 0; i < steps; ++i, ++step) {
      const double t = t_phase + i * kStepS;
      const double activation = start + (end - start) * i / std::max(1, steps);
      double direction = phase.label() == "uncoil" ? -1.0 : 1.0;
      if (phase.label() == "flick" || t < trace.calibration_end_s) direction = 0.0;
      double goal = activation > kThreshold ? direction * options.max_velocity_rad_s *
                                                  (activation - kThreshold) / (1.0 - kThreshold)
                                            : 0.0;
      const double coil_deg = plant.motor(0).position_rad * 180.0 / kPi;
      if ((goal > 0.0 && coil_deg >= options.travel_limit_deg) || (goal < 0.0 && coil_deg <= 0.0)) {
        goal = 0.0;  // the controller's travel limits
      }
      std::array<plant::MotorInput, 2> inputs{};
      inputs[0] = {true, goal, 3209.0};
      inputs[1] = {true, -goal, 3209.0};
      plant.Step(inputs, kStepS);
      if (plant.contact_began() && std::isnan(trace.contact_s)) trace.contact_s = t + kStepS;
      if (step % decimation == 0) {
        const auto& m = plant.motor(0);
        trace.rows.push_back({t + kStepS, goal, m.position_rad * 180.0 / kPi, m.velocity_rad_s,
                              m.current_ma, low_pass.Step(m.current_ma), plant.motor(1).current_ma,
                              plant.tentacle().in_contact});
      }
    }
    t_phase += steps * kStepS;
  }
  if (!relax_seen) trace.plot_end_s = t_phase;
  return trace;
}

/// Mean of a column over [t0, t1).
double MeanOver(const Trace& trace, double t0, double t1, bool filtered) {
  double sum = 0.0;
  int n = 0;
  for (const auto& r : trace.rows) {
    if (r.t_s >= t0 && r.t_s < t1) {
      sum += filtered ? r.filtered_ma : r.current_ma;
      ++n;
    }
  }
  return n > 0 ? sum / n : std::nan("");
}

/// Least-squares slope of the raw current over [t0, t1), mA/s.
double SlopeOver(const Trace& trace, double t0, double t1) {
  double n = 0, st = 0, sy = 0, stt = 0, sty = 0;
  for (const auto& r : trace.rows) {
    if (r.t_s < t0 || r.t_s >= t1) continue;
    n += 1;
    st += r.t_s;
    sy += r.current_ma;
    stt += r.t_s * r.t_s;
    sty += r.t_s * r.current_ma;
  }
  return (n * sty - st * sy) / (n * stt - st * st);
}

// ---------------------------------------------------------------------------------------------
// A minimal SVG plotter: panels with axes, ticks, polylines.

double NiceStep(double span, int ticks) {
  const double raw = span / ticks;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (raw <= m * power) return m * power;
  }
  return 10.0 * power;
}

struct Series {
  std::vector<double> x, y;
  std::string color;
  std::string label;
  double width = 1.2;
};

struct Panel {
  double left, top, width, height;  // pixels
  double x0, x1, y0, y1;            // data range
  std::string title, x_label, y_label;
};

class Svg {
 public:
  Svg(double width, double height) : width_(width), height_(height) {}
  void Draw(const Panel& p, const std::vector<Series>& series, double marker_x,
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
      out_ << "<line x1='" << p.left << "' y1='" << py(y) << "' x2='" << p.left + p.width
           << "' y2='" << py(y) << "' stroke='#e4e4e4'/>\n";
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
  void Caption(double x, double y, const std::string& text) {
    out_ << "<text x='" << x << "' y='" << y << "' font-size='12' fill='#555'>" << text
         << "</text>\n";
  }
  bool Save(const std::string& path) const {
    std::ofstream file(path);
    file << "<?xml version='1.0' encoding='UTF-8'?>\n<svg xmlns='http://www.w3.org/2000/svg' "
         << "width='" << width_ << "' height='" << height_
         << "' font-family='DejaVu Sans, Arial'>\n"
         << "<rect width='100%' height='100%' fill='white'/>\n"
         << out_.str() << "</svg>\n";
    return static_cast<bool>(file);
  }

 private:
  static std::string Number(double v) {
    char text[32];
    std::snprintf(text, sizeof(text), "%g", std::abs(v) < 1e-9 ? 0.0 : v);
    return text;
  }
  static std::string Fixed(double v) {
    char text[32];
    std::snprintf(text, sizeof(text), "%.1f", v);
    return text;
  }
  double width_, height_;
  std::ostringstream out_;
};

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
  bool help = false;
  Options options;
  app::Flags flags;
  flags.AddString("scenario", "tentacle.config.Scenario text file (required)", &scenario_path);
  flags.AddDouble("mass-g", "override the object's mass (and make it present)", &mass_g);
  flags.AddString("csv", "write the trace here", &csv_path);
  flags.AddString("svg", "write the paper-style current figure here", &svg_path);
  flags.AddString("compare-masses", "comma-separated masses, g, for --compare-svg", &compare);
  flags.AddString("compare-svg", "overlay of the filtered current per mass, aligned at contact",
                  &compare_svg);
  flags.AddDouble("rate-hz", "sample rate of the trace (the driver's read rate)", &options.rate_hz);
  flags.AddDouble("cutoff-hz", "low-pass cutoff of the filtered current", &options.cutoff_hz);
  flags.AddBool("help", "print this help and exit", &help);
  const std::string error = flags.Parse(argc, argv);
  if (!error.empty() || (!help && scenario_path.empty())) {
    std::fprintf(stderr, "tentacle-plant-trace: %s\n",
                 error.empty() ? "--scenario is required" : error.c_str());
    return 2;
  }
  if (help) {
    std::printf("%s", flags
                          .Usage("tentacle-plant-trace",
                                 "The plant through a scenario, offline: current CSV and "
                                 "figures.")
                          .c_str());
    return 0;
  }
  if (!(options.rate_hz > 0.0 && options.rate_hz <= 1000.0) || !(options.cutoff_hz > 0.0) ||
      options.cutoff_hz >= options.rate_hz / 2.0) {
    std::fprintf(stderr, "tentacle-plant-trace: need 0 < rate-hz <= 1000, 0 < cutoff < rate/2\n");
    return 2;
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
  const Trace trace = Run(scenario, params, options);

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
        SlopeOver(t, c - 2.0, c - 0.1), [&] {
          double ss = 0;
          int n = 0;
          for (const auto& r : t.rows) {
            if (r.t_s >= c - 1.0 && r.t_s < c - 0.1) {
              ss += (r.current_ma - r.filtered_ma) * (r.current_ma - r.filtered_ma);
              ++n;
            }
          }
          return n > 0 ? std::sqrt(ss / n) : 0.0;
        }());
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
      const Trace t = Run(variant, PlantParamsFromScenario(variant), options);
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
