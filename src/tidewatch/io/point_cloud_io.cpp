#include "tidewatch/io/point_cloud_io.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "tidewatch/io/point_cloud_detail.hpp"

namespace tidewatch::io {
namespace detail {

void fail(const std::string& source, const std::string& what) { throw PointCloudError(source + ": " + what); }

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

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

long parse_count(const std::string& source, const std::string& field, const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || v < 0 || errno == ERANGE) {
    fail(source, field + " = '" + text + "': expected a non-negative integer");
  }
  return v;
}

long checked_mul(const std::string& source, const std::string& what, long a, long b) {
  long r = 0;
  if (__builtin_mul_overflow(a, b, &r)) fail(source, what + ": size arithmetic overflows");
  return r;
}

long checked_add(const std::string& source, const std::string& what, long a, long b) {
  long r = 0;
  if (__builtin_add_overflow(a, b, &r)) fail(source, what + ": size arithmetic overflows");
  return r;
}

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

void Collector::add(double x, double y, double z, double i) {
  // Checked as float: a finite double beyond the float range (a PCD/PLY double of 1e300) becomes inf.
  const Point3f p(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  if (!p.allFinite()) {
    ++dropped;
    return;
  }
  cloud.points.push_back(p);
  if (with_intensity) cloud.intensity.push_back(static_cast<float>(i));
}

std::size_t split_header(const std::string& source, const std::string& data, const std::string& last_key,
                         std::vector<std::string>& lines) {
  const std::string key = lower(last_key);
  std::size_t pos = 0;
  while (pos < data.size() && lines.size() < 10000) {
    std::size_t eol = data.find('\n', pos);
    const bool last_line = eol == std::string::npos;
    if (last_line) eol = data.size();
    std::string line = data.substr(pos, eol - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
    pos = last_line ? data.size() : eol + 1;
    const auto tokens = split_ws(line);
    if (!tokens.empty() && lower(tokens[0]) == key) return pos;
  }
  fail(source, "truncated or malformed header: no '" + last_key + "' line");
}

}  // namespace detail

namespace {

std::string extension(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return detail::lower(path.substr(dot));
}

/// The whole file: its actual size bounds everything the readers allocate.
std::string read_all(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) detail::fail(path, "is a directory, not a point-cloud file");
  std::ifstream in(path, std::ios::binary);
  if (!in) detail::fail(path, "cannot open point-cloud file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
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
  detail::fail(path, "unknown point-cloud extension '" + e + "' (expected .pcd, .ply or .bin)");
}

PointCloud read_pcd(const std::string& path, PointCloudReadStats* stats) { return parse_pcd(read_all(path), path, stats); }
PointCloud read_ply(const std::string& path, PointCloudReadStats* stats) { return parse_ply(read_all(path), path, stats); }
PointCloud read_kitti_bin(const std::string& path, PointCloudReadStats* stats) {
  return parse_kitti_bin(read_all(path), path, stats);
}

// -------------------------------------------------------------------------------------------- KITTI
PointCloud parse_kitti_bin(const std::string& data, const std::string& source, PointCloudReadStats* stats) {
  if (data.size() % 16 != 0) {
    detail::fail(source, "truncated KITTI .bin: " + std::to_string(data.size()) +
                             " bytes is not a multiple of 16 (x, y, z, intensity float32 per point)");
  }
  const std::size_t n = data.size() / 16;
  detail::Collector out;
  out.with_intensity = true;
  out.cloud.points.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    float v[4];
    std::memcpy(v, data.data() + i * 16, 16);
    out.add(v[0], v[1], v[2], v[3]);
  }
  if (stats) {
    stats->format = "kitti-bin";
    stats->points_in_file = static_cast<long>(n);
    stats->dropped_nonfinite = out.dropped;
  }
  return std::move(out.cloud);
}

// ------------------------------------------------------------------------------------------ writers
namespace {
std::ofstream open_out(const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) detail::fail(path, "cannot open for writing");
  return out;
}
void close_out(std::ofstream& out, const std::string& path) {
  out.flush();
  if (!out) detail::fail(path, "write failed");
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
