#include "tidewatch/io/stereo_calibration.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "tidewatch/io/file_storage_guard.hpp"

namespace tidewatch::io {
namespace {

/// The largest field is P1/P2 (3 x 4); a 1 x 14 distortion row has 14 values.
constexpr std::size_t kMaxCalibrationValues = 16;

std::string shape_text(const cv::Mat& m) {
  std::ostringstream s;
  s << m.rows << "x" << m.cols;
  if (m.channels() > 1) s << "x" << m.channels();
  return s.str();
}

cv::Mat read_matrix(const cv::FileStorage& fs, const std::string& name, const std::string& path) {
  const cv::FileNode node = fs[name];
  if (node.empty() || node.isNone()) {
    throw CalibrationError(path + ": field '" + name + "' is missing (expected an OpenCV matrix)");
  }
  cv::Mat m;
  try {
    m = read_file_storage_matrix(node, kMaxCalibrationValues);
  } catch (const std::invalid_argument& e) {
    throw CalibrationError(path + ": field '" + name + "': " + e.what());
  } catch (const cv::Exception& e) {
    throw CalibrationError(path + ": field '" + name + "' is not an OpenCV matrix: " + e.msg);
  }
  if (m.empty()) {
    throw CalibrationError(path + ": field '" + name + "' is empty or not an OpenCV matrix (!!opencv-matrix)");
  }
  if (m.channels() != 1) {
    throw CalibrationError(path + ": field '" + name + "' has " + std::to_string(m.channels()) +
                           " channels; expected a single-channel matrix");
  }
  cv::Mat out;
  m.convertTo(out, CV_64F);
  return out;
}

cv::Size read_image_size(const cv::FileStorage& fs, const std::string& path) {
  const cv::FileNode node = fs["imageSize"];
  if (node.empty() || node.isNone()) {
    throw CalibrationError(path + ": field 'imageSize' is missing (expected [width, height])");
  }
  std::vector<double> values;
  if (node.isSeq()) {
    for (const auto& item : node) {
      if (!item.isReal() && !item.isInt()) {
        throw CalibrationError(path + ": field 'imageSize' must hold numbers [width, height]");
      }
      values.push_back(static_cast<double>(item));
    }
  } else if (node.isMap()) {
    cv::Mat m;
    try {
      m = read_file_storage_matrix(node, 2);
    } catch (const std::exception&) {
    }
    if (m.empty()) throw CalibrationError(path + ": field 'imageSize' must be [width, height] or a 1x2 matrix");
    m.convertTo(m, CV_64F);
    for (int i = 0; i < static_cast<int>(m.total()); ++i) values.push_back(m.at<double>(i));
  } else {
    throw CalibrationError(path + ": field 'imageSize' must be [width, height] or a 1x2 matrix");
  }
  if (values.size() != 2) {
    throw CalibrationError(path + ": field 'imageSize' has " + std::to_string(values.size()) +
                           " numbers; expected 2 ([width, height])");
  }
  for (double v : values) {
    if (!(v >= 1.0 && v <= 100000.0) || v != std::floor(v)) {
      throw CalibrationError(path + ": field 'imageSize' holds " + std::to_string(v) +
                             "; expected positive whole numbers [width, height]");
    }
  }
  return {static_cast<int>(values[0]), static_cast<int>(values[1])};
}

bool is_distortion_shape(const cv::Mat& d) {
  const int n = static_cast<int>(d.total());
  const bool vector_shape = d.rows == 1 || d.cols == 1;
  return vector_shape && (n == 4 || n == 5 || n == 8 || n == 12 || n == 14);
}

void check_finite(const cv::Mat& m, const std::string& name, const std::string& source) {
  if (!cv::checkRange(m)) throw CalibrationError(source + ": field '" + name + "' holds NaN or infinite values");
}

cv::Mat row_vector(const cv::Mat& d) { return d.reshape(1, 1).clone(); }

}  // namespace

double StereoCalibration::baseline_m() const { return cv::norm(T); }

bool StereoCalibration::is_ideal(double tol) const {
  if (M1.empty() || M2.empty() || R.empty() || T.empty()) return false;
  const double scale = std::max(1.0, cv::norm(M1, cv::NORM_INF));
  const bool zero_d = (D1.empty() || cv::norm(D1, cv::NORM_INF) <= tol) && (D2.empty() || cv::norm(D2, cv::NORM_INF) <= tol);
  const bool same_m = cv::norm(M1, M2, cv::NORM_INF) <= tol * scale;
  const bool identity_r = cv::norm(R, cv::Mat::eye(3, 3, CV_64F), cv::NORM_INF) <= tol;
  const double b = std::max(1e-12, std::abs(T.at<double>(0)));
  const bool x_only = std::abs(T.at<double>(1)) <= tol * b && std::abs(T.at<double>(2)) <= tol * b;
  return zero_d && same_m && identity_r && x_only;
}

void validate_stereo_calibration(const StereoCalibration& c, const std::string& source) {
  const auto need = [&](const cv::Mat& m, int rows, int cols, const std::string& name) {
    if (m.rows != rows || m.cols != cols) {
      throw CalibrationError(source + ": field '" + name + "' is " + shape_text(m) + "; expected " +
                             std::to_string(rows) + "x" + std::to_string(cols));
    }
    check_finite(m, name, source);
  };
  need(c.M1, 3, 3, "M1");
  need(c.M2, 3, 3, "M2");
  need(c.R, 3, 3, "R");
  if (!((c.T.rows == 3 && c.T.cols == 1) || (c.T.rows == 1 && c.T.cols == 3))) {
    throw CalibrationError(source + ": field 'T' is " + shape_text(c.T) + "; expected 3x1");
  }
  check_finite(c.T, "T", source);
  for (const auto& [d, name] : {std::pair<const cv::Mat&, const char*>{c.D1, "D1"}, {c.D2, "D2"}}) {
    if (!is_distortion_shape(d)) {
      throw CalibrationError(source + ": field '" + std::string(name) + "' is " + shape_text(d) +
                             "; expected 1x4, 1x5, 1x8, 1x12 or 1x14 distortion coefficients");
    }
    check_finite(d, name, source);
  }
  for (const auto& [m, name] : {std::pair<const cv::Mat&, const char*>{c.M1, "M1"}, {c.M2, "M2"}}) {
    if (!(m.at<double>(0, 0) > 0 && m.at<double>(1, 1) > 0) || std::abs(m.at<double>(2, 2) - 1.0) > 1e-6) {
      throw CalibrationError(source + ": field '" + std::string(name) +
                             "' is not a camera matrix (expected fx > 0, fy > 0, last element 1)");
    }
  }
  if (cv::norm(c.T) <= 0.0) throw CalibrationError(source + ": field 'T' is zero (no baseline)");
  const cv::Mat rtr = c.R.t() * c.R;
  if (cv::norm(rtr, cv::Mat::eye(3, 3, CV_64F), cv::NORM_INF) > 1e-3 || cv::determinant(c.R) < 0) {
    throw CalibrationError(source + ": field 'R' is not a rotation matrix");
  }
  if (!c.R1.empty() || !c.R2.empty() || !c.P1.empty() || !c.P2.empty()) {
    need(c.R1, 3, 3, "R1");
    need(c.R2, 3, 3, "R2");
    need(c.P1, 3, 4, "P1");
    need(c.P2, 3, 4, "P2");
    if (!(c.P1.at<double>(0, 0) > 0) || std::abs(c.P2.at<double>(0, 0) - c.P1.at<double>(0, 0)) > 1e-9 * c.P1.at<double>(0, 0) ||
        c.P2.at<double>(0, 3) == 0.0) {
      throw CalibrationError(source + ": fields 'P1'/'P2' are not a rectified pair (expected equal focal lengths > 0 "
                             "and P2(0,3) = -f B != 0)");
    }
  }
  if (c.image_size.width <= 0 || c.image_size.height <= 0) {
    throw CalibrationError(source + ": field 'imageSize' must be positive, got [" +
                           std::to_string(c.image_size.width) + ", " + std::to_string(c.image_size.height) + "]");
  }
}

namespace {
StereoCalibration calibration_from_storage(const cv::FileStorage& fs, const std::string& path) {
  StereoCalibration c;
  c.M1 = read_matrix(fs, "M1", path);
  c.D1 = row_vector(read_matrix(fs, "D1", path));
  c.M2 = read_matrix(fs, "M2", path);
  c.D2 = row_vector(read_matrix(fs, "D2", path));
  c.R = read_matrix(fs, "R", path);
  c.T = read_matrix(fs, "T", path);
  c.image_size = read_image_size(fs, path);
  const char* optional[] = {"R1", "R2", "P1", "P2"};
  int present = 0;
  for (const char* name : optional) present += fs[name].empty() || fs[name].isNone() ? 0 : 1;
  if (present != 0 && present != 4) {
    std::string missing;
    for (const char* name : optional) {
      if (fs[name].empty() || fs[name].isNone()) missing += std::string(missing.empty() ? "" : ", ") + "'" + name + "'";
    }
    throw CalibrationError(path + ": rectification fields R1 R2 P1 P2 must come together; field " + missing +
                           " is missing");
  }
  if (present == 4) {
    c.R1 = read_matrix(fs, "R1", path);
    c.R2 = read_matrix(fs, "R2", path);
    c.P1 = read_matrix(fs, "P1", path);
    c.P2 = read_matrix(fs, "P2", path);
  }
  validate_stereo_calibration(c, path);
  c.T = c.T.reshape(1, 3).clone();
  return c;
}
}  // namespace

StereoCalibration read_stereo_calibration(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw CalibrationError(path + ": cannot open calibration file (missing or not a file)");
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  if (in) text << in.rdbuf();
  if (!in || in.bad()) throw CalibrationError(path + ": cannot open calibration file (unreadable)");
  return parse_stereo_calibration(text.str(), path);
}

StereoCalibration parse_stereo_calibration(const std::string& text, const std::string& source) {
  cv::FileStorage fs;
  std::string checked;
  try {
    checked = checked_file_storage_text(text);
  } catch (const std::invalid_argument& e) {
    throw CalibrationError(source + ": not a readable OpenCV FileStorage file: " + e.what());
  }
  try {
    if (checked.empty() || !fs.open(checked, cv::FileStorage::READ | cv::FileStorage::MEMORY)) {
      throw CalibrationError(source + ": empty or not an OpenCV FileStorage YAML/XML text");
    }
  } catch (const cv::Exception& e) {
    throw CalibrationError(source + ": not a readable OpenCV FileStorage YAML/XML file: " + e.msg);
  } catch (const std::length_error& e) {  // OpenCV's parser on some malformed input
    throw CalibrationError(source + ": not a readable OpenCV FileStorage YAML/XML file: " + e.what());
  }
  try {
    return calibration_from_storage(fs, source);
  } catch (const cv::Exception& e) {  // e.g. a top level that is not a mapping
    throw CalibrationError(source + ": not an OpenCV FileStorage mapping of fields: " + e.msg);
  }
}


void write_stereo_calibration(const std::string& path, const StereoCalibration& c) {
  validate_stereo_calibration(c, path + " (to be written)");
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::WRITE);
  } catch (const cv::Exception& e) {
    throw CalibrationError(path + ": cannot write calibration file: " + e.msg);
  }
  if (!fs.isOpened()) throw CalibrationError(path + ": cannot write calibration file");
  fs << "M1" << c.M1 << "D1" << c.D1 << "M2" << c.M2 << "D2" << c.D2 << "R" << c.R << "T" << c.T.reshape(1, 3);
  fs << "imageSize" << "[" << c.image_size.width << c.image_size.height << "]";
  if (c.has_rectification()) fs << "R1" << c.R1 << "R2" << c.R2 << "P1" << c.P1 << "P2" << c.P2;
  fs.release();
}

cv::Mat disparity_to_depth_matrix(const cv::Mat& P1, const cv::Mat& P2) {
  const double f = P1.at<double>(0, 0);
  const double cx = P1.at<double>(0, 2), cy = P1.at<double>(1, 2);
  const double cx2 = P2.at<double>(0, 2);
  const double tx = P2.at<double>(0, 3) / P2.at<double>(0, 0);  // = -B
  cv::Mat Q = cv::Mat::zeros(4, 4, CV_64F);
  Q.at<double>(0, 0) = 1.0;
  Q.at<double>(0, 3) = -cx;
  Q.at<double>(1, 1) = 1.0;
  Q.at<double>(1, 3) = -cy;
  Q.at<double>(2, 3) = f;
  Q.at<double>(3, 2) = -1.0 / tx;
  Q.at<double>(3, 3) = (cx - cx2) / tx;
  return Q;
}

namespace {
Rectification stereo_rectify(const StereoCalibration& c, const RectificationOptions& options) {
  validate_stereo_calibration(c, "calibration");
  Rectification r;
  r.image_size = c.image_size;
  if (c.has_rectification()) {
    r.R1 = c.R1.clone();
    r.R2 = c.R2.clone();
    r.P1 = c.P1.clone();
    r.P2 = c.P2.clone();
    r.Q = disparity_to_depth_matrix(r.P1, r.P2);
    r.roi1 = r.roi2 = cv::Rect(0, 0, c.image_size.width, c.image_size.height);
    return r;
  }
  cv::stereoRectify(c.M1, c.D1, c.M2, c.D2, c.image_size, c.R, c.T, r.R1, r.R2, r.P1, r.P2, r.Q,
                    cv::CALIB_ZERO_DISPARITY, options.alpha, c.image_size, &r.roi1, &r.roi2);
  return r;
}
}  // namespace

Rectification compute_rectification(const StereoCalibration& c, const RectificationOptions& options) {
  Rectification r = stereo_rectify(c, options);
  cv::initUndistortRectifyMap(c.M1, c.D1, r.R1, r.P1, c.image_size, CV_32FC1, r.map1x, r.map1y);
  cv::initUndistortRectifyMap(c.M2, c.D2, r.R2, r.P2, c.image_size, CV_32FC1, r.map2x, r.map2y);
  r.remap_needed = true;
  return r;
}

Rectification rectification_for_rectified_input(const StereoCalibration& c, const RectificationOptions& options) {
  if (c.has_rectification() || !c.is_ideal(1e-9)) {
    Rectification r = stereo_rectify(c, options);
    r.remap_needed = false;
    return r;
  }
  validate_stereo_calibration(c, "calibration");
  Rectification r;
  r.image_size = c.image_size;
  r.R1 = cv::Mat::eye(3, 3, CV_64F);
  r.R2 = cv::Mat::eye(3, 3, CV_64F);
  r.P1 = cv::Mat::zeros(3, 4, CV_64F);
  c.M1.copyTo(r.P1(cv::Rect(0, 0, 3, 3)));
  r.P2 = r.P1.clone();
  r.P2.at<double>(0, 3) = c.M1.at<double>(0, 0) * c.T.at<double>(0);
  r.Q = disparity_to_depth_matrix(r.P1, r.P2);
  r.roi1 = r.roi2 = cv::Rect(0, 0, c.image_size.width, c.image_size.height);
  r.remap_needed = false;
  return r;
}

void rectify_pair(const Rectification& r, const cv::Mat& left, const cv::Mat& right, cv::Mat& left_out,
                  cv::Mat& right_out) {
  if (left.size() != r.image_size || right.size() != r.image_size) {
    throw CalibrationError("rectify_pair: images are " + std::to_string(left.cols) + "x" + std::to_string(left.rows) +
                           " and " + std::to_string(right.cols) + "x" + std::to_string(right.rows) +
                           "; the rectification is for " + std::to_string(r.image_size.width) + "x" +
                           std::to_string(r.image_size.height));
  }
  if (!r.remap_needed) {
    left_out = left;
    right_out = right;
    return;
  }
  cv::remap(left, left_out, r.map1x, r.map1y, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  cv::remap(right, right_out, r.map2x, r.map2y, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
}

}  // namespace tidewatch::io
