#include "tidewatch/io/file_storage_guard.hpp"

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <limits>
#include <stdexcept>

namespace tidewatch::io {

namespace {

/// Channels of a FileStorage element type such as "d", "3f", "u": the leading count, 1 by default.
long channels_of(const std::string& dt) {
  std::size_t i = 0;
  long n = 0;
  while (i < dt.size() && std::isdigit(static_cast<unsigned char>(dt[i])) && n < 1000) n = n * 10 + (dt[i++] - '0');
  if (i == dt.size() || dt.size() - i != 1 || std::string("ucwsifdh").find(dt[i]) == std::string::npos) {
    throw std::invalid_argument("element type dt '" + dt + "' is not a single OpenCV type (e.g. d, f, 3u)");
  }
  return i == 0 ? 1 : n;
}

long int_field(const cv::FileNode& node, const char* key) {
  const cv::FileNode n = node[key];
  if (n.empty() || !n.isInt()) throw std::invalid_argument(std::string("'") + key + "' missing or not an integer");
  const int v = static_cast<int>(n);
  if (v < 0) throw std::invalid_argument(std::string("'") + key + "' is negative (" + std::to_string(v) + ")");
  return v;
}

}  // namespace

namespace {

constexpr int kMaxYamlDepth = 16;

/// A plain scalar as OpenCV would have read it: an integer, a real, or else a string.
void write_scalar(cv::FileStorage& fs, const std::string& v) {
  char* end = nullptr;
  errno = 0;
  const long i = std::strtol(v.c_str(), &end, 10);
  if (!v.empty() && *end == '\0' && errno == 0 && i >= INT_MIN && i <= INT_MAX) {
    fs << static_cast<int>(i);
    return;
  }
  const double d = std::strtod(v.c_str(), &end);
  if (!v.empty() && *end == '\0') {
    fs << d;
    return;
  }
  // YAML's (and OpenCV's) spellings of the special reals: .nan, .inf, -.inf in any case.
  std::string low;
  for (char c : v) low += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (low == ".nan") {
    fs << std::numeric_limits<double>::quiet_NaN();
  } else if (low == ".inf" || low == "+.inf" || low == "-.inf") {
    fs << (low[0] == '-' ? -1.0 : 1.0) * std::numeric_limits<double>::infinity();
  } else {
    fs << v;
  }
}

void write_node(cv::FileStorage& fs, const YAML::Node& node, int depth) {
  if (depth > kMaxYamlDepth) throw std::invalid_argument("nested more than 16 levels");
  if (node.IsMap()) {
    if (depth > 0) fs << "{";
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) throw std::invalid_argument("a key that is not a name");
      fs << kv.first.as<std::string>();
      write_node(fs, kv.second, depth + 1);
    }
    if (depth > 0) fs << "}";
  } else if (node.IsSequence()) {
    fs << "[";
    for (const auto& item : node) write_node(fs, item, depth + 1);
    fs << "]";
  } else if (node.IsScalar()) {
    write_scalar(fs, node.as<std::string>());
  } else {
    fs << std::string();  // an empty value
  }
}

}  // namespace

std::string checked_file_storage_text(const std::string& text) {
  // OpenCV's XML parser dereferences a null pointer on text with NUL bytes; no text file holds them.
  const auto nul = text.find('\0');
  if (nul != std::string::npos) throw std::invalid_argument("a NUL byte at byte " + std::to_string(nul) + " (not text)");
  if (text.rfind("%YAML", 0) != 0) return text;
  // yaml-cpp does not know OpenCV's "%YAML:1.0" directive: the first line is left out.
  const auto eol = text.find('\n');
  YAML::Node root;
  try {
    root = YAML::Load(eol == std::string::npos ? std::string() : text.substr(eol + 1));
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(std::string("not well-formed YAML: ") + e.what());
  }
  if (!root.IsMap()) throw std::invalid_argument("the top level is not a mapping of named fields");
  try {
    cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    write_node(fs, root, 0);
    return fs.releaseAndGetString();
  } catch (const cv::Exception& e) {
    throw std::invalid_argument("not an OpenCV FileStorage document: " + e.msg);
  }
}

cv::Mat read_file_storage_matrix(const cv::FileNode& node, std::size_t max_elements) {
  if (!node.isMap()) throw std::invalid_argument("not an OpenCV matrix (expected rows, cols, dt, data)");
  const long rows = int_field(node, "rows"), cols = int_field(node, "cols");
  const cv::FileNode dt = node["dt"];
  if (dt.empty() || !dt.isString()) throw std::invalid_argument("'dt' missing or not a string");
  const long channels = channels_of(static_cast<std::string>(dt));
  const cv::FileNode data = node["data"];
  if (data.empty() || !data.isSeq()) throw std::invalid_argument("'data' missing or not a sequence");
  const std::size_t have = data.size();
  // rows, cols < 2^31 and channels < 1000: the product fits 64 bits.
  const auto declared = static_cast<unsigned long long>(rows) * static_cast<unsigned long long>(cols) *
                        static_cast<unsigned long long>(channels);
  if (declared != have) {
    throw std::invalid_argument(std::to_string(rows) + " x " + std::to_string(cols) + " x " + std::to_string(channels) +
                                " = " + std::to_string(declared) + " values declared, " + std::to_string(have) +
                                " in 'data'");
  }
  if (have > max_elements) {
    throw std::invalid_argument(std::to_string(have) + " values, more than the " + std::to_string(max_elements) +
                                " expected");
  }
  cv::Mat m;
  node >> m;
  return m;
}

}  // namespace tidewatch::io
