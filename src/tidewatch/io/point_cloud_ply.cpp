// The .ply format, ascii 1.0 or binary_little_endian 1.0 (see point_cloud_io.hpp for what is accepted).
#include <sstream>
#include <vector>

#include "tidewatch/io/point_cloud_detail.hpp"

namespace tidewatch::io {
namespace {

using detail::checked_add;
using detail::checked_mul;
using detail::fail;

struct PlyProperty {
  std::string name;
  char kind = 'F';
  int size = 4;
  bool is_list = false;
  char count_kind = 'U';
  int count_size = 1;
};
struct PlyElement {
  std::string name;
  long count = 0;
  std::vector<PlyProperty> properties;
};
struct PlyHeader {
  bool ascii = false;
  std::vector<PlyElement> elements;
  std::size_t vertex = 0;  ///< index of the "vertex" element
  int x = -1, y = -1, z = -1, intensity = -1;
};

/// A list may not be longer than this (entries), whatever the file says.
constexpr double kMaxListLength = 1e7;

bool ply_type(const std::string& t, char& kind, int& size) {
  static const struct {
    const char* name;
    char kind;
    int size;
  } table[] = {{"char", 'I', 1},   {"int8", 'I', 1},    {"uchar", 'U', 1},  {"uint8", 'U', 1},
               {"short", 'I', 2},  {"int16", 'I', 2},   {"ushort", 'U', 2}, {"uint16", 'U', 2},
               {"int", 'I', 4},    {"int32", 'I', 4},   {"uint", 'U', 4},   {"uint32", 'U', 4},
               {"float", 'F', 4},  {"float32", 'F', 4}, {"double", 'F', 8}, {"float64", 'F', 8}};
  for (const auto& e : table) {
    if (t == e.name) {
      kind = e.kind;
      size = e.size;
      return true;
    }
  }
  return false;
}

PlyProperty parse_property(const std::string& source, const std::vector<std::string>& t, const std::string& line) {
  PlyProperty p;
  if (t.size() >= 5 && t[1] == "list") {
    p.is_list = true;
    if (!ply_type(t[2], p.count_kind, p.count_size) || !ply_type(t[3], p.kind, p.size)) {
      fail(source, "PLY header: unknown list type in '" + line + "'");
    }
    p.name = t[4];
  } else if (t.size() >= 3) {
    if (!ply_type(t[1], p.kind, p.size)) fail(source, "PLY header: unknown property type '" + t[1] + "'");
    p.name = t[2];
  } else {
    fail(source, "PLY header: malformed line '" + line + "'");
  }
  return p;
}

PlyHeader parse_header(const std::string& source, const std::vector<std::string>& lines) {
  PlyHeader h;
  std::string format;
  for (std::size_t li = 1; li < lines.size(); ++li) {
    const auto t = detail::split_ws(lines[li]);
    if (t.empty()) continue;
    if (t[0] == "format" && t.size() >= 2) {
      format = t[1];
    } else if (t[0] == "element" && t.size() >= 3) {
      h.elements.push_back({t[1], detail::parse_count(source, "PLY element '" + t[1] + "' count", t[2]), {}});
    } else if (t[0] == "property") {
      if (h.elements.empty()) fail(source, "PLY header: property before any element");
      h.elements.back().properties.push_back(parse_property(source, t, lines[li]));
    }
  }
  h.ascii = format == "ascii";
  if (!h.ascii && format != "binary_little_endian") {
    fail(source, "PLY format '" + format + "' is not supported (expected ascii or binary_little_endian)");
  }
  bool found = false;
  for (std::size_t e = 0; e < h.elements.size() && !found; ++e) {
    if (h.elements[e].name == "vertex") {
      h.vertex = e;
      found = true;
    }
  }
  if (!found) fail(source, "PLY has no vertex element");
  const auto& props = h.elements[h.vertex].properties;
  for (std::size_t k = 0; k < props.size(); ++k) {
    const int kk = static_cast<int>(k);
    if (props[k].name == "x") h.x = kk;
    if (props[k].name == "y") h.y = kk;
    if (props[k].name == "z") h.z = kk;
    if (props[k].name == "intensity") h.intensity = kk;
  }
  if (h.x < 0 || h.y < 0 || h.z < 0) fail(source, "PLY vertex element has no x, y, z properties");
  return h;
}

/// The elements up to the vertex element must fit the data: each record takes at least one byte per
/// binary scalar (a list at least its count) or two per ascii token. Checked before anything is reserved.
void check_counts_fit(const std::string& source, const PlyHeader& h, long data_bytes) {
  long need = 0;
  for (std::size_t e = 0; e <= h.vertex; ++e) {
    const PlyElement& el = h.elements[e];
    long record = 0;
    for (const auto& p : el.properties) record += h.ascii ? 2 : (p.is_list ? p.count_size : p.size);
    const std::string what = "PLY element '" + el.name + "' count " + std::to_string(el.count);
    need = checked_add(source, what, need, checked_mul(source, what, el.count, record));
    if (need > data_bytes + 1) {
      fail(source, "truncated PLY: element '" + el.name + "' declares " + std::to_string(el.count) +
                       " records of at least " + std::to_string(record) + " bytes; the data has " +
                       std::to_string(data_bytes) + " bytes");
    }
  }
}

void read_ascii(const std::string& source, const std::string& data, std::size_t body, const PlyHeader& h,
                detail::Collector& out) {
  std::istringstream in(data.substr(body));
  std::string tok;
  std::vector<double> values(h.elements[h.vertex].properties.size());
  auto next = [&](const std::string& where) {
    if (!(in >> tok)) fail(source, "truncated PLY: data ends inside " + where);
    double v;
    if (!detail::parse_number(tok, v)) fail(source, "PLY " + where + ": '" + tok + "' is not a number");
    return v;
  };
  for (std::size_t ei = 0; ei <= h.vertex; ++ei) {
    const PlyElement& e = h.elements[ei];
    if (e.properties.empty()) continue;  // records without properties hold no data
    for (long r = 0; r < e.count; ++r) {
      const std::string where = "element " + e.name + " " + std::to_string(r) + " of " + std::to_string(e.count);
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        if (e.properties[k].is_list) {
          const double n = next(where);
          if (!(n >= 0 && n < kMaxListLength)) fail(source, "PLY " + where + ": bad list length");
          for (long j = 0; j < static_cast<long>(n); ++j) next(where);
        } else {
          const double v = next(where);
          if (ei == h.vertex) values[k] = v;
        }
      }
      if (ei == h.vertex) {
        const auto at = [&](int i) { return values[static_cast<std::size_t>(i)]; };
        out.add(at(h.x), at(h.y), at(h.z), h.intensity >= 0 ? at(h.intensity) : 0.0);
      }
    }
  }
}

void read_binary(const std::string& source, const std::string& data, std::size_t body, const PlyHeader& h,
                 detail::Collector& out) {
  std::size_t pos = body;
  auto need = [&](std::size_t bytes, const std::string& where) {
    if (bytes > data.size() - pos) {
      fail(source, "truncated PLY: data ends inside " + where + " (" + std::to_string(data.size() - body) +
                       " data bytes)");
    }
  };
  std::vector<double> values(h.elements[h.vertex].properties.size());
  for (std::size_t ei = 0; ei <= h.vertex; ++ei) {
    const PlyElement& e = h.elements[ei];
    if (e.properties.empty()) continue;
    for (long r = 0; r < e.count; ++r) {
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const auto& p = e.properties[k];
        if (p.is_list) {
          need(static_cast<std::size_t>(p.count_size), "element " + e.name);
          const double n = detail::read_scalar(data.data() + pos, p.count_kind, p.count_size);
          pos += static_cast<std::size_t>(p.count_size);
          if (!(n >= 0 && n < kMaxListLength)) fail(source, "PLY element " + e.name + ": bad list length");
          const std::size_t bytes = static_cast<std::size_t>(n) * static_cast<std::size_t>(p.size);
          need(bytes, "element " + e.name);
          pos += bytes;
        } else {
          need(static_cast<std::size_t>(p.size),
               "element " + e.name + " " + std::to_string(r) + " of " + std::to_string(e.count));
          if (ei == h.vertex) values[k] = detail::read_scalar(data.data() + pos, p.kind, p.size);
          pos += static_cast<std::size_t>(p.size);
        }
      }
      if (ei == h.vertex) {
        const auto at = [&](int i) { return values[static_cast<std::size_t>(i)]; };
        out.add(at(h.x), at(h.y), at(h.z), h.intensity >= 0 ? at(h.intensity) : 0.0);
      }
    }
  }
}

}  // namespace

PointCloud parse_ply(const std::string& data, const std::string& source, PointCloudReadStats* stats) {
  if (data.compare(0, 3, "ply") != 0) fail(source, "not a PLY file (no 'ply' magic)");
  std::vector<std::string> lines;
  const std::size_t body = detail::split_header(source, data, "end_header", lines);
  const PlyHeader h = parse_header(source, lines);
  check_counts_fit(source, h, static_cast<long>(data.size() - body));
  detail::Collector out;
  out.with_intensity = h.intensity >= 0;
  out.cloud.points.reserve(static_cast<std::size_t>(h.elements[h.vertex].count));
  if (h.ascii) {
    read_ascii(source, data, body, h, out);
  } else {
    read_binary(source, data, body, h, out);
  }
  if (stats) {
    stats->format = h.ascii ? "ply-ascii" : "ply-binary";
    stats->points_in_file = h.elements[h.vertex].count;
    stats->dropped_nonfinite = out.dropped;
  }
  return std::move(out.cloud);
}

}  // namespace tidewatch::io
