#include "tidewatch/io/file_storage_guard.hpp"

#include <yaml-cpp/yaml.h>

#include <cctype>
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

void check_file_storage_yaml(const std::string& text) {
  // OpenCV's XML parser dereferences a null pointer on text with NUL bytes; no text file holds them.
  const auto nul = text.find('\0');
  if (nul != std::string::npos) throw std::invalid_argument("a NUL byte at byte " + std::to_string(nul) + " (not text)");
  if (text.rfind("%YAML", 0) != 0) return;
  // Its YAML parser loops forever on a line of four or more dashes ("----x"); only "---" starts a document.
  const auto dashes = text.find("\n----");
  if (dashes != std::string::npos) {
    throw std::invalid_argument("a line starting with '----' at byte " + std::to_string(dashes + 1));
  }
  // yaml-cpp does not know OpenCV's "%YAML:1.0" directive: the first line is left out.
  const auto eol = text.find('\n');
  YAML::Node root;
  try {
    root = YAML::Load(eol == std::string::npos ? std::string() : text.substr(eol + 1));
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(std::string("not well-formed YAML: ") + e.what());
  }
  if (!root.IsMap()) throw std::invalid_argument("the top level is not a mapping of named fields");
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
