#pragma once
// Stereo calibration in the OpenCV FileStorage form used by MODD2 and cv::stereoCalibrate tooling
// (`M1 D1 M2 D2 R T imageSize`), and the rectification computed from it once per sequence.
//
// Conventions (OpenCV's): M1/M2 are 3x3 camera matrices, D1/D2 distortion rows (1x4, 1x5, 1x8, 1x12
// or 1x14, or the transposes), R/T the pose of the right camera relative to the left one:
// X_right = R * X_left + T (so a right camera 0.2 m to the right of the left one has T = [-0.2, 0, 0]).
// T is in the calibration's length unit; tidewatch assumes metres.
#include <opencv2/core.hpp>

#include <stdexcept>
#include <string>

namespace tidewatch::io {

/// Thrown for unreadable, incomplete or inconsistent calibration files; the message names the file
/// and the field.
class CalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct StereoCalibration {
  cv::Mat M1, D1, M2, D2, R, T;  ///< CV_64F: 3x3, 1xN, 3x3, 1xN, 3x3, 3x1
  cv::Size image_size;           ///< width x height of the raw images the calibration was made for
  /// Optional rectification stored with the calibration (as OpenCV's stereo_calib sample writes it):
  /// 3x3, 3x3, 3x4, 3x4, all four or none. When present it defines the rectification (no recomputation),
  /// so rectified images made with it and ground truth in its frame stay consistent.
  cv::Mat R1, R2, P1, P2;

  bool has_rectification() const { return !P1.empty(); }

  /// Baseline |T| in the unit of T (metres).
  double baseline_m() const;
  /// True when the pair is already ideal: zero distortion, R = I, T along x, M1 == M2 (within tol).
  bool is_ideal(double tol = 1e-9) const;
};

/// Reads an OpenCV FileStorage file (YAML or XML). imageSize may be a [w, h] sequence (cv::Size form)
/// or a 1x2 / 2x1 matrix; R1 R2 P1 P2 are optional (all or none). Throws CalibrationError naming the
/// file and the missing / ill-shaped field.
StereoCalibration read_stereo_calibration(const std::string& path);
/// The same from the text of such a file (YAML, XML or JSON, detected from its first bytes); `source`
/// names it in messages. Every matrix is checked against its data before it is allocated (at most 16
/// values per field).
StereoCalibration parse_stereo_calibration(const std::string& text, const std::string& source);
/// Writes the same fields (imageSize as [w, h]); throws CalibrationError if the file cannot be written.
void write_stereo_calibration(const std::string& path, const StereoCalibration& calibration);
/// Checks shapes and finiteness; `source` names the file in messages.
void validate_stereo_calibration(const StereoCalibration& calibration, const std::string& source);

/// Rectification of a stereo pair: maps for cv::remap plus the rectified projections.
struct Rectification {
  cv::Mat map1x, map1y, map2x, map2y;  ///< CV_32F remap tables; empty when `remap_needed` is false
  cv::Mat R1, R2, P1, P2, Q;           ///< as cv::stereoRectify: 3x3, 3x3, 3x4, 3x4, 4x4 (CV_64F)
  cv::Rect roi1, roi2;                 ///< valid pixel rectangles in the rectified images
  cv::Size image_size;                 ///< size of the rectified images
  bool remap_needed = true;            ///< false for already-rectified input (identity maps)

  double focal_px() const { return P1.at<double>(0, 0); }
  /// Baseline in metres from P2 (P2(0,3) = -f * B).
  double baseline_m() const { return -P2.at<double>(0, 3) / P2.at<double>(0, 0); }
};

struct RectificationOptions {
  /// cv::stereoRectify free scaling alpha: -1 = OpenCV default, 0 = only valid pixels, 1 = all pixels.
  double alpha = 0.0;
};

/// Raw input: cv::stereoRectify (CALIB_ZERO_DISPARITY) + cv::initUndistortRectifyMap, computed once.
/// A calibration with R1 R2 P1 P2 uses those instead of cv::stereoRectify.
Rectification compute_rectification(const StereoCalibration& calibration, const RectificationOptions& options = {});

/// Input that is already rectified (MODD2 `framesRectified/`, the synthetic stream): no remap. For an
/// ideal calibration (StereoCalibration::is_ideal) P1, P2 and Q are built directly from M1 and T;
/// with stored R1 R2 P1 P2 those are used; otherwise they come from cv::stereoRectify (the projection
/// the rectified images were made with).
Rectification rectification_for_rectified_input(const StereoCalibration& calibration,
                                                 const RectificationOptions& options = {});

/// Q from the rectified projections (OpenCV's form: [x y d 1] -> [X Y Z W]).
cv::Mat disparity_to_depth_matrix(const cv::Mat& P1, const cv::Mat& P2);

/// Applies the maps (or copies when no remap is needed). Inputs must have the rectification's size.
void rectify_pair(const Rectification& rectification, const cv::Mat& left, const cv::Mat& right,
                  cv::Mat& left_rectified, cv::Mat& right_rectified);

}  // namespace tidewatch::io
