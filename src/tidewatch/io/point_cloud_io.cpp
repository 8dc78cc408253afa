#include "tidewatch/io/point_cloud_io.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

namespace tidewatch::io {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string extension(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return lower(path.substr(dot));
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw PointCloudError(path + ": cannot open point-cloud file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw PointCloudError(path + ": " + what); }

std::vector<std::string> split_ws(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream ss(line);
  std::string t;
  while (ss >> t) out.push_back(t);
  return out;
}

bool parse_number(const std::string& t, double& v) {
  if (t.empty()) return false;
  char* end = nullptr;
  v = std::strtod(t.c_str(), &end);
  return end == t.c_str() + t.size();
}

long parse_count(const std::string& path, const std::string& field, const std::string& text) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (end != text.c_str() + text.size() || v < 0) fail(path, field + " = '" + text + "': expected a non-negative integer");
  return v;
}

// Reads a little-endian scalar of a PCD/PLY type ('F', 'I', 'U' with a size in bytes).
double read_scalar(const char* p, char kind, int size) {
  switch (kind) {
    case 'F':
      if (size == 4) {
        float f;
        std::memcpy(&f, p, 4);
        return f;
      } else {
        double d;
        std::memcpy(&d, p, 8);
        return d;
      }
    case 'I':
      if (size == 1) return static_cast<std::int8_t>(*p);
      if (size == 2) {
        std::int16_t v;
        std::memcpy(&v, p, 2);
        return v;
      }
      {
        std::int32_t v;
        std::memcpy(&v, p, 4);
        return v;
      }
    default:
      if (size == 1) return static_cast<std::uint8_t>(*p);
      if (size == 2) {
        std::uint16_t v;
        std::memcpy(&v, p, 2);
        return v;
      }
      {
        std::uint32_t v;
        std::memcpy(&v, p, 4);
        return v;
      }
  }
}

struct Collector {
  PointCloud cloud;
  long dropped = 0;
  bool with_intensity = false;
  void add(double x, double y, double z, double i) {
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
      ++dropped;
      return;
    }
    cloud.points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    if (with_intensity) cloud.intensity.push_back(static_cast<float>(i));
  }
};

// Splits the header off: returns the offset of the first data byte after the line starting with
// `last_key` (PCD "DATA", PLY "end_header"), and fills `lines`.
std::size_t split_header(const std::string& path, const std::string& data, const std::string& last_key,
                         std::vector<std::string>& lines) {
  std::size_t pos = 0;
  while (pos < data.size()) {
    std::size_t eol = data.find('\n', pos);
    const bool last_line = eol == std::string::npos;
    if (last_line) eol = data.size();
    std::string line = data.substr(pos, eol - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
    pos = last_line ? data.size() : eol + 1;
    const auto tokens = split_ws(line);
    if (!tokens.empty() && lower(tokens[0]) == lower(last_key)) return pos;
    if (lines.size() > 10000) break;
  }
  fail(path, "truncated or malformed header: no '" + last_key + "' line");
}

}  // namespace

bool is_point_cloud_file(const std::string& path) {
  const std::string e = extension(path);
  return e == ".pcd" || e == ".ply" || e == ".bin";
}

PointCloud read_point_cloud(const std::string& path, PointCloudReadStats* stats) {
  const std::string e = extension(path);
  if (e == ".pcd") return read_pcd(path, stats);
  if (e == ".ply") return read_ply(path, stats);
  if (e == ".bin") return read_kitti_bin(path, stats);
  fail(path, "unknown point-cloud extension '" + e + "' (expected .pcd, .ply or .bin)");
}

// ---------------------------------------------------------------------------------------------- PCD
PointCloud read_pcd(const std::string& path, PointCloudReadStats* stats) {
  const std::string data = read_all(path);
  std::vector<std::string> lines;
  const std::size_t body = split_header(path, data, "DATA", lines);
  std::vector<std::string> fields, sizes, types, counts;
  long width = -1, height = 1, points = -1;
  std::string mode;
  for (const auto& line : lines) {
    auto t = split_ws(line);
    if (t.empty() || t[0][0] == '#') continue;
    const std::string key = lower(t[0]);
    t.erase(t.begin());
    if (key == "fields") fields = t;
    else if (key == "size") sizes = t;
    else if (key == "type") types = t;
    else if (key == "count") counts = t;
    else if (key == "width" && !t.empty()) width = parse_count(path, "WIDTH", t[0]);
    else if (key == "height" && !t.empty()) height = parse_count(path, "HEIGHT", t[0]);
    else if (key == "points" && !t.empty()) points = parse_count(path, "POINTS", t[0]);
    else if (key == "data" && !t.empty()) mode = lower(t[0]);
  }
  if (fields.empty()) fail(path, "PCD header has no FIELDS line");
  if (sizes.size() != fields.size() || types.size() != fields.size()) {
    fail(path, "PCD header: FIELDS, SIZE and TYPE must have the same number of entries (" +
                   std::to_string(fields.size()) + ", " + std::to_string(sizes.size()) + ", " +
                   std::to_string(types.size()) + ")");
  }
  if (counts.empty()) counts.assign(fields.size(), "1");
  if (counts.size() != fields.size()) fail(path, "PCD header: COUNT must have one entry per field");
  if (points < 0) points = width >= 0 ? width * height : -1;
  if (points < 0) fail(path, "PCD header has neither POINTS nor WIDTH");
  struct Field {
    std::string name;
    char kind;
    int size;
    long count;
    long offset;  // bytes (binary) or token index (ascii)
  };
  std::vector<Field> layout;
  long record_bytes = 0, record_tokens = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    Field f{lower(fields[i]), static_cast<char>(std::toupper(static_cast<unsigned char>(types[i][0]))),
            static_cast<int>(parse_count(path, "SIZE", sizes[i])), parse_count(path, "COUNT", counts[i]), 0};
    const bool ok = (f.kind == 'F' && (f.size == 4 || f.size == 8)) ||
                    ((f.kind == 'I' || f.kind == 'U') && (f.size == 1 || f.size == 2 || f.size == 4));
    if (!ok) fail(path, "PCD field '" + f.name + "': unsupported TYPE " + types[i] + " SIZE " + sizes[i]);
    f.offset = mode == "ascii" ? record_tokens : record_bytes;
    record_bytes += f.size * f.count;
    record_tokens += f.count;
    layout.push_back(f);
  }
  auto find = [&](const std::string& name) -> const Field* {
    for (const auto& f : layout)
      if (f.name == name) return &f;
    return nullptr;
  };
  const Field *fx = find("x"), *fy = find("y"), *fz = find("z"), *fi = find("intensity");
  if (!fx || !fy || !fz) fail(path, "PCD has no x, y, z fields");
  Collector out;
  out.with_intensity = fi != nullptr;
  out.cloud.points.reserve(static_cast<std::size_t>(points));
  if (mode == "ascii") {
    std::size_t pos = body;
    long line_no = static_cast<long>(lines.size());
    std::vector<double> values(static_cast<std::size_t>(record_tokens));
    for (long p = 0; p < points; ++p) {
      // Skip blank lines.
      std::string line;
      do {
        if (pos >= data.size()) {
          fail(path, "truncated PCD: header declares " + std::to_string(points) + " points, data has " +
                         std::to_string(p));
        }
        std::size_t eol = data.find('\n', pos);
        if (eol == std::string::npos) eol = data.size();
        line = data.substr(pos, eol - pos);
        pos = eol + 1;
        ++line_no;
      } while (split_ws(line).empty());
      const auto tok = split_ws(line);
      if (static_cast<long>(tok.size()) < record_tokens) {
        fail(path, "line " + std::to_string(line_no) + ": " + std::to_string(tok.size()) + " values, expected " +
                       std::to_string(record_tokens) + " (truncated?)");
      }
      for (long k = 0; k < record_tokens; ++k) {
        if (!parse_number(tok[static_cast<std::size_t>(k)], values[static_cast<std::size_t>(k)])) {
          fail(path, "line " + std::to_string(line_no) + ": '" + tok[static_cast<std::size_t>(k)] + "' is not a number");
        }
      }
      out.add(values[static_cast<std::size_t>(fx->offset)], values[static_cast<std::size_t>(fy->offset)],
              values[static_cast<std::size_t>(fz->offset)], fi ? values[static_cast<std::size_t>(fi->offset)] : 0.0);
    }
    if (stats) stats->format = "pcd-ascii";
  } else if (mode == "binary") {
    const long need = points * record_bytes;
    const long have = static_cast<long>(data.size() - body);
    if (have < need) {
      fail(path, "truncated PCD: " + std::to_string(points) + " points x " + std::to_string(record_bytes) +
                     " bytes = " + std::to_string(need) + " bytes expected, " + std::to_string(have) + " found");
    }
    const char* base = data.data() + body;
    for (long p = 0; p < points; ++p) {
      const char* r = base + p * record_bytes;
      out.add(read_scalar(r + fx->offset, fx->kind, fx->size), read_scalar(r + fy->offset, fy->kind, fy->size),
              read_scalar(r + fz->offset, fz->kind, fz->size), fi ? read_scalar(r + fi->offset, fi->kind, fi->size) : 0.0);
    }
    if (stats) stats->format = "pcd-binary";
  } else {
    fail(path, "PCD DATA '" + mode + "' is not supported (expected ascii or binary)");
  }
  if (stats) {
    stats->points_in_file = points;
    stats->dropped_nonfinite = out.dropped;
  }
  return std::move(out.cloud);
}

// ---------------------------------------------------------------------------------------------- PLY
namespace {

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

}  // namespace

PointCloud read_ply(const std::string& path, PointCloudReadStats* stats) {
  const std::string data = read_all(path);
  if (data.compare(0, 3, "ply") != 0) fail(path, "not a PLY file (no 'ply' magic)");
  std::vector<std::string> lines;
  const std::size_t body = split_header(path, data, "end_header", lines);
  std::string format;
  std::vector<PlyElement> elements;
  for (std::size_t li = 1; li < lines.size(); ++li) {
    const auto t = split_ws(lines[li]);
    if (t.empty()) continue;
    if (t[0] == "format" && t.size() >= 2) {
      format = t[1];
    } else if (t[0] == "element" && t.size() >= 3) {
      elements.push_back({t[1], parse_count(path, "element " + t[1], t[2]), {}});
    } else if (t[0] == "property") {
      if (elements.empty()) fail(path, "PLY header: property before any element");
      PlyProperty p;
      if (t.size() >= 5 && t[1] == "list") {
        p.is_list = true;
        if (!ply_type(t[2], p.count_kind, p.count_size) || !ply_type(t[3], p.kind, p.size)) {
          fail(path, "PLY header: unknown list type in '" + lines[li] + "'");
        }
        p.name = t[4];
      } else if (t.size() >= 3) {
        if (!ply_type(t[1], p.kind, p.size)) fail(path, "PLY header: unknown property type '" + t[1] + "'");
        p.name = t[2];
      } else {
        fail(path, "PLY header: malformed line '" + lines[li] + "'");
      }
      elements.back().properties.push_back(p);
    }
  }
  const bool ascii = format == "ascii";
  if (!ascii && format != "binary_little_endian") {
    fail(path, "PLY format '" + format + "' is not supported (expected ascii or binary_little_endian)");
  }
  const PlyElement* vertex = nullptr;
  for (const auto& e : elements)
    if (e.name == "vertex") vertex = &e;
  if (!vertex) fail(path, "PLY has no vertex element");
  int ix = -1, iy = -1, iz = -1, ii = -1;
  for (std::size_t k = 0; k < vertex->properties.size(); ++k) {
    const auto& n = vertex->properties[k].name;
    const int kk = static_cast<int>(k);
    if (n == "x") ix = kk;
    if (n == "y") iy = kk;
    if (n == "z") iz = kk;
    if (n == "intensity") ii = kk;
  }
  if (ix < 0 || iy < 0 || iz < 0) fail(path, "PLY vertex element has no x, y, z properties");
  Collector out;
  out.with_intensity = ii >= 0;
  out.cloud.points.reserve(static_cast<std::size_t>(vertex->count));
  std::vector<double> values(vertex->properties.size());
  if (ascii) {
    std::istringstream in(data.substr(body));
    std::string tok;
    auto next = [&](const std::string& where) {
      if (!(in >> tok)) fail(path, "truncated PLY: data ends inside " + where);
      double v;
      if (!parse_number(tok, v)) fail(path, "PLY " + where + ": '" + tok + "' is not a number");
      return v;
    };
    for (const auto& e : elements) {
      for (long r = 0; r < e.count; ++r) {
        const std::string where = "element " + e.name + " " + std::to_string(r) + " of " + std::to_string(e.count);
        for (std::size_t k = 0; k < e.properties.size(); ++k) {
          if (e.properties[k].is_list) {
            const double n = next(where);
            if (!(n >= 0 && n < 1e7)) fail(path, "PLY " + where + ": bad list length");
            for (long j = 0; j < static_cast<long>(n); ++j) next(where);
          } else {
            const double v = next(where);
            if (&e == vertex) values[k] = v;
          }
        }
        if (&e == vertex) {
          out.add(values[static_cast<std::size_t>(ix)], values[static_cast<std::size_t>(iy)],
                  values[static_cast<std::size_t>(iz)], ii >= 0 ? values[static_cast<std::size_t>(ii)] : 0.0);
        }
      }
      if (&e == vertex) break;  // later elements are not needed
    }
  } else {
    std::size_t pos = body;
    auto need = [&](std::size_t bytes, const std::string& where) {
      if (pos + bytes > data.size()) {
        fail(path, "truncated PLY: data ends inside " + where + " (" + std::to_string(data.size() - body) +
                       " data bytes)");
      }
    };
    for (const auto& e : elements) {
      for (long r = 0; r < e.count; ++r) {
        for (std::size_t k = 0; k < e.properties.size(); ++k) {
          const auto& p = e.properties[k];
          if (p.is_list) {
            need(static_cast<std::size_t>(p.count_size), "element " + e.name);
            const double n = read_scalar(data.data() + pos, p.count_kind, p.count_size);
            pos += static_cast<std::size_t>(p.count_size);
            if (!(n >= 0 && n < 1e7)) fail(path, "PLY element " + e.name + ": bad list length");
            const std::size_t bytes = static_cast<std::size_t>(n) * static_cast<std::size_t>(p.size);
            need(bytes, "element " + e.name);
            pos += bytes;
          } else {
            need(static_cast<std::size_t>(p.size),
                 "element " + e.name + " " + std::to_string(r) + " of " + std::to_string(e.count));
            if (&e == vertex) values[k] = read_scalar(data.data() + pos, p.kind, p.size);
            pos += static_cast<std::size_t>(p.size);
          }
        }
        if (&e == vertex) {
          out.add(values[static_cast<std::size_t>(ix)], values[static_cast<std::size_t>(iy)],
                  values[static_cast<std::size_t>(iz)], ii >= 0 ? values[static_cast<std::size_t>(ii)] : 0.0);
        }
      }
      if (&e == vertex) break;
    }
  }
  if (stats) {
    stats->format = ascii ? "ply-ascii" : "ply-binary";
    stats->points_in_file = vertex->count;
    stats->dropped_nonfinite = out.dropped;
  }
  return std::move(out.cloud);
}

// -------------------------------------------------------------------------------------------- KITTI
PointCloud read_kitti_bin(const std::string& path, PointCloudReadStats* stats) {
  const std::string data = read_all(path);
  if (data.size() % 16 != 0) {
    fail(path, "truncated KITTI .bin: " + std::to_string(data.size()) +
                   " bytes is not a multiple of 16 (x, y, z, intensity float32 per point)");
  }
  const long n = static_cast<long>(data.size() / 16);
  Collector out;
  out.with_intensity = true;
  out.cloud.points.reserve(static_cast<std::size_t>(n));
  for (long i = 0; i < n; ++i) {
    float v[4];
    std::memcpy(v, data.data() + i * 16, 16);
    out.add(v[0], v[1], v[2], v[3]);
  }
  if (stats) {
    stats->format = "kitti-bin";
    stats->points_in_file = n;
    stats->dropped_nonfinite = out.dropped;
  }
  return std::move(out.cloud);
}

// ------------------------------------------------------------------------------------------ writers
namespace {
std::ofstream open_out(const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) fail(path, "cannot open for writing");
  return out;
}
void close_out(std::ofstream& out, const std::string& path) {
  out.flush();
  if (!out) fail(path, "write failed");
}

// The point records of PLY and PCD files: x y z [intensity] as float32 little-endian, or as text lines.
void write_point_records(std::ofstream& out, const PointCloud& cloud, bool binary) {
  const bool with_i = cloud.has_intensity();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud.points[i];
    if (binary) {
      out.write(reinterpret_cast<const char*>(p.data()), 12);
      if (with_i) out.write(reinterpret_cast<const char*>(&cloud.intensity[i]), 4);
    } else {
      out << p.x() << ' ' << p.y() << ' ' << p.z();
      if (with_i) out << ' ' << cloud.intensity[i];
      out << '\n';
    }
  }
}
}  // namespace

void write_ply(const std::string& path, const PointCloud& cloud, bool binary) {
  std::ofstream out = open_out(path);
  const bool with_i = cloud.has_intensity();
  out << "ply\nformat " << (binary ? "binary_little_endian" : "ascii") << " 1.0\ncomment tidewatch\n"
      << "element vertex " << cloud.size() << "\nproperty float x\nproperty float y\nproperty float z\n";
  if (with_i) out << "property float intensity\n";
  out << "end_header\n";
  write_point_records(out, cloud, binary);
  close_out(out, path);
}

void write_pcd(const std::string& path, const PointCloud& cloud, bool binary) {
  std::ofstream out = open_out(path);
  const bool with_i = cloud.has_intensity();
  out << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z" << (with_i ? " intensity" : "")
      << "\nSIZE 4 4 4" << (with_i ? " 4" : "") << "\nTYPE F F F" << (with_i ? " F" : "") << "\nCOUNT 1 1 1"
      << (with_i ? " 1" : "") << "\nWIDTH " << cloud.size() << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS "
      << cloud.size() << "\nDATA " << (binary ? "binary" : "ascii") << "\n";
  out.precision(9);
  write_point_records(out, cloud, binary);
  close_out(out, path);
}

void write_kitti_bin(const std::string& path, const PointCloud& cloud) {
  std::ofstream out = open_out(path);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float v[4] = {cloud.points[i].x(), cloud.points[i].y(), cloud.points[i].z(),
                        cloud.has_intensity() ? cloud.intensity[i] : 0.0f};
    out.write(reinterpret_cast<const char*>(v), 16);
  }
  close_out(out, path);
}

CloudAxes parse_cloud_axes(const std::string& text) {
  if (text == "camera") return CloudAxes::kCamera;
  if (text == "flu") return CloudAxes::kFlu;
  throw PointCloudError("cloud axes '" + text + "': expected camera (x right, y down, z forward) or flu "
                        "(x forward, y left, z up)");
}

void to_camera_axes(PointCloud& cloud, CloudAxes axes) {
  if (axes == CloudAxes::kCamera) return;
  for (auto& p : cloud.points) p = Point3f(-p.y(), -p.z(), p.x());
}

}  // namespace tidewatch::io
