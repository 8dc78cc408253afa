#include "tidewatch/underwater/depth_filter.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/edge_filter.hpp>

#include <algorithm>
#include <cmath>

#include "tidewatch/image/lut_u8.hpp"

namespace tidewatch::underwater {

void subsample(const cv::Mat& src, int step, cv::Mat& dst) {
  const int cw = (src.cols - step / 2 - 1) / step + 1, ch = (src.rows - step / 2 - 1) / step + 1;
  dst.create(ch, cw, src.type());
  for (int y = 0; y < ch; ++y) {
    const uchar* s = src.ptr<uchar>(y * step + step / 2) + step / 2;
    uchar* d = dst.ptr<uchar>(y);
    for (int x = 0; x < cw; ++x) d[x] = s[x * step];
  }
}

namespace {
void lut_image(const cv::Mat& src, const uchar* table, cv::Mat& dst) {
  dst.create(src.size(), CV_8UC1);
  for (int y = 0; y < src.rows; ++y) image::lut_u8(src.ptr<uchar>(y), src.cols, table, dst.ptr<uchar>(y));
}
}  // namespace

void filter_depth_code(const cv::Mat& patch_code, const cv::Mat& guide, const UdcpTables& tables, const FilterOptions& options,
                       int median_px, int gaussian_px, double guided_radius_px, cv::Mat& depth_code,
                       DepthFilterBuffers* buffers) {
  DepthFilterBuffers local;
  DepthFilterBuffers& b = buffers ? *buffers : local;
  if (options.refine == "guided") {
    // He et al.: q = a I + b per window of the guide I, fitted to the transmission; on the code, which is
    // an affine function of t_r (code = (1 - t_r) 255 / (1 - t_min)), so the filter commutes with it.
    const int radius = std::max(1, static_cast<int>(std::lround(guided_radius_px)));
    cv::ximgproc::guidedFilter(guide, patch_code, b.refined, radius, options.guided_eps * 255.0 * 255.0, -1);
    lut_image(b.refined, tables.depth_u8.data(), depth_code);
    return;
  }
  // Paper: median (on the code: it commutes with the monotone map to D), then the Gaussian of the patch size.
  const cv::Mat* median_code = &patch_code;
  if (median_px > 1) {
    if (median_px == 5) {
      image::median_5x5_u8(patch_code, b.median_code, &b.median);  // equals cv::medianBlur, faster
    } else {
      cv::medianBlur(patch_code, b.median_code, median_px);
    }
    median_code = &b.median_code;
  }
  if (gaussian_px > 1) {
    lut_image(*median_code, tables.depth_u8.data(), b.depth_u8);
    image::gaussian_blur_u8(b.depth_u8, depth_code, gaussian_px, &b.gaussian);
  } else {
    lut_image(*median_code, tables.depth_u8.data(), depth_code);
  }
}

}  // namespace tidewatch::underwater
