#pragma once
// A stereo sequence in the MODD2 layout:
//   DIR/frames/%08dL.jpg, %08dR.jpg      raw images (.png also accepted)
//   DIR/framesRectified/%08dL.jpg, ...   already rectified images (preferred when present)
//   DIR/calibration.yaml                 OpenCV FileStorage: M1 D1 M2 D2 R T imageSize, or
//   DIR/left.yaml + DIR/right.yaml       the ROS camera_calibration pair (ros_calibration.hpp)
//   DIR/imu/%08d.txt                     optional per-frame attitude (see imu.hpp)
//   DIR/ground_truth/%08d.json           optional synthetic ground truth (sim/maritime_truth.hpp)
// Frame numbers need not start at 0 or be contiguous: the sequence is the sorted list of numbers for
// which both the L and the R image exist. A directory without frames/ or framesRectified/ but with
// DIR/left.EXT and DIR/right.EXT (png, jpg) is a sequence of that one raw pair, frame number 0.
// The calibration files may also be given (StereoSequenceOptions::calibration_files).
#include <opencv2/core.hpp>

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "tidewatch/io/imu.hpp"
#include "tidewatch/io/stereo_calibration.hpp"

namespace tidewatch::io {

/// Missing directory, no frames, unpaired frame, unreadable image, size mismatch.
class SequenceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct StereoSequenceOptions {
  bool prefer_rectified = true;  ///< use framesRectified/ when it holds frames, else frames/
  bool rectify_raw = true;       ///< read() remaps raw frames with the rectification maps
  bool grayscale = false;        ///< read images as 8-bit grey instead of BGR
  ImuFormat imu;                 ///< how imu/%08d.txt is parsed
  /// Empty: DIR/calibration.yaml, else DIR/left.yaml + DIR/right.yaml. One file: an OpenCV FileStorage
  /// calibration; two: the ROS left and right camera files.
  std::vector<std::string> calibration_files;
  RectificationOptions rectification;
};

struct StereoFrame {
  int index = -1;        ///< the frame number in the file names
  cv::Mat left, right;   ///< CV_8UC3 (BGR) or CV_8UC1
  bool rectified = false;  ///< left/right are rectified (pre-rectified input, or remapped raw input)
  std::optional<ImuSample> imu;  ///< empty when the IMU file is missing or unreadable
  std::string imu_error;         ///< why `imu` is empty ("" otherwise)
  bool imu_unreadable = false;   ///< the IMU file exists but could not be read or parsed (imu_error says why)
};

class StereoSequence {
 public:
  /// Opens and checks the directory (throws SequenceError / CalibrationError with file and field):
  /// directory exists, frames present and paired, the first pair's sizes agree with each other and
  /// with calibration imageSize. Rectification is computed here, once.
  static StereoSequence open(const std::string& dir, const StereoSequenceOptions& options = {});
  /// True when `dir` holds a calibration open() would find without calibration_files.
  static bool has_calibration(const std::string& dir);

  int size() const { return static_cast<int>(indices_.size()); }
  /// Frame number of the i-th frame.
  int index(int i) const;
  const std::vector<int>& indices() const { return indices_; }
  /// Reads the i-th frame (0 <= i < size()); a missing or unreadable IMU file is not an error (see
  /// StereoFrame). Throws SequenceError for an unreadable or incomplete image (a JPEG cut short, see
  /// image_file.hpp) or a left/right size mismatch.
  StereoFrame read(int i) const;

  const std::string& directory() const { return dir_; }
  /// True when the images come from framesRectified/.
  bool source_rectified() const { return source_rectified_; }
  const StereoCalibration& calibration() const { return calibration_; }
  /// The rectification matching what read() returns (Q, P1, P2 for reprojection).
  const Rectification& rectification() const { return rectification_; }
  cv::Size image_size() const { return image_size_; }

  std::string left_path(int i) const;
  std::string right_path(int i) const;
  std::string imu_path(int i) const;
  /// DIR/ground_truth/%08d.json, or "" when that file does not exist.
  std::string ground_truth_path(int i) const;
  bool has_imu_directory() const { return has_imu_dir_; }
  /// The calibration file(s) read, as named in messages.
  const std::string& calibration_source() const { return calibration_source_; }

 private:
  std::string dir_;
  std::string frames_dir_;
  std::string extension_;  ///< ".jpg" or ".png"
  bool single_pair_ = false;  ///< DIR/left.EXT + DIR/right.EXT
  std::string calibration_source_;
  std::vector<int> indices_;
  bool source_rectified_ = false;
  bool has_imu_dir_ = false;
  StereoSequenceOptions options_;
  StereoCalibration calibration_;
  Rectification rectification_;
  cv::Size image_size_;
};

/// "%08d" formatting used by MODD2 file names.
std::string frame_number(int index);

}  // namespace tidewatch::io
