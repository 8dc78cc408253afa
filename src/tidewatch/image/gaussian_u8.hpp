#pragma once
// Gaussian blur of an 8-bit image in 8-bit fixed point: the separable k-tap kernel of cv::getGaussianKernel
// (sigma = 0.3 ((k - 1) / 2 - 1) + 0.8 when not given, OpenCV's rule) as integer weights summing to 256,
// a vertical then a horizontal pass in 16-bit lanes, each rounded to 8 bits. Border: reflect-101
// (OpenCV's default). Each output is within 1 of the real-valued separable blur with those integer
// weights (two roundings of at most 1/2 each); the weights are within 1/256 of OpenCV's kernel. Built for
// SSE2, AVX2 and AVX-512BW, the widest the CPU has chosen at run time (same results). cv::GaussianBlur on 8 bits is also fixed point, with its own rounding.
#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace tidewatch::image {

struct GaussianBuffers {
  std::vector<std::uint16_t> acc;
  std::vector<std::uint8_t> row;
  cv::Mat vertical;
};

/// The integer weights (k of them, symmetric, summing to 256) for an odd k in [1, 255].
std::vector<std::uint16_t> gaussian_weights_q8(int k, double sigma = 0.0);

/// dst = Gaussian of src (CV_8UC1) with a k x k kernel (k odd, 1 <= k <= 255); dst must not alias src.
void gaussian_blur_u8(const cv::Mat& src, cv::Mat& dst, int k, GaussianBuffers* buffers = nullptr);

}  // namespace tidewatch::image
