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
          std::to_string(c["complete"].get<int>()) + " of " + std::to_string(c["trials"].size()) +
          " trials complete";
    if (c["incomplete"].get<int>() > 0) {
      md += " (the others: what the analysis did not see is in report.json)";
    }
    md += "; the rig's run: " + c["rig"].value("summary", std::string("-")) + ".\n\n";
    md +=
        "| interval | ours: mean ± SD | p50 | p99 | min–max | paper |\n|---|---|---|---|---|---|\n";
    for (const auto& [interval, what] : ResponseIntervals()) {
      const nlohmann::json& s = c["intervals"][interval];
      if (s["n"].get<int>() == 0) continue;
      md += "| " + what + " | " + MeanSd(s) + " | " + Fixed(s["p50"]) + " | " + Fixed(s["p99"]) +
            " | " + Fixed(s["min"]) + "–" + Fixed(s["max"]) + " | " + PaperCell(interval) + " |\n";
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
      if (mean < paper_low)
        md += "below the paper's 77 ± 19 ms band";
      else if (mean > paper_high)
        md += "above the paper's 77 ± 19 ms band";
      else
        md += "within the paper's 77 ± 19 ms band";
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

std::string ZonesMarkdown(const nlohmann::json& zones) {
  std::string md = "## Zone feedback\n\n";
  md +=
      "The paper's haptic test: the user coils the tentacle and says which zone (1, 2 or 3; "
      "200° of motor rotation each) it is in from the vibration alone, while a hidden LED, lit "
      "by the system whenever a new zone is entered, is the reference; more than 30 trials with "
      "8 participants, all of whom identified the zone (no rate is given). Here the user is "
      "simulated: each trial coils into a randomised target zone (each zone equally often), "
      "stops, holds for 1.5 s, and uncoils with the triceps. The hidden reference is the "
      "coiling servo's rotation from the recording (`tentacle/actuation/motor_state`, motor 1) "
      "against the paper's borders (and the 10° rest band below which nothing vibrates); the "
      "tactors' onsets come from the band simulator's own microsecond log. The simulated "
      "participant answers with the number of tactors that started during the coil, the "
      "cumulative code the paper teaches; so the answer tests the system's side of the "
      "protocol (every border gives its tactor's onset, once, and nothing else starts), not "
      "a person's perception, for which `tentaclectl study zones` runs the protocol with a "
      "real band.\n\n";
  md += "Conditions: " + zones["conditions"].value("summary", std::string("-")) +
        "; the rig's run: " + zones["rig"].value("summary", std::string("-")) + ".\n\n";
  const int trials = static_cast<int>(zones["trials"].size());
  md += "| figure | ours | paper |\n|---|---|---|\n";
  md += "| trials (complete) | " + std::to_string(trials) + " (" +
        std::to_string(zones["complete"].get<int>()) +
        ") | \"more than 30 experiments involving 8 participants\" |\n";
  md += "| zone identified (counting the onsets) | " + std::to_string(zones["correct"].get<int>()) +
        " / " + std::to_string(trials) + " | all participants identified the zone |\n";
  md += "| stopped in the target zone (open-loop coil) | " +
        std::to_string(zones["on_target"].get<int>()) + " / " + std::to_string(trials) +
        " | — (the paper's users watched the tentacle) |\n";
  md += "| tactor onsets / zones entered | " + std::to_string(zones["onsets"].get<int>()) + " / " +
        std::to_string(zones["zones_entered"].get<int>()) + " | one tactor per zone |\n";
  const char* borders[][2] = {{"all", "every border"},
                              {"rest_band_10deg", "leaving rest (10°) -> tactor 1"},
                              {"border_200deg", "200° -> tactor 2"},
                              {"border_400deg", "400° -> tactor 3"}};
  for (const auto& [key, what] : borders) {
    const nlohmann::json& s = zones["latency_ms"][key];
    if (s["n"].get<int>() == 0) continue;
    md += std::string("| ") + what + ": border -> tactor onset, mean ± SD (p99, max), ms | " +
          MeanSd(s) + " (" + Fixed(s["p99"]) + ", " + Fixed(s["max"]) +
          "), n = " + std::to_string(s["n"].get<int>()) +
          " | not measured (its Discussion proposes it) |\n";
  }
  md +=
      "\nConfusion (rows: the reference's zone when the tentacle stopped, columns: the "
      "answer 0-3):\n\n| actual \\ answer | 0 | 1 | 2 | 3 |\n|---|---|---|---|---|\n";
  const nlohmann::json& confusion = zones["confusion_actual_by_answer"];
  for (std::size_t a = 0; a < confusion.size(); ++a) {
    md += "| " + std::to_string(a);
    for (const auto& n : confusion[a]) md += " | " + std::to_string(n.get<int>());
    md += " |\n";
  }
  md += "\n![zones](figures/zones.svg)\n\n";
  return md;
}

}  // namespace tentacle::experiment
