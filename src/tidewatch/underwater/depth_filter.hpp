#pragma once
// Step 5 of the pipeline, the filtering of the relative depth map (paper 000, section II-A end), on the
// 8-bit depth code (D in steps of depth_scale = -log(t_min) / 255) that the segmentation thresholds.
#include <opencv2/core.hpp>

#include "tidewatch/image/gaussian_u8.hpp"
#include "tidewatch/image/median5_u8.hpp"
#include "tidewatch/underwater/config.hpp"
#include "tidewatch/underwater/udcp.hpp"

namespace tidewatch::underwater {

/// Scratch images of filter_depth_code, reused from frame to frame.
struct DepthFilterBuffers {
  cv::Mat median_code, depth_u8, guide, refined;
  image::GaussianBuffers gaussian;
  image::Median5Buffers median;
};

/// Every `step`-th pixel of `src` starting at step / 2 (the analysis grid of frame.analysis_step).
void subsample(const cv::Mat& src, int step, cv::Mat& dst);

/// The filtered depth code from the patch-minimum code `patch_code` (CV_8UC1, monotone in N), at the
/// analysis grid. "median_gaussian" (paper): median of `median_px`, the depth table, the Gaussian of
/// `gaussian_px`. "guided": the guided filter of radius `guided_radius_px` with `guide` (CV_8UC1, same
/// size) on the code, then the depth table. The result is CV_8UC1, D = code * tables.depth_scale.
void filter_depth_code(const cv::Mat& patch_code, const cv::Mat& guide, const UdcpTables& tables, const FilterOptions& options,
                       int median_px, int gaussian_px, double guided_radius_px, cv::Mat& depth_code,
                       DepthFilterBuffers* buffers = nullptr);

}  // namespace tidewatch::underwater
