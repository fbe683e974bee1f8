// The experiments' report: report.json's sections as Markdown tables with the paper's figures
// beside ours and how the protocols differ.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace tentacle::experiment {

/// The paper's response time (Experimental Validation): 77 +- 19 ms over 30 trials, and the
/// optimal range for prosthesis control it cites.
inline constexpr double kPaperResponseMeanMs = 77, kPaperResponseSdMs = 19;
inline constexpr int kPaperResponseTrials = 30;
inline constexpr double kOptimalLowMs = 100, kOptimalHighMs = 125;

/// The "## Response time" section of report.md from report.json's "response" (its
/// "configurations", each as ResponseReport makes it, and "conditions"); figures are linked as
/// `figures/response_<name>.svg`.
std::string ResponseMarkdown(const nlohmann::json& response);

/// The "## Zone feedback" section from report.json's "zones" (ZonesReport's figures plus
/// "conditions" and "rig"); its figure is `figures/zones.svg`.
std::string ZonesMarkdown(const nlohmann::json& zones);

}  // namespace tentacle::experiment
