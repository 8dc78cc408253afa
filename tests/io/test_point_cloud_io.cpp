// Point-cloud readers and writers: round trips, hand-written files, truncation, NaN/inf, empty files.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "tidewatch/io/point_cloud_io.hpp"
#include "tidewatch/io/point_cloud_sequence.hpp"

namespace fs = std::filesystem;
namespace tio = tidewatch::io;
using tidewatch::PointCloud;

namespace {

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("tidewatch_pcio_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
  static inline int counter_ = 0;
};

PointCloud random_cloud(int n, bool intensity, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-50, 50);
  PointCloud c;
  for (int i = 0; i < n; ++i) {
    c.points.emplace_back(u(rng), u(rng), u(rng));
    if (intensity) c.intensity.push_back(u(rng));
  }
  return c;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

void expect_same(const PointCloud& a, const PointCloud& b, float tol) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.has_intensity(), b.has_intensity());
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(a.points[i][k], b.points[i][k], tol) << i;
    if (a.has_intensity()) {
      ASSERT_NEAR(a.intensity[i], b.intensity[i], tol);
    }
  }
}

template <class T>
void put(std::string& s, T v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

}  // namespace

struct RoundTripCase {
  const char* ext;
  bool binary;
  bool intensity;
};

class RoundTrip : public ::testing::TestWithParam<RoundTripCase> {};

TEST_P(RoundTrip, WriteThenRead) {
  const auto c = GetParam();
  TempDir dir;
  const PointCloud cloud = random_cloud(537, c.intensity, 7);
  const std::string path = dir.file(std::string("cloud") + c.ext);
  const std::string ext = c.ext;
  if (ext == ".ply") tio::write_ply(path, cloud, c.binary);
  if (ext == ".pcd") tio::write_pcd(path, cloud, c.binary);
  if (ext == ".bin") tio::write_kitti_bin(path, cloud);
  tio::PointCloudReadStats stats;
  const PointCloud back = tio::read_point_cloud(path, &stats);
  EXPECT_EQ(stats.points_in_file, 537);
  EXPECT_EQ(stats.dropped_nonfinite, 0);
  if (ext == ".bin") {
    ASSERT_TRUE(back.has_intensity());  // KITTI always carries intensity (0 when the cloud had none)
    ASSERT_EQ(back.size(), cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) ASSERT_EQ(back.points[i], cloud.points[i]);
  } else {
    expect_same(cloud, back, c.binary ? 0.0f : 1e-3f);
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, RoundTrip,
                         ::testing::Values(RoundTripCase{".ply", true, false}, RoundTripCase{".ply", true, true},
                                           RoundTripCase{".ply", false, false}, RoundTripCase{".ply", false, true},
                                           RoundTripCase{".pcd", true, false}, RoundTripCase{".pcd", true, true},
                                           RoundTripCase{".pcd", false, false}, RoundTripCase{".pcd", false, true},
                                           RoundTripCase{".bin", true, true}));

TEST(Pcd, HandWrittenAsciiWithExtraFieldsAndNan) {
  TempDir dir;
  const std::string path = dir.file("a.pcd");
  write_text(path,
             "# .PCD v0.7\nVERSION 0.7\nFIELDS normal x y z rgb intensity\nSIZE 4 4 4 4 4 4\nTYPE F F F F U F\n"
             "COUNT 3 1 1 1 1 1\nWIDTH 4\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n"
             "0 0 1 1.5 2.5 3.5 4278190080 7\n"
             "0 0 1 nan nan nan 0 0\n"
             "\n"
             "0 0 1 -1 inf 2 0 1\n"
             "0 0 1 4 5 6 0 9\n");
  tio::PointCloudReadStats stats;
  const PointCloud c = tio::read_pcd(path, &stats);
  EXPECT_EQ(stats.format, "pcd-ascii");
  EXPECT_EQ(stats.points_in_file, 4);
  EXPECT_EQ(stats.dropped_nonfinite, 2);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.points[0], tidewatch::Point3f(1.5f, 2.5f, 3.5f));
  EXPECT_EQ(c.points[1], tidewatch::Point3f(4, 5, 6));
  ASSERT_TRUE(c.has_intensity());
  EXPECT_FLOAT_EQ(c.intensity[1], 9.0f);
}

TEST(Pcd, HandWrittenBinaryMixedTypes) {
  TempDir dir;
  const std::string path = dir.file("b.pcd");
  std::string s =
      "VERSION 0.7\nFIELDS label x y z\nSIZE 1 8 8 4\nTYPE U F F F\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 2\n"
      "POINTS 4\nDATA binary\n";
  const double xs[4] = {1, 2, std::numeric_limits<double>::quiet_NaN(), 4};
  for (int i = 0; i < 4; ++i) {
    put<std::uint8_t>(s, static_cast<std::uint8_t>(i));
    put<double>(s, xs[i]);
    put<double>(s, -xs[i]);
    put<float>(s, static_cast<float>(10 + i));
  }
  write_text(path, s);
  tio::PointCloudReadStats stats;
  const PointCloud c = tio::read_point_cloud(path, &stats);
  EXPECT_EQ(stats.format, "pcd-binary");
  EXPECT_EQ(stats.dropped_nonfinite, 1);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c.points[2], tidewatch::Point3f(4, -4, 13));
  EXPECT_FALSE(c.has_intensity());
  // Truncated by one byte.
  write_text(path, s.substr(0, s.size() - 1));
  try {
    tio::read_point_cloud(path);
    FAIL() << "expected a truncation error";
  } catch (const tio::PointCloudError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
}

TEST(Pcd, MalformedAndUnsupported) {
  TempDir dir;
  const std::string path = dir.file("c.pcd");
  write_text(path, "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 3\nDATA ascii\n1 2 3\n4 5 6\n");
  EXPECT_THROW(tio::read_pcd(path), tio::PointCloudError);  // 2 of 3 lines
  write_text(path, "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2\n");
  EXPECT_THROW(tio::read_pcd(path), tio::PointCloudError);  // short line
  write_text(path, "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 abc\n");
  EXPECT_THROW(tio::read_pcd(path), tio::PointCloudError);
  write_text(path, "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA binary_compressed\nxxxx");
  EXPECT_THROW(tio::read_pcd(path), tio::PointCloudError);
  write_text(path, "VERSION 0.7\nFIELDS a b c\nSIZE 4 4 4\nTYPE F F F\nPOINTS 0\nDATA ascii\n");
  EXPECT_THROW(tio::read_pcd(path), tio::PointCloudError);  // no x y z
  write_text(path, "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n");
  EXPECT_THROW(tio::read_pcd(path), tio::PointCloudError);  // header cut before DATA
  write_text(path, "");
  EXPECT_THROW(tio::read_pcd(path), tio::PointCloudError);
  EXPECT_THROW(tio::read_pcd(dir.file("missing.pcd")), tio::PointCloudError);
  // A valid empty cloud is not an error.
  write_text(path, "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 0\nHEIGHT 1\nPOINTS 0\nDATA binary\n");
  EXPECT_TRUE(tio::read_pcd(path).empty());
}

TEST(Ply, HandWrittenBinaryWithFaceElementFirstAndDoubles) {
  TempDir dir;
  const std::string path = dir.file("m.ply");
  std::string s =
      "ply\nformat binary_little_endian 1.0\ncomment made by hand\nelement face 2\n"
      "property list uchar int vertex_indices\nelement vertex 3\nproperty double x\nproperty double y\n"
      "property double z\nproperty uchar red\nproperty float intensity\nend_header\n";
  put<std::uint8_t>(s, 3);
  put<int>(s, 0), put<int>(s, 1), put<int>(s, 2);
  put<std::uint8_t>(s, 1);
  put<int>(s, 2);
  const double v[3][3] = {{1, 2, 3}, {4, std::numeric_limits<double>::infinity(), 6}, {7, 8, 9}};
  for (int i = 0; i < 3; ++i) {
    put<double>(s, v[i][0]), put<double>(s, v[i][1]), put<double>(s, v[i][2]);
    put<std::uint8_t>(s, 200);
    put<float>(s, 0.5f * static_cast<float>(i));
  }
  write_text(path, s);
  tio::PointCloudReadStats stats;
  const PointCloud c = tio::read_ply(path, &stats);
  EXPECT_EQ(stats.format, "ply-binary");
  EXPECT_EQ(stats.dropped_nonfinite, 1);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.points[1], tidewatch::Point3f(7, 8, 9));
  ASSERT_TRUE(c.has_intensity());
  EXPECT_FLOAT_EQ(c.intensity[1], 1.0f);
  for (std::size_t cut : {s.size() - 1, s.size() - 20}) {
    write_text(path, s.substr(0, cut));
    EXPECT_THROW(tio::read_ply(path), tio::PointCloudError) << cut;
  }
}

TEST(Ply, AsciiTruncatedAndUnsupported) {
  TempDir dir;
  const std::string path = dir.file("a.ply");
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  write_text(path, header + "1 2 3\n4 5 6\n7 8 9\n3 0 1 2\n");
  EXPECT_EQ(tio::read_ply(path).size(), 3u);
  write_text(path, header + "1 2 3\n4 5 6\n7 8\n");
  EXPECT_THROW(tio::read_ply(path), tio::PointCloudError);
  write_text(path, header + "1 2 3\nnan 5 6\n7 8 -inf\n");
  tio::PointCloudReadStats stats;
  EXPECT_EQ(tio::read_ply(path, &stats).size(), 1u);
  EXPECT_EQ(stats.dropped_nonfinite, 2);
  write_text(path, "ply\nformat binary_big_endian 1.0\nelement vertex 0\nproperty float x\nend_header\n");
  EXPECT_THROW(tio::read_ply(path), tio::PointCloudError);
  write_text(path, "not a ply\n");
  EXPECT_THROW(tio::read_ply(path), tio::PointCloudError);
  write_text(path, "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n");  // no end_header
  EXPECT_THROW(tio::read_ply(path), tio::PointCloudError);
}

TEST(KittiBin, TruncatedNanAndEmpty) {
  TempDir dir;
  const std::string path = dir.file("k.bin");
  std::string s;
  const float pts[3][4] = {{1, 2, 3, 0.1f}, {std::numeric_limits<float>::quiet_NaN(), 0, 0, 0}, {4, 5, 6, 0.2f}};
  for (const auto& p : pts)
    for (float v : p) put<float>(s, v);
  write_text(path, s);
  tio::PointCloudReadStats stats;
  const PointCloud c = tio::read_kitti_bin(path, &stats);
  EXPECT_EQ(stats.points_in_file, 3);
  EXPECT_EQ(stats.dropped_nonfinite, 1);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_FLOAT_EQ(c.intensity[1], 0.2f);
  write_text(path, s.substr(0, 40));
  EXPECT_THROW(tio::read_kitti_bin(path), tio::PointCloudError);
  write_text(path, "");
  EXPECT_TRUE(tio::read_kitti_bin(path).empty());
  EXPECT_THROW(tio::read_point_cloud(dir.file("x.xyz")), tio::PointCloudError);
}

TEST(CloudAxes, FluToCamera) {
  PointCloud c;
  c.points.emplace_back(10.0f, 2.0f, -0.5f);  // 10 m ahead, 2 m to the left, 0.5 m below the sensor
  tio::to_camera_axes(c, tio::parse_cloud_axes("flu"));
  EXPECT_EQ(c.points[0], tidewatch::Point3f(-2.0f, 0.5f, 10.0f));
  EXPECT_THROW(tio::parse_cloud_axes("enu"), tio::PointCloudError);
}

TEST(PointCloudSequence, FilesAndImu) {
  TempDir dir;
  tio::write_pcd(dir.file("000002.pcd"), random_cloud(10, false, 1), true);
  tio::write_ply(dir.file("000001.ply"), random_cloud(12, false, 2), false);
  tio::write_kitti_bin(dir.file("000003.bin"), random_cloud(14, true, 3));
  write_text(dir.file("notes.txt"), "ignored");
  fs::create_directories(dir.path() / "imu");
  write_text((dir.path() / "imu" / "000001.txt").string(), "2.0 -1.0 0.0\n");
  write_text((dir.path() / "imu" / "000003.txt").string(), "garbage\n");
  ASSERT_TRUE(tio::PointCloudSequence::looks_like(dir.path().string()));
  const auto seq = tio::PointCloudSequence::open(dir.path().string());
  ASSERT_EQ(seq.size(), 3);
  const auto f0 = seq.read(0);
  EXPECT_EQ(f0.name, "000001");
  EXPECT_EQ(f0.cloud.size(), 12u);
  ASSERT_TRUE(f0.imu.has_value());
  EXPECT_NEAR(f0.imu->roll_rad, 2.0 * M_PI / 180.0, 1e-9);
  const auto f1 = seq.read(1);
  EXPECT_FALSE(f1.imu.has_value());
  EXPECT_NE(f1.imu_error.find("missing"), std::string::npos);
  const auto f2 = seq.read(2);
  EXPECT_FALSE(f2.imu.has_value());
  EXPECT_FALSE(f2.imu_error.empty());
  EXPECT_THROW(seq.read(3), tio::PointCloudError);
  TempDir empty;
  EXPECT_FALSE(tio::PointCloudSequence::looks_like(empty.path().string()));
  EXPECT_THROW(tio::PointCloudSequence::open(empty.path().string()), tio::PointCloudError);
}
