#pragma once
// Glue between the stereo detector (surface::SurfaceDetector, paper 002 section 3.2) and the tracker:
// the Detection adapter, and the median stereo depth inside an image box (for ground truth without a
// distance, e.g. MODD2).
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "tidewatch/surface/detector.hpp"
#include "tidewatch/tracking/detection.hpp"

namespace tidewatch::tracking {

/// One obstacle as tracker input; `box` may be null (no camera projection known: empty box).
Detection detection_from_obstacle(const surface::Obstacle& obstacle, const surface::ImageBox* box);

/// Every obstacle of a detector result, in its order (nearest first). The detector's own box filter
/// (`boxes.kept`) is not applied: tracking works in 3D, and the evaluation filters the reported boxes.
std::vector<Detection> detections_from_surface(const surface::DetectionResult& result);

/// Median camera depth Z of the cloud points whose projection with `p1` falls inside `box_px`;
/// nullopt when none does.
std::optional<double> cloud_median_depth_in_box(const std::vector<Point3f>& points,
                                                const Eigen::Matrix<double, 3, 4>& p1, const cv::Rect2d& box_px);

}  // namespace tidewatch::tracking
