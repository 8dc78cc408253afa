#pragma once
// Pieces shared by the point-cloud readers (point_cloud_pcd.cpp, point_cloud_ply.cpp, point_cloud_io.cpp);
// not part of the public interface.
//
// Every size a header declares is checked against the bytes actually left in the file before anything
// is reserved or read, with overflow-checked arithmetic: a header never decides how much memory is used.
#include <cstddef>
#include <string>
#include <vector>

#include "tidewatch/io/point_cloud_io.hpp"

namespace tidewatch::io::detail {

[[noreturn]] void fail(const std::string& source, const std::string& what);

std::string lower(std::string s);
std::vector<std::string> split_ws(const std::string& line);
/// Whole-token strtod; false for an empty or partly numeric token.
bool parse_number(const std::string& token, double& value);
/// A non-negative decimal integer that fits a long; otherwise a PointCloudError naming `field` and the text.
long parse_count(const std::string& source, const std::string& field, const std::string& text);
/// a * b, or a PointCloudError naming `what` when the product does not fit a long (a, b >= 0).
long checked_mul(const std::string& source, const std::string& what, long a, long b);
/// a + b, or a PointCloudError naming `what` on overflow (a, b >= 0).
long checked_add(const std::string& source, const std::string& what, long a, long b);

/// Reads a little-endian scalar of a PCD/PLY type ('F', 'I', 'U' with a size of 1, 2, 4 or 8 bytes).
double read_scalar(const char* p, char kind, int size);

/// Splits the header off: returns the offset of the first data byte after the line whose first token is
/// `last_key` (PCD "DATA", PLY "end_header"), and fills `lines`.
std::size_t split_header(const std::string& source, const std::string& data, const std::string& last_key,
                         std::vector<std::string>& lines);

/// Collects points, dropping (and counting) those with a NaN or infinite coordinate.
struct Collector {
  PointCloud cloud;
  long dropped = 0;
  bool with_intensity = false;
  void add(double x, double y, double z, double i);
};

}  // namespace tidewatch::io::detail
