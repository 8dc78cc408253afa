// PCL's .pcd format, DATA ascii or binary (see point_cloud_io.hpp for what is accepted).
#include <cctype>
#include <cmath>
#include <vector>

#include "tidewatch/io/point_cloud_detail.hpp"

namespace tidewatch::io {
namespace {

using detail::checked_add;
using detail::checked_mul;
using detail::fail;

struct PcdField {
  std::string name;
  char kind = 'F';
  int size = 4;
  long count = 1;
  long offset = 0;  ///< bytes into the record (binary) or token index (ascii)
};

struct PcdHeader {
  std::vector<PcdField> layout;
  long points = 0;
  std::string mode;          ///< "ascii" or "binary"
  long record_bytes = 0;     ///< binary: bytes per point
  long record_tokens = 0;    ///< ascii: numbers per point
  int x = -1, y = -1, z = -1, intensity = -1;  ///< indices into layout; intensity -1 when absent
};

struct PcdHeaderLines {
  std::vector<std::string> fields, sizes, types, counts;
  long width = -1, height = 1, points = -1;
  std::string mode;
};

PcdHeaderLines read_header_lines(const std::string& source, const std::vector<std::string>& lines) {
  PcdHeaderLines h;
  for (const auto& line : lines) {
    auto t = detail::split_ws(line);
    if (t.empty() || t[0][0] == '#') continue;
    const std::string key = detail::lower(t[0]);
    t.erase(t.begin());
    if (key == "fields") h.fields = t;
    else if (key == "size") h.sizes = t;
    else if (key == "type") h.types = t;
    else if (key == "count") h.counts = t;
    else if (key == "width" && !t.empty()) h.width = detail::parse_count(source, "WIDTH", t[0]);
    else if (key == "height" && !t.empty()) h.height = detail::parse_count(source, "HEIGHT", t[0]);
    else if (key == "points" && !t.empty()) h.points = detail::parse_count(source, "POINTS", t[0]);
    else if (key == "data" && !t.empty()) h.mode = detail::lower(t[0]);
  }
  return h;
}

/// The number of points: POINTS, which must equal WIDTH x HEIGHT when WIDTH is given.
long point_count(const std::string& source, const PcdHeaderLines& h) {
  if (h.width < 0) {
    if (h.points < 0) fail(source, "PCD header has neither POINTS nor WIDTH");
    return h.points;
  }
  const long organised = checked_mul(source, "PCD WIDTH x HEIGHT (" + std::to_string(h.width) + " x " +
                                                 std::to_string(h.height) + ")", h.width, h.height);
  if (h.points >= 0 && h.points != organised) {
    fail(source, "PCD header: POINTS " + std::to_string(h.points) + " but WIDTH x HEIGHT = " + std::to_string(h.width) +
                     " x " + std::to_string(h.height) + " = " + std::to_string(organised) + " (they must agree)");
  }
  return organised;
}

/// `data_bytes`: what follows the header; a point's fields must fit in it (checked per field so that the
/// message names the COUNT that does not fit).
PcdHeader parse_header(const std::string& source, const std::vector<std::string>& lines, long data_bytes) {
  const PcdHeaderLines h = read_header_lines(source, lines);
  if (h.fields.empty()) fail(source, "PCD header has no FIELDS line");
  if (h.sizes.size() != h.fields.size() || h.types.size() != h.fields.size()) {
    fail(source, "PCD header: FIELDS, SIZE and TYPE must have the same number of entries (" +
                     std::to_string(h.fields.size()) + ", " + std::to_string(h.sizes.size()) + ", " +
                     std::to_string(h.types.size()) + ")");
  }
  std::vector<std::string> counts = h.counts;
  if (counts.empty()) counts.assign(h.fields.size(), "1");
  if (counts.size() != h.fields.size()) fail(source, "PCD header: COUNT must have one entry per field");
  PcdHeader out;
  out.points = point_count(source, h);
  out.mode = h.mode;
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    PcdField f;
    f.name = detail::lower(h.fields[i]);
    f.kind = static_cast<char>(std::toupper(static_cast<unsigned char>(h.types[i][0])));
    const long size = detail::parse_count(source, "SIZE of field '" + f.name + "'", h.sizes[i]);
    f.count = detail::parse_count(source, "COUNT of field '" + f.name + "'", counts[i]);
    const bool ok = (f.kind == 'F' && (size == 4 || size == 8)) ||
                    ((f.kind == 'I' || f.kind == 'U') && (size == 1 || size == 2 || size == 4));
    if (!ok) fail(source, "PCD field '" + f.name + "': unsupported TYPE " + h.types[i] + " SIZE " + h.sizes[i]);
    if (f.count < 1) fail(source, "PCD field '" + f.name + "': COUNT " + counts[i] + " (expected at least 1)");
    f.size = static_cast<int>(size);
    const bool ascii = out.mode == "ascii";
    if (out.points > 0 && f.count > (ascii ? (data_bytes + 1) / 2 : data_bytes / f.size)) {
      fail(source, "PCD field '" + f.name + "': COUNT " + counts[i] + " does not fit the " + std::to_string(data_bytes) +
                       " data bytes of the file (" + (ascii ? "2 bytes per ascii number" : "SIZE " + h.sizes[i] + " bytes each") + ")");
    }
    f.offset = out.mode == "ascii" ? out.record_tokens : out.record_bytes;
    const std::string what = "PCD record size (COUNT " + counts[i] + " of field '" + f.name + "')";
    out.record_bytes = checked_add(source, what, out.record_bytes, checked_mul(source, what, f.count, f.size));
    out.record_tokens = checked_add(source, what, out.record_tokens, f.count);
    out.layout.push_back(f);
  }
  for (int i = static_cast<int>(out.layout.size()) - 1; i >= 0; --i) {  // the first field of a name wins
    const std::string& name = out.layout[static_cast<std::size_t>(i)].name;
    if (name == "x") out.x = i;
    if (name == "y") out.y = i;
    if (name == "z") out.z = i;
    if (name == "intensity") out.intensity = i;
  }
  if (out.x < 0 || out.y < 0 || out.z < 0) fail(source, "PCD has no x, y, z fields");
  return out;
}

void read_ascii(const std::string& source, const std::string& data, std::size_t body, std::size_t header_lines,
                const PcdHeader& h, detail::Collector& out) {
  // A point of k numbers takes at least 2k bytes ("1 2 3\n"), the last line 2k - 1: check before reserving.
  const long have = static_cast<long>(data.size() - body);
  const long per_point = checked_mul(source, "PCD record size", h.record_tokens, 2);
  if (h.points > (have + 1) / per_point) {
    fail(source, "truncated PCD: " + std::to_string(h.points) + " points of " + std::to_string(h.record_tokens) +
                     " numbers need at least " + std::to_string(per_point) + " bytes each, the data has " +
                     std::to_string(have) + " bytes");
  }
  out.cloud.points.reserve(static_cast<std::size_t>(h.points));
  std::size_t pos = body;
  long line_no = static_cast<long>(header_lines);
  std::vector<double> values(static_cast<std::size_t>(h.record_tokens));
  std::vector<std::string> tok;
  for (long p = 0; p < h.points; ++p) {
    do {  // blank lines are skipped
      if (pos >= data.size()) {
        fail(source, "truncated PCD: header declares " + std::to_string(h.points) + " points, data has " +
                         std::to_string(p));
      }
      std::size_t eol = data.find('\n', pos);
      if (eol == std::string::npos) eol = data.size();
      tok = detail::split_ws(data.substr(pos, eol - pos));
      pos = eol + 1;
      ++line_no;
    } while (tok.empty());
    if (static_cast<long>(tok.size()) < h.record_tokens) {
      fail(source, "line " + std::to_string(line_no) + ": " + std::to_string(tok.size()) + " values, expected " +
                       std::to_string(h.record_tokens) + " (truncated?)");
    }
    for (std::size_t k = 0; k < values.size(); ++k) {
      if (!detail::parse_number(tok[k], values[k])) {
        fail(source, "line " + std::to_string(line_no) + ": '" + tok[k] + "' is not a number");
      }
    }
    const auto at = [&](int f) { return values[static_cast<std::size_t>(h.layout[static_cast<std::size_t>(f)].offset)]; };
    out.add(at(h.x), at(h.y), at(h.z), h.intensity >= 0 ? at(h.intensity) : 0.0);
  }
}

void read_binary(const std::string& source, const std::string& data, std::size_t body, const PcdHeader& h,
                 detail::Collector& out) {
  const long have = static_cast<long>(data.size() - body);
  // points x record_bytes <= have, written so that it cannot overflow.
  if (h.points > 0 && (h.record_bytes > have || h.points > have / h.record_bytes)) {
    fail(source, "truncated PCD: " + std::to_string(h.points) + " points x " + std::to_string(h.record_bytes) +
                     " bytes expected, " + std::to_string(have) + " bytes found");
  }
  out.cloud.points.reserve(static_cast<std::size_t>(h.points));
  const char* base = data.data() + body;
  const auto at = [&](const char* r, int i) {
    const PcdField& f = h.layout[static_cast<std::size_t>(i)];
    return detail::read_scalar(r + f.offset, f.kind, f.size);
  };
  for (long p = 0; p < h.points; ++p) {
    const char* r = base + p * h.record_bytes;
    out.add(at(r, h.x), at(r, h.y), at(r, h.z), h.intensity >= 0 ? at(r, h.intensity) : 0.0);
  }
}

}  // namespace

PointCloud parse_pcd(const std::string& data, const std::string& source, PointCloudReadStats* stats) {
  std::vector<std::string> lines;
  const std::size_t body = detail::split_header(source, data, "DATA", lines);
  const PcdHeader h = parse_header(source, lines, static_cast<long>(data.size() - body));
  detail::Collector out;
  out.with_intensity = h.intensity >= 0;
  if (h.mode == "ascii") {
    read_ascii(source, data, body, lines.size(), h, out);
  } else if (h.mode == "binary") {
    read_binary(source, data, body, h, out);
  } else {
    fail(source, "PCD DATA '" + h.mode + "' is not supported (expected ascii or binary)");
  }
  if (stats) {
    stats->format = "pcd-" + h.mode;
    stats->points_in_file = h.points;
    stats->dropped_nonfinite = out.dropped;
  }
  return std::move(out.cloud);
}

}  // namespace tidewatch::io
