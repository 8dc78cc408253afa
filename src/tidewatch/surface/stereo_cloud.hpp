#pragma once
// Stereo -> point cloud (Algorithm 1 step 2, "Stereo(ImagePair)", OpenCV block matching).
//
// Rectification maps (if the inputs are raw) are computed once by the caller from the calibration and
// handed over in StereoGeometry; the matcher object is created once. Per frame: optional remap, StereoBM
// (the paper's choice) or SGBM, then reprojection of every valid disparity with Q,
//   [X Y Z W]^T = Q [u v d 1]^T,  point = (X, Y, Z) / W,
// done here directly (one pass, no full-size float image as cv::reprojectImageTo3D writes), keeping points
// with min_range_m <= |point| <= max_range_m.
#include <Eigen/Core>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <string>

#include "tidewatch/core/point_cloud.hpp"

namespace tidewatch::surface {

struct StereoOptions {
  std::string matcher = "bm";      ///< "bm" (paper: OpenCV block matching), "sgbm" or "sgbm_3way"
  int num_disparities = 128;       ///< disparity search range, multiple of 16, [16, 512]
  int min_disparity = 0;           ///< smallest disparity searched, px, [-256, 256]
  int block_size_px = 15;          ///< matching window, odd, [5, 51] (BM), [1, 51] (SGBM)
  int uniqueness_ratio = 10;       ///< percent margin of the best match over the second, [0, 100]
  int texture_threshold = 10;      ///< BM: minimum texture in the window, [0, 1000]
  int pre_filter_cap = 31;         ///< [1, 63]
  int speckle_window_size_px = 100;  ///< speckle filter region, px; 0 = off, [0, 10000]
  /// Max disparity difference between neighbours of one speckle region, px (rounded to 1/16 px, the
  /// matchers' fixed point), [0, 64]. The speckle filter runs after the matcher (cv::filterSpeckles) for
  /// both BM and SGBM: StereoBM would take its own speckleRange in 1/16 px and SGBM in whole px. The
  /// default, 1/8 px, is what this option's former integer 2 meant to StereoBM; 1 and 2 px keep more
  /// false matches on plain surfaces and do worse on the synthetic stream (docs/surface.md).
  double speckle_range_px = 0.125;
  int point_stride_px = 1;         ///< keep every n-th pixel in x and y (subsampling), [1, 16]
  double min_range_m = 1.0;        ///< points closer than this are dropped (paper: 1 m), m
  double max_range_m = 20.0;       ///< points farther are dropped (paper: cloud good to ~20 m), m
};

void validate(const StereoOptions& options);

/// What the matcher and the reprojection need from the calibration.
struct StereoGeometry {
  cv::Size image_size;               ///< size of the (rectified) images
  cv::Matx44d q;                     ///< disparity-to-depth matrix from cv::stereoRectify
  Eigen::Matrix<double, 3, 4> p1 = Eigen::Matrix<double, 3, 4>::Zero();  ///< left rectified projection
  /// Rectification maps (cv::initUndistortRectifyMap); empty when the inputs are already rectified.
  cv::Mat left_map_x, left_map_y, right_map_x, right_map_y;

  double focal_px() const { return p1(0, 0); }
  /// Baseline from Q: Q(3,2) = -1/Tx.
  double baseline_m() const { return q(3, 2) != 0.0 ? 1.0 / std::abs(q(3, 2)) : 0.0; }
};

/// The geometry of an already rectified pair from cv::stereoRectify's Q (4x4) and P1 (3x4), any float
/// type; no rectification maps. Throws std::invalid_argument for other shapes.
StereoGeometry rectified_stereo_geometry(cv::Size image_size, const cv::Mat& q, const cv::Mat& p1);

/// A geometry for an ideal rectified pair (tests, synthetic data, point-cloud inputs without calibration).
StereoGeometry ideal_stereo_geometry(cv::Size image_size, double focal_px, double cx, double cy, double baseline_m);

struct StereoCloudResult {
  PointCloud cloud;
  cv::Mat disparity;          ///< CV_16S, 16 x disparity (OpenCV fixed point)
  long valid_disparities = 0; ///< pixels with a disparity before the range limits
  double rectify_ms = 0.0;
  double match_ms = 0.0;
  double reproject_ms = 0.0;
};

/// Q [u v d 1] = (X, Y, Z, W) along one image row v: the row-constant parts (Q's v and 1 columns) taken
/// once, the rest per pixel; the point is (X, Y, Z) / W. Shared by reproject_disparity and the upright
/// points (upright_points.hpp), so that both give a pixel the same point.
struct DisparityRow {
  DisparityRow(const cv::Matx44d& q, int v)
      : xu(q(0, 0)), xd(q(0, 2)), bx(q(0, 1) * v + q(0, 3)),
        yu(q(1, 0)), yd(q(1, 2)), by(q(1, 1) * v + q(1, 3)),
        zu(q(2, 0)), zd(q(2, 2)), bz(q(2, 1) * v + q(2, 3)),
        wu(q(3, 0)), wd(q(3, 2)), bw(q(3, 1) * v + q(3, 3)) {}
  double w(int u, double d) const { return wu * u + wd * d + bw; }
  double x(int u, double d) const { return xu * u + xd * d + bx; }
  double y(int u, double d) const { return yu * u + yd * d + by; }
  double z(int u, double d) const { return zu * u + zd * d + bz; }

  // Q's u and d columns, and the row-constant part, per output (by value: no aliasing with the output).
  double xu, xd, bx, yu, yd, by, zu, zd, bz, wu, wd, bw;
};

/// Reprojects a CV_16S disparity image (16 x px) with Q; keeps every stride-th pixel within the range.
void reproject_disparity(const cv::Mat& disparity16, const cv::Matx44d& q, const StereoOptions& options,
                         PointCloud& cloud, long* valid = nullptr);

class StereoCloud {
 public:
  StereoCloud(const StereoOptions& options, StereoGeometry geometry);
  /// left/right: 8-bit grey or BGR, of geometry.image_size. Throws std::invalid_argument for a size or
  /// type mismatch (naming both sizes).
  StereoCloudResult compute(const cv::Mat& left, const cv::Mat& right) const;
  /// The left image after rectification (identity when the inputs are already rectified).
  cv::Mat rectify_left(const cv::Mat& left) const;
  const StereoGeometry& geometry() const { return geometry_; }
  const StereoOptions& options() const { return options_; }

 private:
  StereoOptions options_;
  StereoGeometry geometry_;
  cv::Ptr<cv::StereoMatcher> matcher_;
  mutable cv::Mat speckle_buffer_;  ///< cv::filterSpeckles' work buffer, kept between frames
};

}  // namespace tidewatch::surface
