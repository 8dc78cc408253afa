// Adapter from the stereo detector's obstacles and the cloud-based median depth inside a box.
#include <gtest/gtest.h>

#include "tidewatch/tracking/from_surface.hpp"

namespace tidewatch::tracking {
namespace {

TEST(FromSurface, ObstacleBecomesDetection) {
  surface::Obstacle o;
  o.centre = Eigen::Vector3d(1, 2, 10);
  o.min_camera = Eigen::Vector3d(0.5, 1.5, 9.5);
  o.max_camera = Eigen::Vector3d(1.5, 2.5, 10.5);
  o.range_m = 9.6;
  o.member_points = {Point3f(1, 2, 9.5f), Point3f(1, 2, 10.5f)};
  const surface::ImageBox box{10, 20, 30, 40};
  const Detection d = detection_from_obstacle(o, &box);
  EXPECT_EQ(d.centre_m, o.centre);
  EXPECT_EQ(d.min_m, o.min_camera);
  EXPECT_EQ(d.max_m, o.max_camera);
  EXPECT_DOUBLE_EQ(d.range_m, 9.6);
  EXPECT_EQ(d.box_px, cv::Rect2d(10, 20, 30, 40));
  EXPECT_EQ(d.point_depths_m, (std::vector<float>{9.5f, 10.5f}));
  EXPECT_EQ(detection_from_obstacle(o, nullptr).box_px.area(), 0.0);

  surface::DetectionResult r;
  r.obstacles = {o, o};
  r.boxes.boxes = {box};  // second obstacle without a box
  const std::vector<Detection> all = detections_from_surface(r);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].box_px, cv::Rect2d(10, 20, 30, 40));
  EXPECT_EQ(all[1].box_px.area(), 0.0);
}

TEST(FromSurface, CloudMedianDepthInBox) {
  // f = 100 px, principal point (50, 50): a point (X, Y, Z) lands at (50 + 100 X / Z, 50 + 100 Y / Z).
  Eigen::Matrix<double, 3, 4> p1 = Eigen::Matrix<double, 3, 4>::Zero();
  p1(0, 0) = p1(1, 1) = 100.0;
  p1(0, 2) = p1(1, 2) = 50.0;
  p1(2, 2) = 1.0;
  const std::vector<Point3f> pts = {
      {0.0f, 0.0f, 4.0f},   // (50, 50)
      {0.1f, 0.0f, 5.0f},   // (52, 50)
      {0.0f, 0.2f, 10.0f},  // (50, 52)
      {1.0f, 0.0f, 2.0f},   // (100, 50): outside
      {0.0f, 0.0f, -3.0f},  // behind the camera
  };
  EXPECT_DOUBLE_EQ(*cloud_median_depth_in_box(pts, p1, {45, 45, 10, 10}), 5.0);
  EXPECT_DOUBLE_EQ(*cloud_median_depth_in_box(pts, p1, {45, 45, 10, 6}), 4.5);  // (50,52) excluded
  EXPECT_FALSE(cloud_median_depth_in_box(pts, p1, {0, 0, 10, 10}).has_value());
}

}  // namespace
}  // namespace tidewatch::tracking
