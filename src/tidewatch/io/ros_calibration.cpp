#include "tidewatch/io/ros_calibration.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace tidewatch::io {
namespace {

[[noreturn]] void fail(const std::string& source, const std::string& field, const std::string& what) {
  throw CalibrationError(source + ": field '" + field + "' " + what);
}

/// root[key], which must exist; `field` is its name in messages (key, or parent.key).
YAML::Node required(const YAML::Node& root, const std::string& key, const std::string& source,
                    const std::string& field = "") {
  const YAML::Node node = root[key];
  if (!node) fail(source, field.empty() ? key : field, "is missing");
  return node;
}

int read_int(const YAML::Node& node, const std::string& field, int lo, int hi, const std::string& source) {
  if (!node.IsScalar()) fail(source, field, "is not a number");
  long long v = 0;
  try {
    v = node.as<long long>();
  } catch (const YAML::Exception&) {
    fail(source, field, "is '" + node.Scalar() + "'; expected a whole number");
  }
  if (v < lo || v > hi) {
    fail(source, field, "is " + std::to_string(v) + "; expected a whole number in [" + std::to_string(lo) + ", " +
                            std::to_string(hi) + "]");
  }
  return static_cast<int>(v);
}

/// A {rows, cols, data} matrix with rows x cols as expected (cols_choices: any of them when more than one).
cv::Mat read_matrix(const YAML::Node& root, const std::string& field, int rows, const std::vector<int>& cols_choices,
                    const std::string& source) {
  const YAML::Node node = required(root, field, source);
  if (!node.IsMap()) fail(source, field, "is not a mapping {rows, cols, data}");
  const int r = read_int(required(node, "rows", source, field + ".rows"), field + ".rows", 1, 16, source);
  const int c = read_int(required(node, "cols", source, field + ".cols"), field + ".cols", 1, 16, source);
  bool cols_ok = false;
  for (int choice : cols_choices) cols_ok = cols_ok || c == choice;
  if (r != rows || !cols_ok) {
    std::string expected = std::to_string(rows) + "x" + std::to_string(cols_choices.front());
    for (std::size_t i = 1; i < cols_choices.size(); ++i) expected += " or " + std::to_string(rows) + "x" + std::to_string(cols_choices[i]);
    fail(source, field, "is " + std::to_string(r) + "x" + std::to_string(c) + "; expected " + expected);
  }
  const YAML::Node data = required(node, "data", source, field + ".data");
  if (!data.IsSequence()) fail(source, field + ".data", "is not a list of numbers");
  if (data.size() != static_cast<std::size_t>(r * c)) {
    fail(source, field + ".data", "holds " + std::to_string(data.size()) + " numbers; expected rows x cols = " +
                                      std::to_string(r * c));
  }
  cv::Mat m(r, c, CV_64F);
  for (int i = 0; i < r * c; ++i) {
    double v = 0.0;
    try {
      v = data[static_cast<std::size_t>(i)].as<double>();
    } catch (const YAML::Exception&) {
      fail(source, field + ".data", "element " + std::to_string(i) + " is not a number");
    }
    if (!std::isfinite(v)) fail(source, field + ".data", "element " + std::to_string(i) + " is not finite");
    m.at<double>(i) = v;
  }
  return m;
}

bool near(double a, double b, double tol) { return std::abs(a - b) <= tol; }

void check_camera_matrix(const cv::Mat& k, const std::string& source) {
  const bool shape = near(k.at<double>(1, 0), 0, 1e-9) && near(k.at<double>(2, 0), 0, 1e-9) &&
                     near(k.at<double>(2, 1), 0, 1e-9) && near(k.at<double>(2, 2), 1, 1e-9);
  if (!(k.at<double>(0, 0) > 0 && k.at<double>(1, 1) > 0) || !shape) {
    fail(source, "camera_matrix", "is not a camera matrix (expected [fx s cx; 0 fy cy; 0 0 1] with fx, fy > 0)");
  }
}

void check_rotation(const cv::Mat& r, const std::string& source) {
  const cv::Mat rtr = r.t() * r;
  if (cv::norm(rtr, cv::Mat::eye(3, 3, CV_64F), cv::NORM_INF) > 1e-3 || cv::determinant(r) < 0) {
    fail(source, "rectification_matrix", "is not a rotation (expected R^T R = I within 1e-3, det R = 1)");
  }
}

void check_projection(const cv::Mat& p, const std::string& source) {
  const bool last_row = near(p.at<double>(2, 0), 0, 1e-9) && near(p.at<double>(2, 1), 0, 1e-9) &&
                        near(p.at<double>(2, 2), 1, 1e-9) && near(p.at<double>(2, 3), 0, 1e-9);
  if (!(p.at<double>(0, 0) > 0 && p.at<double>(1, 1) > 0) || !last_row) {
    fail(source, "projection_matrix",
         "is not a rectified projection (expected [f 0 cx Tx; 0 f cy Ty; 0 0 1 0] with f > 0)");
  }
}

}  // namespace

RosCameraInfo parse_ros_camera_info(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw CalibrationError(source + ": not a YAML file: " + e.msg);
  }
  if (!root.IsMap()) throw CalibrationError(source + ": expected a YAML mapping of camera_calibration fields");
  RosCameraInfo info;
  try {
    const YAML::Node name = root["camera_name"];
    if (name && name.IsScalar()) info.camera_name = name.Scalar();
    info.image_size.width = read_int(required(root, "image_width", source), "image_width", 1, 100000, source);
    info.image_size.height = read_int(required(root, "image_height", source), "image_height", 1, 100000, source);
    const YAML::Node model = required(root, "distortion_model", source);
    info.distortion_model = model.IsScalar() ? model.Scalar() : std::string();
    if (info.distortion_model != "plumb_bob" && info.distortion_model != "rational_polynomial") {
      fail(source, "distortion_model",
           "is '" + info.distortion_model + "'; expected plumb_bob or rational_polynomial (fisheye/equidistant "
           "calibrations are not supported)");
    }
    info.K = read_matrix(root, "camera_matrix", 3, {3}, source);
    info.D = read_matrix(root, "distortion_coefficients", 1, {4, 5, 8, 12, 14}, source);
    info.R = read_matrix(root, "rectification_matrix", 3, {3}, source);
    info.P = read_matrix(root, "projection_matrix", 3, {4}, source);
  } catch (const YAML::Exception& e) {
    throw CalibrationError(source + ": " + e.msg);
  }
  check_camera_matrix(info.K, source);
  check_rotation(info.R, source);
  check_projection(info.P, source);
  return info;
}

RosCameraInfo read_ros_camera_info(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CalibrationError(path + ": cannot open calibration file (missing or unreadable)");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_ros_camera_info(text.str(), path);
}

StereoCalibration stereo_from_ros(const RosCameraInfo& left, const RosCameraInfo& right) {
  const std::string pair = "ROS calibration (" + (left.camera_name.empty() ? "left" : left.camera_name) + ", " +
                           (right.camera_name.empty() ? "right" : right.camera_name) + ")";
  if (left.image_size != right.image_size) {
    throw CalibrationError(pair + ": the left camera is " + std::to_string(left.image_size.width) + "x" +
                           std::to_string(left.image_size.height) + " but the right one " +
                           std::to_string(right.image_size.width) + "x" + std::to_string(right.image_size.height));
  }
  const double f = left.P.at<double>(0, 0);
  if (!near(right.P.at<double>(0, 0), f, 1e-6 * f) || !near(right.P.at<double>(1, 1), left.P.at<double>(1, 1), 1e-6 * f)) {
    throw CalibrationError(pair + ": the projection matrices have different focal lengths (" + std::to_string(f) +
                           " and " + std::to_string(right.P.at<double>(0, 0)) + " px); expected one rectified pair");
  }
  if (!near(left.P.at<double>(0, 3), 0, 1e-9 * f) || !near(left.P.at<double>(1, 3), 0, 1e-9 * f)) {
    throw CalibrationError(pair + ": the left projection_matrix has Tx = " + std::to_string(left.P.at<double>(0, 3)) +
                           "; expected 0 (is this the left camera's file?)");
  }
  const double tx_px_m = right.P.at<double>(0, 3);
  if (!(tx_px_m < 0.0) || !near(right.P.at<double>(1, 3), 0, 1e-9 * f)) {
    throw CalibrationError(pair + ": the right projection_matrix has Tx = " + std::to_string(tx_px_m) + ", Ty = " +
                           std::to_string(right.P.at<double>(1, 3)) +
                           "; expected Tx = -f B < 0 and Ty = 0 (a horizontal pair, right camera on the right; "
                           "were the files swapped?)");
  }
  StereoCalibration c;
  c.image_size = left.image_size;
  c.M1 = left.K.clone();
  c.D1 = left.D.clone();
  c.M2 = right.K.clone();
  c.D2 = right.D.clone();
  c.R1 = left.R.clone();
  c.R2 = right.R.clone();
  c.P1 = left.P.clone();
  c.P2 = right.P.clone();
  // Both rectified frames share one orientation and differ by (Tx / f, 0, 0).
  c.R = c.R2.t() * c.R1;
  const cv::Mat t_rect = (cv::Mat_<double>(3, 1) << tx_px_m / f, 0.0, 0.0);
  c.T = c.R2.t() * t_rect;
  validate_stereo_calibration(c, pair);
  return c;
}

StereoCalibration read_ros_stereo_calibration(const std::string& left_path, const std::string& right_path) {
  return stereo_from_ros(read_ros_camera_info(left_path), read_ros_camera_info(right_path));
}

}  // namespace tidewatch::io
