// report.md's sections (report.h).
#include "tentacle/experiment/report.h"

#include <cstdio>

#include "tentacle/experiment/response.h"

namespace tentacle::experiment {

namespace {

std::string Fixed(double v, int decimals = 1) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", decimals, v);
  return text;
}

std::string MeanSd(const nlohmann::json& s) {
  return Fixed(s["mean"].get<double>()) + " ± " + Fixed(s["sd"].get<double>());
}

// The paper's value beside the interval of ours that its words describe.
std::string PaperCell(const std::string& interval) {
  if (interval == "threshold_to_bus") {
    return "77 ± 19 (n = 30) by its Methods: \"between the moment of detection and the "
           "transmission of the command to the motor\"";
  }
  if (interval == "threshold_to_motion") {
    return "77 ± 19 (n = 30) by its Results: \"between the detection of muscle activation and "
           "the initiation of motor movement\"";
  }
  if (interval == "onset_to_motion") {
    return "77 ± 19 (n = 30) if \"detection of muscle activation\" is read as the contraction's "
           "start";
  }
  return "—";
}

}  // namespace

std::string ResponseMarkdown(const nlohmann::json& response) {
  std::string md = "## Response time\n\n";
  md +=
      "The paper (Experimental Validation) reports 77 ± 19 ms over 30 trials. Its Methods "
      "measure it \"between the moment of detection [the filtered EMG over 30 % of the MVC] "
      "and the transmission of the command to the motor\", its Results \"between the "
      "detection of muscle activation and the initiation of motor movement\". Both start at "
      "the threshold crossing; the second ends later, at the motion. Neither includes the "
      "envelope's rise from the start of the contraction, unless \"detection of muscle "
      "activation\" means the contraction itself, so each of the three readings has its row. "
      "Here each trial's onset is the simulated muscle's contraction start (the scenario's "
      "phase, known exactly), the threshold crossing is the EMG sample whose activation first "
      "sets the intention (`header.origin_time_ns` of `tentacle/control/activation`), the goal "
      "is the first goal velocity of the trial written to the servo bus (`goal_write_time_ns` "
      "of `tentacle/actuation/motor_state`, motor 1) and the first motion is the first bus read "
      "of the shaft's Present Velocity at " +
      Fixed(kMotionRadS, 1) +
      " rad/s or more in that direction. Contractions vary in strength (0.45–1.0 of the MVC) "
      "and rise time (50–300 ms). All times in ms.\n\n";
  const nlohmann::json& conditions = response["conditions"];
  md += "Conditions: " + conditions.value("summary", std::string("-")) + "\n\n";
  md +=
      "The paper's own figure, 77 ms, lies below the 100–125 ms optimal range it cites for "
      "prosthesis control: its Discussion calls the system \"close to\" that range, its "
      "Conclusion \"within\" it; only the first holds.\n\n";
  for (const nlohmann::json& c : response["configurations"]) {
    const std::string name = c["name"];
    md += "### " + name + "\n\n" + c["description"].get<std::string>() + ". " +
          std::to_string(c["complete"].get<int>()) + " of " +
          std::to_string(c["trials"].size()) + " trials complete";
    if (c["incomplete"].get<int>() > 0) {
      md += " (the others: what the analysis did not see is in report.json)";
    }
    md += "; the rig's run: " + c["rig"].value("summary", std::string("-")) + ".\n\n";
    md += "| interval | ours: mean ± SD | p50 | p99 | min–max | paper |\n|---|---|---|---|---|---|\n";
    for (const auto& [interval, what] : ResponseIntervals()) {
      const nlohmann::json& s = c["intervals"][interval];
      if (s["n"].get<int>() == 0) continue;
      md += "| " + what + " | " + MeanSd(s) + " | " + Fixed(s["p50"]) + " | " +
            Fixed(s["p99"]) + " | " + Fixed(s["min"]) + "–" + Fixed(s["max"]) + " | " +
            PaperCell(interval) + " |\n";
    }
    md += "\n![" + name + "](figures/response_" + name + ".svg)\n\n";
    for (const char* interval : {"threshold_to_bus", "threshold_to_motion", "onset_to_motion"}) {
      const nlohmann::json& total = c["intervals"][interval];
      if (total["n"].get<int>() == 0) continue;
      const double mean = total["mean"].get<double>();
      std::string what = interval;
      for (const auto& [key, text] : ResponseIntervals()) {
        if (key == interval) what = text;
      }
      md += "- " + what + ": " + Fixed(mean) + " ms on average, ";
      const double paper_low = kPaperResponseMeanMs - kPaperResponseSdMs;
      const double paper_high = kPaperResponseMeanMs + kPaperResponseSdMs;
      if (mean < paper_low) md += "below the paper's 77 ± 19 ms band";
      else if (mean > paper_high) md += "above the paper's 77 ± 19 ms band";
      else md += "within the paper's 77 ± 19 ms band";
      md += "; ";
      if (mean < kOptimalLowMs) {
        md += Fixed(kOptimalLowMs - mean) + " ms short of";
      } else if (mean > kOptimalHighMs) {
        md += Fixed(mean - kOptimalHighMs) + " ms beyond";
      } else {
        md += "within";
      }
      md += " the 100–125 ms optimal range the paper cites.\n";
    }
    md += "\n";
  }
  return md;
}

}  // namespace tentacle::experiment
