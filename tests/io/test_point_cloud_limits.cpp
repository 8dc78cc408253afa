// Point-cloud headers that lie: counts whose size arithmetic overflows, counts far beyond the file's
// bytes, organised sizes that disagree with POINTS. Each must give a PointCloudError naming the field
// and the value, quickly and without reserving what the header claims.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "support/expect_error.hpp"
#include "tidewatch/io/point_cloud_io.hpp"

namespace fs = std::filesystem;
namespace tio = tidewatch::io;
using tidewatch::testing::expect_error_naming;

namespace {

std::string write_temp(const std::string& name, const std::string& bytes) {
  const fs::path dir = fs::temp_directory_path() / ("tidewatch_pclimits_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

std::string pcd_header(const std::string& count, const std::string& size_line, const std::string& width,
                       const std::string& points, const std::string& mode) {
  return "VERSION 0.7\nFIELDS x y z intensity\n" + size_line + "\nTYPE F F F F\nCOUNT " + count + "\nWIDTH " + width +
         "\nHEIGHT 1\nPOINTS " + points + "\nDATA " + mode + "\n";
}

/// Fails the test unless reading `path` throws a PointCloudError containing every needle, within 2 s.
void expect_refused(const std::string& path, std::initializer_list<std::string> needles) {
  const auto start = std::chrono::steady_clock::now();
  for (const auto& needle : needles) expect_error_naming<tio::PointCloudError>([&] { tio::read_point_cloud(path); }, needle);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
}

}  // namespace

TEST(PointCloudLimits, PcdBinaryCountWhoseRecordSizeOverflows) {
  // 4 + 4 + 4 + 4 x 1152921504606846973 wraps to a small size in 64 bits: the size check passed and the
  // reader ran out of bounds.
  const std::string path = write_temp("overflow.pcd", pcd_header("1 1 1 1152921504606846973", "SIZE 4 4 4 4", "2", "2",
                                                                 "binary") + std::string(32, '\0'));
  expect_refused(path, {path, "COUNT 1152921504606846973", "intensity"});
}

TEST(PointCloudLimits, PcdBinaryPointsTimesRecordOverflows) {
  const std::string path = write_temp("points_overflow.pcd",
                                      pcd_header("1 1 1 1", "SIZE 4 4 4 4", "1152921504606846976",
                                                 "1152921504606846976", "binary") + std::string(64, '\0'));
  expect_refused(path, {path, "1152921504606846976"});
}

TEST(PointCloudLimits, PcdAsciiCountBeyondTheFile) {
  // A 100-byte file whose COUNT asks for 2e9 numbers per point: refused before any allocation.
  const std::string path = write_temp("count.pcd", pcd_header("1 1 1 2000000000", "SIZE 4 4 4 4", "1", "1", "ascii") +
                                                       "1 2 3 4\n");
  expect_refused(path, {path, "COUNT 2000000000", "intensity"});
}

TEST(PointCloudLimits, PcdWidthAndPointsBeyondTheFile) {
  for (const std::string mode : {"ascii", "binary"}) {
    const std::string path = write_temp("width_" + mode + ".pcd",
                                        pcd_header("1 1 1 1", "SIZE 4 4 4 4", "4000000000", "4000000000", mode) + "1 2 3 4\n");
    expect_refused(path, {path, "4000000000", "truncated"});
  }
}

TEST(PointCloudLimits, PcdWidthTimesHeightMustEqualPoints) {
  const std::string path = write_temp("organised.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\n"
                                                       "HEIGHT 2\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6\n");
  expect_refused(path, {path, "POINTS 2", "WIDTH x HEIGHT", "3 x 2"});
}

TEST(PointCloudLimits, PcdCountZeroAndHugeSize) {
  const std::string zero = write_temp("zero.pcd", pcd_header("1 1 1 0", "SIZE 4 4 4 4", "1", "1", "ascii") + "1 2 3\n");
  expect_refused(zero, {zero, "COUNT 0"});
  // SIZE 4294967300 is 4 after a cast to 32 bits: it must be refused as it is written.
  const std::string size = write_temp("size.pcd", pcd_header("1 1 1 1", "SIZE 4 4 4 4294967300", "1", "1", "ascii") +
                                                      "1 2 3 4\n");
  expect_refused(size, {size, "4294967300"});
  const std::string range = write_temp("range.pcd", pcd_header("1 1 1 1", "SIZE 4 4 4 4", "99999999999999999999", "1",
                                                               "ascii") + "1 2 3 4\n");
  expect_refused(range, {range, "WIDTH", "99999999999999999999"});
}

TEST(PointCloudLimits, PlyVertexCountBeyondTheFile) {
  for (const std::string format : {"ascii", "binary_little_endian"}) {
    const std::string path = write_temp("v_" + format + ".ply", "ply\nformat " + format +
                                                                    " 1.0\nelement vertex 4000000000\nproperty float x\n"
                                                                    "property float y\nproperty float z\nend_header\n1 2 3\n");
    expect_refused(path, {path, "vertex", "4000000000"});
  }
}

TEST(PointCloudLimits, PlyElementCountsThatOverflowOrHoldNoData) {
  // An element before the vertices with a count whose byte size overflows.
  const std::string big = write_temp("face.ply", "ply\nformat binary_little_endian 1.0\nelement face 4611686018427387904\n"
                                                 "property int a\nelement vertex 1\nproperty float x\nproperty float y\n"
                                                 "property float z\nend_header\n" + std::string(12, '\0'));
  expect_refused(big, {big, "face", "4611686018427387904"});
  // Records without properties take no bytes: a huge count of them must not be walked one by one.
  const std::string empty = write_temp("empty.ply", "ply\nformat ascii 1.0\nelement nothing 9000000000000000000\n"
                                                    "element vertex 1\nproperty float x\nproperty float y\n"
                                                    "property float z\nend_header\n1 2 3\n");
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(tio::read_point_cloud(empty).size(), 1u);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
}

TEST(PointCloudLimits, ParsersFromMemoryGiveTheSameAnswers) {
  const std::string pcd = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n"
                          "1 2 3\n4 5 6";  // the last line without a newline: the smallest valid data
  tio::PointCloudReadStats stats;
  const auto cloud = tio::parse_pcd(pcd, "mem.pcd", &stats);
  ASSERT_EQ(cloud.size(), 2u);
  EXPECT_EQ(cloud.points[1], tidewatch::Point3f(4, 5, 6));
  EXPECT_EQ(stats.format, "pcd-ascii");
  const std::string ply = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                          "property float z\nend_header\n7 8 9";
  EXPECT_EQ(tio::parse_ply(ply, "mem.ply").points.at(0), tidewatch::Point3f(7, 8, 9));
  expect_error_naming<tio::PointCloudError>([] { tio::parse_kitti_bin(std::string(17, '\0'), "mem.bin"); }, "mem.bin");
}

TEST(PointCloudLimits, DoublesBeyondTheFloatRangeAreDroppedNotReturnedAsInf) {
  std::string pcd = "VERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary\n";
  for (const double v : {1e300, 1.0, 2.0, 3.0, 4.0, 5.0}) pcd.append(reinterpret_cast<const char*>(&v), 8);
  tio::PointCloudReadStats stats;
  const auto cloud = tio::parse_pcd(pcd, "big.pcd", &stats);
  ASSERT_EQ(cloud.size(), 1u);
  EXPECT_EQ(cloud.points[0], tidewatch::Point3f(3, 4, 5));
  EXPECT_EQ(stats.dropped_nonfinite, 1);
  const std::string ply = "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
                          "property double z\nend_header\n1 2 -1e39\n1 2 3\n";
  EXPECT_EQ(tio::parse_ply(ply, "big.ply").size(), 1u);
}
