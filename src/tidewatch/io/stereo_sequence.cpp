#include "tidewatch/io/stereo_sequence.hpp"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "tidewatch/io/image_file.hpp"
#include "tidewatch/io/ros_calibration.hpp"

namespace tidewatch::io {
namespace fs = std::filesystem;
namespace {

std::string size_text(const cv::Size& s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

struct FrameScan {
  std::string extension;
  std::vector<int> indices;
};

/// Collects %08dL.ext / %08dR.ext pairs; throws for unpaired images or mixed extensions.
FrameScan scan_frames(const std::string& dir) {
  std::map<std::string, std::pair<std::set<int>, std::set<int>>> by_ext;  // ext -> (L, R)
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext != ".jpg" && ext != ".png" && ext != ".jpeg") continue;
    const std::string stem = entry.path().stem().string();
    if (stem.size() < 2) continue;
    const char side = stem.back();
    const std::string digits = stem.substr(0, stem.size() - 1);
    if ((side != 'L' && side != 'R') || digits.empty() ||
        !std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return std::isdigit(c) != 0; })) {
      continue;
    }
    const int index = std::stoi(digits);
    (side == 'L' ? by_ext[entry.path().extension().string()].first : by_ext[entry.path().extension().string()].second)
        .insert(index);
    (void)name;
  }
  if (ec) throw SequenceError(dir + ": cannot list directory: " + ec.message());
  if (by_ext.empty()) return {};
  if (by_ext.size() > 1) {
    std::string exts;
    for (const auto& e : by_ext) exts += " " + e.first;
    throw SequenceError(dir + ": frames with several extensions (" + exts + " ); expected one");
  }
  const auto& [ext, lr] = *by_ext.begin();
  for (int i : lr.first) {
    if (!lr.second.count(i)) {
      throw SequenceError(dir + "/" + frame_number(i) + "L" + ext + " has no right image " + frame_number(i) + "R" + ext);
    }
  }
  for (int i : lr.second) {
    if (!lr.first.count(i)) {
      throw SequenceError(dir + "/" + frame_number(i) + "R" + ext + " has no left image " + frame_number(i) + "L" + ext);
    }
  }
  return {ext, std::vector<int>(lr.first.begin(), lr.first.end())};
}

/// DIR/left.EXT and DIR/right.EXT with one extension of png, jpg, jpeg (either case); "" when none.
std::string single_pair_extension(const std::string& dir) {
  std::error_code ec;
  for (const char* ext : {".png", ".jpg", ".jpeg", ".PNG", ".JPG", ".JPEG"}) {
    if (fs::is_regular_file(fs::path(dir) / (std::string("left") + ext), ec) &&
        fs::is_regular_file(fs::path(dir) / (std::string("right") + ext), ec)) {
      return ext;
    }
  }
  return "";
}

/// The calibration of `dir` (see StereoSequenceOptions::calibration_files); `source` names what was read.
StereoCalibration read_calibration(const std::string& dir, const std::vector<std::string>& files, std::string& source) {
  std::error_code ec;
  if (files.size() > 2) throw CalibrationError("calibration: expected one file (OpenCV) or two (ROS left, right)");
  if (files.size() == 1) {
    source = files[0];
    return read_stereo_calibration(files[0]);
  }
  if (files.size() == 2) {
    source = files[0] + " + " + files[1];
    return read_ros_stereo_calibration(files[0], files[1]);
  }
  const std::string opencv = (fs::path(dir) / "calibration.yaml").string();
  if (fs::exists(opencv, ec)) {
    source = opencv;
    return read_stereo_calibration(opencv);
  }
  const std::string left = (fs::path(dir) / "left.yaml").string(), right = (fs::path(dir) / "right.yaml").string();
  if (fs::exists(left, ec) && fs::exists(right, ec)) {
    source = left + " + " + right;
    return read_ros_stereo_calibration(left, right);
  }
  throw CalibrationError(opencv + ": calibration file is missing (expected calibration.yaml, OpenCV M1 D1 M2 D2 R T "
                         "imageSize, or left.yaml + right.yaml as ROS camera_calibration writes them)");
}

}  // namespace

bool StereoSequence::has_calibration(const std::string& dir) {
  std::error_code ec;
  return fs::exists(fs::path(dir) / "calibration.yaml", ec) ||
         (fs::exists(fs::path(dir) / "left.yaml", ec) && fs::exists(fs::path(dir) / "right.yaml", ec));
}

std::string frame_number(int index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%08d", index);
  return buf;
}

StereoSequence StereoSequence::open(const std::string& dir, const StereoSequenceOptions& options) {
  options.imu.validate();
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw SequenceError(dir + ": sequence directory does not exist");
  if (!fs::is_directory(dir, ec)) throw SequenceError(dir + ": not a directory (expected a MODD2-layout sequence)");
  StereoSequence s;
  s.dir_ = dir;
  s.options_ = options;
  const std::string rect_dir = (fs::path(dir) / "framesRectified").string();
  const std::string raw_dir = (fs::path(dir) / "frames").string();
  FrameScan scan;
  if (options.prefer_rectified && fs::is_directory(rect_dir, ec)) {
    scan = scan_frames(rect_dir);
    if (!scan.indices.empty()) {
      s.frames_dir_ = rect_dir;
      s.source_rectified_ = true;
    }
  }
  if (s.frames_dir_.empty() && fs::is_directory(raw_dir, ec)) {
    scan = scan_frames(raw_dir);
    if (!scan.indices.empty()) s.frames_dir_ = raw_dir;
  }
  if (s.frames_dir_.empty() && !options.prefer_rectified && fs::is_directory(rect_dir, ec)) {
    scan = scan_frames(rect_dir);
    if (!scan.indices.empty()) {
      s.frames_dir_ = rect_dir;
      s.source_rectified_ = true;
    }
  }
  if (s.frames_dir_.empty()) {
    const std::string ext = single_pair_extension(dir);
    if (!ext.empty()) {
      s.frames_dir_ = dir;
      s.single_pair_ = true;
      scan = {ext, {0}};
    }
  }
  if (s.frames_dir_.empty()) {
    throw SequenceError(dir + ": no frames (expected frames/%08dL.jpg + %08dR.jpg or framesRectified/%08dL.jpg + "
                        "%08dR.jpg, .png also accepted, or one pair left.png + right.png)");
  }
  s.extension_ = scan.extension;
  s.indices_ = scan.indices;
  s.has_imu_dir_ = fs::is_directory(fs::path(dir) / "imu", ec);

  s.calibration_ = read_calibration(dir, options.calibration_files, s.calibration_source_);
  const std::string& calib_path = s.calibration_source_;

  // The first pair fixes the image size; it must agree between the views and with the calibration.
  std::string problem;
  const cv::Mat left = read_image_file(s.left_path(0), cv::IMREAD_UNCHANGED, problem);
  if (left.empty()) throw SequenceError(problem);
  const cv::Mat right = read_image_file(s.right_path(0), cv::IMREAD_UNCHANGED, problem);
  if (right.empty()) throw SequenceError(problem);
  if (left.size() != right.size()) {
    throw SequenceError(s.left_path(0) + " is " + size_text(left.size()) + " but " + s.right_path(0) + " is " +
                        size_text(right.size()) + " (left/right size mismatch)");
  }
  s.image_size_ = left.size();
  if (s.image_size_ != s.calibration_.image_size) {
    const bool ros = calib_path.find(" + ") != std::string::npos;
    throw CalibrationError(calib_path + (ros ? ": fields 'image_width'/'image_height' are [" : ": field 'imageSize' is [") + std::to_string(s.calibration_.image_size.width) +
                           ", " + std::to_string(s.calibration_.image_size.height) + "] but the images are " +
                           size_text(s.image_size_) + " (" + s.left_path(0) + ")");
  }
  s.rectification_ = s.source_rectified_ ? rectification_for_rectified_input(s.calibration_, options.rectification)
                                         : compute_rectification(s.calibration_, options.rectification);
  return s;
}

int StereoSequence::index(int i) const {
  if (i < 0 || i >= size()) {
    throw SequenceError(dir_ + ": frame position " + std::to_string(i) + " out of range [0, " +
                        std::to_string(size()) + ")");
  }
  return indices_[static_cast<std::size_t>(i)];
}

std::string StereoSequence::left_path(int i) const {
  if (single_pair_) return (fs::path(frames_dir_) / ("left" + extension_)).string();
  return (fs::path(frames_dir_) / (frame_number(index(i)) + "L" + extension_)).string();
}
std::string StereoSequence::right_path(int i) const {
  if (single_pair_) return (fs::path(frames_dir_) / ("right" + extension_)).string();
  return (fs::path(frames_dir_) / (frame_number(index(i)) + "R" + extension_)).string();
}
std::string StereoSequence::imu_path(int i) const {
  return (fs::path(dir_) / "imu" / (frame_number(index(i)) + ".txt")).string();
}
std::string StereoSequence::ground_truth_path(int i) const {
  const std::string p = (fs::path(dir_) / "ground_truth" / (frame_number(index(i)) + ".json")).string();
  std::error_code ec;
  return fs::exists(p, ec) ? p : std::string();
}

StereoFrame StereoSequence::read(int i) const {
  StereoFrame f;
  f.index = index(i);
  const int flags = options_.grayscale ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR;
  std::string problem;
  cv::Mat left = read_image_file(left_path(i), flags, problem);
  if (left.empty()) throw SequenceError(problem);
  cv::Mat right = read_image_file(right_path(i), flags, problem);
  if (right.empty()) throw SequenceError(problem);
  if (left.size() != right.size()) {
    throw SequenceError(left_path(i) + " is " + size_text(left.size()) + " but " + right_path(i) + " is " +
                        size_text(right.size()) + " (left/right size mismatch)");
  }
  if (left.size() != image_size_) {
    throw SequenceError(left_path(i) + " is " + size_text(left.size()) + "; the sequence (and calibration.yaml "
                        "imageSize) is " + size_text(image_size_));
  }
  if (source_rectified_ || !options_.rectify_raw) {
    f.left = left;
    f.right = right;
    f.rectified = source_rectified_;
  } else {
    rectify_pair(rectification_, left, right, f.left, f.right);
    f.rectified = true;
  }
  const std::string imu = imu_path(i);
  std::error_code ec;
  if (!fs::exists(imu, ec)) {
    f.imu_error = imu + ": IMU file missing";
  } else {
    try {
      f.imu = read_imu_file(imu, options_.imu);
    } catch (const ImuError& e) {
      f.imu_error = e.what();
      f.imu_unreadable = true;
    }
  }
  return f;
}

}  // namespace tidewatch::io
