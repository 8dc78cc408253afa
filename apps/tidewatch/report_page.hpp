#pragma once
// The page `tidewatch report` writes: one self-contained HTML file (no scripts, no server) that shows each
// run's annotated video (a WebM preview beside the page), its key figures and links to its files.
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace tidewatch::cli {

/// One run as the page shows it. Paths are relative to the page.
struct RunCard {
  std::string name;                 ///< heading, e.g. the run directory's name
  std::string command;              ///< the command line that made it ("" if unknown)
  std::string video;                ///< WebM preview, "" when the run has no video
  std::string poster;               ///< still frame shown before the video plays, may be ""
  nlohmann::json summary;           ///< the run's summary.json (null when it has none)
  std::vector<std::string> files;   ///< links to the run's own outputs
};

/// The scalar figures of a summary as (dotted key, text) pairs, in the summary's order; numbers with at
/// most 4 significant digits, lists as their length.
std::vector<std::pair<std::string, std::string>> summary_figures(const nlohmann::json& summary);

/// The figures a reader looks at first (escapes, fallbacks, scores, speed), those of them the summary has.
std::vector<std::pair<std::string, std::string>> key_figures(const nlohmann::json& summary);

/// The page. `title` heads it; every path of the cards is written as given (HTML-escaped).
std::string report_html(const std::string& title, const std::vector<RunCard>& runs);

/// Every path the page refers to (src, poster and href attributes), in page order.
std::vector<std::string> referenced_paths(const std::string& html);

}  // namespace tidewatch::cli
