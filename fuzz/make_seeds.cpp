// Writes the seed corpora of the fuzz targets into DIR/<target>/ (default fuzz/corpus): small valid files
// made with the project's own writers, and slightly broken copies of them (cut short, one byte changed).
// Names: cut_* and flip_* are the broken copies, bad_* hand-made invalid inputs, regress-* inputs the
// fuzzers found (added by hand); every other file is valid (tests/readers/test_corpus_replay.cpp checks).
// Run: build-fuzz/fuzz_make_seeds fuzz/corpus
#include <matio.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <random>
#include <sstream>

#include "tidewatch/baseline/water_model.hpp"
#include "tidewatch/core/params.hpp"
#include "tidewatch/io/imu.hpp"
#include "tidewatch/io/point_cloud_io.hpp"
#include "tidewatch/io/stereo_calibration.hpp"
#include "tidewatch/link/frame_transport.hpp"
#include "tidewatch/link/mavlink.hpp"
#include "tidewatch/sim/maritime_truth.hpp"
#include "tidewatch/underwater/config.hpp"

namespace fs = std::filesystem;
using namespace tidewatch;

namespace {

fs::path root;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void put(const std::string& target, const std::string& name, const std::string& bytes) {
  fs::create_directories(root / target);
  std::ofstream(root / target / name, std::ios::binary) << bytes;
}

/// The file, and two broken copies: cut to 2/3 of its length, and one byte in the middle changed.
void put_with_broken(const std::string& target, const std::string& name, const std::string& bytes) {
  put(target, name, bytes);
  put(target, "cut_" + name, bytes.substr(0, bytes.size() * 2 / 3));
  std::string flipped = bytes;
  if (!flipped.empty()) flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x5A);
  put(target, "flip_" + name, flipped);
}

/// Writes with `write(path)` into a temporary file and returns its bytes.
template <class Write>
std::string via_file(const std::string& suffix, Write write) {
  const fs::path tmp = fs::temp_directory_path() / ("tidewatch_seed" + suffix);
  write(tmp.string());
  std::string bytes = slurp(tmp);
  fs::remove(tmp);
  return bytes;
}

PointCloud small_cloud(bool intensity) {
  PointCloud c;
  for (int i = 0; i < 6; ++i) {
    c.points.emplace_back(0.5f * i, -1.0f + i, 4.0f + 0.25f * i);
    if (intensity) c.intensity.push_back(0.1f * i);
  }
  return c;
}

void point_cloud_seeds() {
  for (const bool binary : {false, true}) {
    const std::string kind = binary ? "binary" : "ascii";
    put_with_broken("point_cloud", kind + ".pcd",
                    via_file(".pcd", [&](const std::string& p) { io::write_pcd(p, small_cloud(true), binary); }));
    put_with_broken("point_cloud", kind + ".ply",
                    via_file(".ply", [&](const std::string& p) { io::write_ply(p, small_cloud(false), binary); }));
  }
  put_with_broken("point_cloud", "kitti.bin",
                  via_file(".bin", [&](const std::string& p) { io::write_kitti_bin(p, small_cloud(true)); }));
  put("point_cloud", "organised.pcd",
      "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 2\n"
      "POINTS 4\nDATA ascii\n1 2 3 0\nnan nan nan 0\n4 5 6 1\n7 8 9 2\n");
  put("point_cloud", "faces.ply",
      "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\nelement vertex 2\n"
      "property double x\nproperty double y\nproperty double z\nend_header\n3 0 1 2\n1 2 3\n4 5 6\n");
}

void calibration_seeds() {
  io::StereoCalibration c;
  c.M1 = (cv::Mat_<double>(3, 3) << 940.5, 0, 640.2, 0, 941.0, 478.9, 0, 0, 1);
  c.M2 = (cv::Mat_<double>(3, 3) << 938.1, 0, 636.7, 0, 939.4, 481.2, 0, 0, 1);
  c.D1 = (cv::Mat_<double>(1, 5) << -0.21, 0.05, 0.001, -0.0005, 0.0);
  c.D2 = (cv::Mat_<double>(1, 5) << -0.19, 0.04, -0.0008, 0.0004, 0.0);
  cv::Rodrigues(cv::Mat((cv::Mat_<double>(3, 1) << 0.01, -0.02, 0.005)), c.R);
  c.T = (cv::Mat_<double>(3, 1) << -0.2, 0.002, -0.001);
  c.image_size = cv::Size(1278, 958);
  put_with_broken("calibration", "calibration.yaml",
                  via_file(".yaml", [&](const std::string& p) { io::write_stereo_calibration(p, c); }));
  put_with_broken("calibration", "calibration.xml",
                  via_file(".xml", [&](const std::string& p) { io::write_stereo_calibration(p, c); }));
}

void imu_seeds() {
  io::ImuSample s;
  s.roll_rad = 0.02;
  s.pitch_rad = -0.01;
  s.yaw_rad = 1.2;
  s.has_yaw = true;
  // The first byte of an input picks the layout (see fuzz_imu.cpp): 0 = roll,pitch,yaw in degrees.
  put("imu", "deg.txt", std::string(1, '\0') + via_file(".txt", [&](const std::string& p) { io::write_imu_file(p, s); }));
  put("imu", "rad.txt", std::string(1, '\4') + via_file(".txt", [&](const std::string& p) { io::write_imu_file(p, s, "rad"); }));
  put("imu", "time.txt", std::string(1, '\2') + "# t roll pitch\n12.5, 1.5; -0.5\n");
  put("imu", "bad_nan.txt", std::string(1, '\0') + "1.0 nan 3\n");
}

void mat_seeds() {
  for (const bool compress : {false, true}) {
    const std::string bytes = via_file(".mat", [&](const std::string& p) {
      mat_t* mat = Mat_CreateVer(p.c_str(), nullptr, MAT_FT_MAT5);
      const double obstacles[8] = {10, 100, 20, 200, 30, 5, 40, 6};  // 2 x 4, column-major
      const double edge[6] = {0, 640, 1277, 300, 310, 320};          // 3 x 2
      size_t od[2] = {2, 4}, ed[2] = {3, 2}, sd[2] = {1, 1};
      const char* names[2] = {"obstacles", "sea_edge"};
      matvar_t* s = Mat_VarCreateStruct("annotations", 2, sd, names, 2);
      Mat_VarSetStructFieldByName(s, "obstacles", 0,
                                  Mat_VarCreate("obstacles", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, od, const_cast<double*>(obstacles), 0));
      Mat_VarSetStructFieldByName(s, "sea_edge", 0,
                                  Mat_VarCreate("sea_edge", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, ed, const_cast<double*>(edge), 0));
      Mat_VarWrite(mat, s, compress ? MAT_COMPRESSION_ZLIB : MAT_COMPRESSION_NONE);
      Mat_VarFree(s);
      Mat_Close(mat);
    });
    put_with_broken("modd2_annotation", compress ? "zlib.mat" : "plain.mat", bytes);
  }
}

void truth_seeds() {
  sim::MaritimeFrameTruth t;
  t.index = 3;
  t.time_s = 0.3;
  t.camera_height_m = 1.2;
  t.water_offset_m = 1.2;
  sim::MaritimeObstacleTruth o;
  o.id = 1;
  o.kind = "buoy";
  o.centre_m = {1, -0.2, 12};
  o.size_m = {0.5, 0.8, 0.5};
  o.box_px = {600, 400, 20, 30};
  o.distance_m = 12.1;
  o.nearest_m = 11.8;
  o.visible_fraction = 0.9;
  o.silhouette_px = 480;
  o.visible_box_px = {602, 400, 18, 30};
  t.obstacles.push_back(o);
  t.distractor_boxes.push_back({100, 500, 40, 10});
  t.distractor_kinds.push_back("glint");
  t.sea_edge = {{0, 380}, {640, 382}, {1277, 385}};
  put_with_broken("maritime_truth", "frame.json", sim::truth_to_json(t).dump(1) + "\n");
}

void model_seeds() {
  baseline::WaterModel m;
  m.prototypes = {{40, -5, -12}, {55, -8, -20}, {30, -2, -6}};
  m.ssd_threshold = 90;
  m.lightness_weight = 0.5;
  m.training.images = 4;
  m.training.slic_algorithm = "SLICO";
  put_with_broken("water_model", "model.yaml",
                  via_file(".yaml", [&](const std::string& p) { baseline::save_model(m, p); }));
}

void config_seeds() {
  underwater::UnderwaterConfig c;
  // First byte even: YAML; odd: key=value lines (see fuzz_config.cpp).
  put("config", "dump.yaml", std::string(1, '\0') + describe(c).dump_yaml());
  put("config", "small.yaml", std::string(1, '\0') + "udcp:\n  patch_size_px: 9\n  t_min: 0.15\n");
  put("config", "bad_dup.yaml", std::string(1, '\0') + "udcp:\n  patch_size_px: 9\n  patch_size_px: 11\n");
  put("config", "bad_section.yaml", std::string(1, '\0') + "udcp: 5\n");
  put("config", "sets.txt", std::string(1, '\1') + "udcp.patch_size_px=9\nudcp.t_min=0.15\n");
  put("config", "bad_sets.txt", std::string(1, '\1') + "udcp.patch_size_px=9\nudcp=5\n");
}

void mavlink_seeds() {
  link::FrameEncoder enc(255, 190);
  link::ManualControl mc;
  mc.x = 400;
  mc.z = 500;
  mc.r = -120;
  link::RcChannelsOverride rc;
  rc.chan_raw[4] = 1600;
  std::string stream;
  for (const auto& f : {enc.encode(link::Heartbeat{}), enc.encode(mc), enc.encode(rc)}) stream.append(f.begin(), f.end());
  put_with_broken("mavlink", "stream.bin", stream);
  put("mavlink", "noise_then_frames.bin", std::string("\xfd\x09\x00\x00zz", 6) + stream);
}

void frame_transport_seeds() {
  link::FrameMessage f;
  f.index = 7;
  f.time_s = 0.25;
  f.image = cv::Mat(4, 5, CV_8UC3, cv::Scalar(10, 20, 30));
  const auto header = link::frame_header(f);
  std::string bytes(header.begin(), header.end());
  bytes.append(reinterpret_cast<const char*>(f.image.data), f.image.total() * f.image.elemSize());
  f.image = cv::Mat(3, 2, CV_8UC1, cv::Scalar(99));
  const auto grey = link::frame_header(f);
  bytes.append(grey.begin(), grey.end());
  bytes.append(reinterpret_cast<const char*>(f.image.data), f.image.total());
  put_with_broken("frame_transport", "two_frames.bin", bytes);
}

void jpeg_seeds() {
  cv::Mat img(24, 32, CV_8UC3);
  cv::randu(img, 0, 255);
  for (const bool progressive : {false, true}) {
    std::vector<unsigned char> buf;
    cv::imencode(".jpg", img, buf, {cv::IMWRITE_JPEG_PROGRESSIVE, progressive ? 1 : 0, cv::IMWRITE_JPEG_RST_INTERVAL, 1});
    put_with_broken("jpeg_structure", progressive ? "progressive.jpg" : "baseline.jpg", std::string(buf.begin(), buf.end()));
  }
}

}  // namespace

int main(int argc, char** argv) {
  root = argc > 1 ? argv[1] : "fuzz/corpus";
  point_cloud_seeds();
  calibration_seeds();
  imu_seeds();
  mat_seeds();
  truth_seeds();
  model_seeds();
  config_seeds();
  mavlink_seeds();
  frame_transport_seeds();
  jpeg_seeds();
  std::cout << "seeds written to " << root << "\n";
  return 0;
}
