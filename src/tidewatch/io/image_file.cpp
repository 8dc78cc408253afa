#include "tidewatch/io/image_file.hpp"

#include <opencv2/imgcodecs.hpp>

#include <climits>
#include <fstream>
#include <sstream>

namespace tidewatch::io {

namespace {

// JPEG markers (ITU T.81, table B.1).
constexpr unsigned char kSoi = 0xD8, kEoi = 0xD9, kSos = 0xDA, kTem = 0x01;
bool is_rst(unsigned char m) { return m >= 0xD0 && m <= 0xD7; }

/// From `pos` inside a scan's entropy-coded data: the offset of the next marker's 0xFF (a 0xFF followed
/// by neither a stuffed 0x00 nor a restart marker), or npos when the data ends first.
std::size_t end_of_scan(const std::string& b, std::size_t pos) {
  for (; pos + 1 < b.size(); ++pos) {
    if (static_cast<unsigned char>(b[pos]) != 0xFF) continue;
    const auto next = static_cast<unsigned char>(b[pos + 1]);
    if (next != 0x00 && next != 0xFF && !is_rst(next)) return pos;
  }
  return std::string::npos;
}

}  // namespace

std::string incomplete_jpeg_reason(const std::string& b) {
  const auto at = [&](std::size_t i) { return static_cast<unsigned char>(b[i]); };
  if (b.size() < 2 || at(0) != 0xFF || at(1) != kSoi) return "";
  std::size_t pos = 2;
  while (true) {
    // Bytes between segments are tolerated (decoders skip them with a warning); fill bytes 0xFF too.
    while (pos < b.size() && at(pos) != 0xFF) ++pos;
    while (pos < b.size() && at(pos) == 0xFF) ++pos;
    if (pos >= b.size()) return "JPEG data ends before the end-of-image marker (file truncated?)";
    const unsigned char marker = at(pos++);
    if (marker == kEoi) return "";
    if (marker == kTem || is_rst(marker) || marker == 0x00) continue;  // no length field
    if (pos + 2 > b.size()) return "JPEG data ends inside a marker segment (file truncated?)";
    const std::size_t length = (static_cast<std::size_t>(at(pos)) << 8) | at(pos + 1);
    if (length < 2) return "JPEG marker segment at byte " + std::to_string(pos - 2) + " has length " + std::to_string(length);
    if (length > b.size() - pos) {
      return "JPEG marker segment at byte " + std::to_string(pos - 2) + " declares " + std::to_string(length) +
             " bytes, the file has " + std::to_string(b.size() - pos) + " left (file truncated?)";
    }
    pos += length;
    if (marker == kSos) {
      pos = end_of_scan(b, pos);
      if (pos == std::string::npos) return "JPEG data ends inside the compressed image data (file truncated?)";
    }
  }
}

cv::Mat read_image_file(const std::string& path, int flags, std::string& problem) {
  problem.clear();
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  if (in) ss << in.rdbuf();
  if (!in || in.bad()) {
    problem = path + ": cannot read image file";
    return {};
  }
  const std::string bytes = ss.str();
  if (bytes.empty() || bytes.size() > static_cast<std::size_t>(INT_MAX)) {
    problem = path + ": " + (bytes.empty() ? "empty image file" : "image file larger than 2 GB");
    return {};
  }
  const std::string why = incomplete_jpeg_reason(bytes);
  if (!why.empty()) {
    problem = path + ": " + why;
    return {};
  }
  cv::Mat img;
  try {
    img = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data())), flags);
  } catch (const cv::Exception& e) {
    problem = path + ": cannot decode image: " + e.msg;
    return {};
  }
  if (img.empty()) problem = path + ": cannot decode image";
  return img;
}

}  // namespace tidewatch::io
