#pragma once
// Small hand-made underwater images for stage tests (the renderer in src/tidewatch/sim makes the
// realistic ones): Eq. 4 with a known transmission field.
#include <opencv2/imgproc.hpp>

#include <random>

namespace tidewatch::testing {

/// I = J t + A (1 - t) with J a dark textured obstacle colour, t = exp(-eta d) from a depth field:
/// open water far away (d = far_m) with `blobs` near obstacles (d = near_m).
inline cv::Mat hazy_scene(cv::Size size, unsigned seed, int blobs, double near_m = 0.8, double far_m = 12.0,
                          cv::Mat* depth_out = nullptr) {
  std::mt19937 rng(seed);
  cv::Mat depth(size, CV_32FC1, cv::Scalar(far_m));
  for (int i = 0; i < blobs; ++i) {
    const cv::Point c(static_cast<int>(rng() % size.width), static_cast<int>(rng() % size.height));
    const cv::Size ax(size.width / 12 + static_cast<int>(rng() % (size.width / 6 + 1)),
                      size.height / 8 + static_cast<int>(rng() % (size.height / 4 + 1)));
    cv::ellipse(depth, c, ax, static_cast<double>(rng() % 180), 0, 360, cv::Scalar(near_m + 0.5 * (rng() % 4)), -1);
  }
  const double eta[3] = {0.25, 0.18, 0.6};    // B, G, R attenuation (1/m)
  const double A[3] = {190, 160, 60};         // veiling light
  cv::Mat img(size, CV_8UC3);
  std::uniform_int_distribution<int> tex(0, 40);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const double d = depth.at<float>(y, x);
      const double J[3] = {20.0 + tex(rng), 35.0 + tex(rng), 50.0 + tex(rng)};  // dark rock
      cv::Vec3b& p = img.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) {
        const double t = std::exp(-eta[c] * d);
        p[c] = cv::saturate_cast<uchar>(J[c] * t + A[c] * (1 - t));
      }
    }
  if (depth_out) *depth_out = depth;
  return img;
}

}  // namespace tidewatch::testing
