#pragma once
// Stereo calibration as the ROS `camera_calibration` tool writes it: one YAML file per camera
// (sensor_msgs/CameraInfo fields: image_width, image_height, camera_name, camera_matrix, distortion_model,
// distortion_coefficients, rectification_matrix, projection_matrix; each matrix as {rows, cols, data}).
//
// A pair of such files is a complete rectified stereo calibration: K and D of each camera, the rotations
// R1 (left) and R2 (right) into the common rectified frame and the rectified projections P1, P2 with
// P2(0,3) = -f B (Tx, in pixel x metres). The pose of the right camera follows from them:
// R = R2^T R1 and T = R2^T (P2(0,3) / f, 0, 0), so that X_right = R X_left + T as in StereoCalibration.
#include <string>

#include "tidewatch/io/stereo_calibration.hpp"

namespace tidewatch::io {

/// One camera's file.
struct RosCameraInfo {
  std::string camera_name;
  cv::Size image_size;
  std::string distortion_model;  ///< "plumb_bob" or "rational_polynomial" (OpenCV's model; fisheye is refused)
  cv::Mat K, D, R, P;            ///< CV_64F: 3x3, 1xN (N = 4, 5, 8, 12 or 14), 3x3, 3x4
};

/// Parses one camera's YAML text; `source` names it in messages. Throws CalibrationError naming the
/// source, the field and what was expected (missing field, a matrix whose data does not hold rows x cols
/// finite numbers, an unsupported distortion model, a camera matrix without positive focal lengths, a
/// rectification matrix that is not a rotation).
RosCameraInfo parse_ros_camera_info(const std::string& yaml_text, const std::string& source);
/// Reads and parses a file (CalibrationError when it cannot be read).
RosCameraInfo read_ros_camera_info(const std::string& path);

/// The stereo calibration of a left and a right camera's files, with R1 R2 P1 P2 set (so that
/// compute_rectification uses them as they are). Throws CalibrationError when the two do not form a
/// rectified pair: different image sizes or focal lengths in P, a left Tx other than 0, a right Tx that
/// is not negative (the right camera must lie to the right: Tx = -f B).
StereoCalibration stereo_from_ros(const RosCameraInfo& left, const RosCameraInfo& right);
StereoCalibration read_ros_stereo_calibration(const std::string& left_path, const std::string& right_path);

}  // namespace tidewatch::io
