#include "report_page.hpp"

#include <cmath>
#include <cstdio>
#include <regex>
#include <sstream>

namespace tidewatch::cli {
namespace {

std::string escape_html(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string unescape_html(std::string text) {
  for (const auto& [entity, c] : {std::pair<const char*, const char*>{"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""},
                                  {"&amp;", "&"}}) {
    for (auto pos = text.find(entity); pos != std::string::npos; pos = text.find(entity, pos + 1)) {
      text.replace(pos, std::string(entity).size(), c);
    }
  }
  return text;
}

std::string number_text(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

void collect(const nlohmann::json& node, const std::string& prefix, std::vector<std::pair<std::string, std::string>>& out) {
  for (const auto& [key, value] : node.items()) {
    const std::string name = prefix.empty() ? key : prefix + "." + key;
    if (value.is_object()) {
      collect(value, name, out);
    } else if (value.is_array()) {
      out.emplace_back(name, std::to_string(value.size()) + (value.size() == 1 ? " item" : " items"));
    } else if (value.is_number()) {
      out.emplace_back(name, number_text(value.get<double>()));
    } else if (value.is_boolean()) {
      out.emplace_back(name, value.get<bool>() ? "yes" : "no");
    } else if (value.is_string()) {
      out.emplace_back(name, value.get<std::string>());
    }
  }
}

constexpr const char* kStyle =
    "body{font-family:sans-serif;margin:2em;max-width:1400px;color:#222}"
    "section{border-top:1px solid #ccc;padding-top:1em;margin-top:1.5em}"
    ".run{display:flex;gap:2em;flex-wrap:wrap;align-items:flex-start}"
    "video,img.poster{max-width:820px;width:100%;background:#000}"
    "table{border-collapse:collapse;font-size:0.9em}td{padding:2px 10px;border-bottom:1px solid #eee}"
    "td.k{color:#555}code{background:#f4f4f4;padding:2px 4px}";

void write_table(std::ostringstream& os, const std::vector<std::pair<std::string, std::string>>& figures) {
  os << "<table>\n";
  for (const auto& [key, text] : figures) {
    os << "<tr><td class=\"k\">" << escape_html(key) << "</td><td>" << escape_html(text) << "</td></tr>\n";
  }
  os << "</table>\n";
}

void write_card(std::ostringstream& os, const RunCard& run) {
  os << "<section id=\"" << escape_html(run.name) << "\">\n<h2>" << escape_html(run.name) << "</h2>\n";
  if (!run.command.empty()) os << "<p><code>" << escape_html(run.command) << "</code></p>\n";
  os << "<div class=\"run\">\n";
  if (!run.video.empty()) {
    os << "<video controls loop muted autoplay playsinline";
    if (!run.poster.empty()) os << " poster=\"" << escape_html(run.poster) << "\"";
    os << "><source src=\"" << escape_html(run.video) << "\" type=\"video/webm\">the annotated video</video>\n";
  } else if (!run.poster.empty()) {
    os << "<img class=\"poster\" src=\"" << escape_html(run.poster) << "\" alt=\"" << escape_html(run.name) << "\">\n";
  }
  os << "<div>\n";
  if (!run.summary.is_null()) {
    write_table(os, key_figures(run.summary));
    os << "<details><summary>the whole summary</summary>\n";
    write_table(os, summary_figures(run.summary));
    os << "</details>\n";
  }
  if (!run.files.empty()) {
    os << "<p>Files:";
    for (const std::string& f : run.files) os << " <a href=\"" << escape_html(f) << "\">" << escape_html(f) << "</a>";
    os << "</p>\n";
  }
  os << "</div>\n</div>\n</section>\n";
}

}  // namespace

std::vector<std::pair<std::string, std::string>> summary_figures(const nlohmann::json& summary) {
  std::vector<std::pair<std::string, std::string>> out;
  if (summary.is_object()) collect(summary, "", out);
  return out;
}

std::vector<std::pair<std::string, std::string>> key_figures(const nlohmann::json& summary) {
  static const char* const kKeys[] = {"input",         "method",       "frames",          "interrupted",
                                      "valid_escape",  "upward_fallback", "neutral",      "skipped",
                                      "score.f_score", "score.tp",     "score.fp",        "score.fn",
                                      "obstacles",     "tracks",       "pipeline_ms_median", "frames_per_s"};
  const auto all = summary_figures(summary);
  std::vector<std::pair<std::string, std::string>> out;
  for (const char* key : kKeys) {
    for (const auto& figure : all) {
      if (figure.first == key) out.push_back(figure);
    }
  }
  return out;
}

std::string report_html(const std::string& title, const std::vector<RunCard>& runs) {
  std::ostringstream os;
  os << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" << escape_html(title)
     << "</title>\n<style>" << kStyle << "</style>\n</head>\n<body>\n<h1>" << escape_html(title) << "</h1>\n<p>";
  for (const RunCard& run : runs) os << "<a href=\"#" << escape_html(run.name) << "\">" << escape_html(run.name) << "</a> ";
  os << "</p>\n";
  for (const RunCard& run : runs) write_card(os, run);
  os << "</body>\n</html>\n";
  return os.str();
}

std::vector<std::string> referenced_paths(const std::string& html) {
  static const std::regex attribute(R"re(\b(?:src|href|poster)="([^"#][^"]*)")re");
  std::vector<std::string> out;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), attribute); it != std::sregex_iterator(); ++it) {
    out.push_back(unescape_html((*it)[1].str()));
  }
  return out;
}

}  // namespace tidewatch::cli
