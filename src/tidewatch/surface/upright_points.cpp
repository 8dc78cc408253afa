#include "tidewatch/surface/upright_points.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

#include "tidewatch/core/cpu_dispatch.hpp"
#include "tidewatch/surface/density_grid.hpp"
#include "tidewatch/surface/stereo_cloud.hpp"

namespace tidewatch::surface {

namespace {
// upright[u] = 1 where both disparities are valid and differ by at most max_change (16 x px), else 0. In
// 16-bit lanes, branch-free, so that it vectorises (disparities are at most 16 x 1024, so the difference
// of two fits); built for SSE2 and AVX2.
TIDEWATCH_CLONE_AVX2
void mark_upright(const std::int16_t* row, const std::int16_t* above, int n, std::int16_t first_valid,
                  std::int16_t max_change, std::uint8_t* upright) {
  const auto span = static_cast<std::uint16_t>(2 * max_change);
  for (int u = 0; u < n; ++u) {
    const std::int16_t a = row[u], b = above[u];
    const auto shifted = static_cast<std::uint16_t>(static_cast<std::uint16_t>(a - b) + static_cast<std::uint16_t>(max_change));
    upright[u] = static_cast<std::uint8_t>(static_cast<int>(a >= first_valid) & static_cast<int>(b >= first_valid) &
                                           static_cast<int>(shifted <= span));
  }
}
}  // namespace

void validate(const UprightOptions& o) {
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  if (o.rows_px < 1 || o.rows_px > 1000)
    throw std::invalid_argument("upright.rows_px must be in [1, 1000], got " + std::to_string(o.rows_px));
  if (!in(o.max_disparity_change_px, 0.0, 64.0))
    throw std::invalid_argument("upright.max_disparity_change_px must be in [0, 64] px, got " +
                                std::to_string(o.max_disparity_change_px));
  validate(o.clearance, "upright");
}

std::size_t upright_points_below_cut(const cv::Mat& disparity16, const UprightInput& in, const UprightOptions& options,
                                     std::vector<Point3f>& out) {
  if (disparity16.empty()) return 0;
  if (disparity16.type() != CV_16SC1)
    throw std::invalid_argument("upright_points_below_cut: expected a CV_16S disparity image");
  validate(options);
  const std::size_t before = out.size();
  const int stride = std::max(1, in.point_stride_px);
  const int k = options.rows_px;
  const int max_change16 = static_cast<int>(std::floor(options.max_disparity_change_px * 16.0 + 1e-9));
  // Valid disparities: above the matcher's invalid value (min_disparity - 1) * 16, and positive.
  const int first_valid16 = std::max(1, in.min_disparity * 16);
  const cv::Matx44d& q = in.q;
  const Eigen::Matrix3f rot = in.frame.rotation.cast<float>();
  const Eigen::Vector3f origin = in.frame.origin.cast<float>();
  // Heights above the plane, without the point: for the homogeneous point Q [u v d 1] = (X, Y, Z, W),
  // height * W = up . (X, Y, Z) - (up . origin) W, linear in u and d along a row. Pixels far above every
  // cut (boat sides, buoys) or below the least floor are rejected with that alone.
  const Eigen::Vector3d up = in.frame.rotation.row(2).transpose();
  const double up_origin = up.dot(in.frame.origin);
  const auto row_of_q = [&](int i) { return Eigen::Vector4d(q(i, 0), q(i, 1), q(i, 2), q(i, 3)); };
  const Eigen::Vector4d hq = up.x() * row_of_q(0) + up.y() * row_of_q(1) + up.z() * row_of_q(2) - up_origin * row_of_q(3);
  const double max_cut_m = std::max(in.cut.epsilon_m, in.cut.near_epsilon_m) + std::max(0.0f, in.cut.max_level_m);
  const double min_floor_m = options.clearance.min_height_m;  // the level is never below 0 (water_level.hpp)
  std::vector<std::uint8_t> upright(static_cast<std::size_t>(disparity16.cols));
  // The rows the cloud was reprojected from (multiples of the stride) that have a row k above them.
  for (int v = (k + stride - 1) / stride * stride; v < disparity16.rows; v += stride) {
    const short* row = disparity16.ptr<short>(v);
    const short* above = disparity16.ptr<short>(v - k);
    const int n_cols = disparity16.cols;
    mark_upright(row, above, n_cols, static_cast<std::int16_t>(first_valid16), static_cast<std::int16_t>(max_change16),
                 upright.data());
    // Row-constant parts of Q [u v d 1] (as the cloud was reprojected) and of height * W.
    const DisparityRow qrow(q, v);
    const double bh = hq(1) * v + hq(3);
    for (int u = 0; u < n_cols; u += stride) {
      if (stride == 1 && u + 8 <= n_cols) {  // skip 8 at a time where none is upright
        std::uint64_t word;
        std::memcpy(&word, upright.data() + u, sizeof word);
        if (word == 0) {
          u += 8 - stride;
          continue;
        }
      }
      if (upright[static_cast<std::size_t>(u)] == 0) continue;
      const double d = row[u] * (1.0 / 16.0);
      const double w = qrow.w(u, d);
      if (!(std::abs(w) > 1e-12)) continue;
      const double iw = 1.0 / w;
      const double height = (hq(0) * u + hq(2) * d + bh) * iw;
      if (!(height >= min_floor_m - 1e-3 && height <= max_cut_m + 1e-3)) continue;  // loose: the float tests decide
      const Point3f p(static_cast<float>(qrow.x(u, d) * iw), static_cast<float>(qrow.y(u, d) * iw),
                      static_cast<float>(qrow.z(u, d) * iw));
      const float r2 = p.squaredNorm();
      if (!(r2 >= in.min_range2 && r2 <= in.max_range2) || !(p.z() > 0.0f)) continue;
      const Eigen::Vector3f pq = rot * (p - origin);
      if (in.cut.keeps(pq.y(), pq.z())) continue;  // above the cut: step 7 has it already
      const double level = in.water_level != nullptr ? in.water_level->level_at(pq.y()) : 0.0;
      const double floor_m = level + options.clearance.clearance_m(p.z(), in.height_spread_per_m);
      if (!(pq.z() >= floor_m)) continue;
      const auto index = static_cast<std::uint32_t>(static_cast<std::size_t>(v) * static_cast<std::size_t>(n_cols) +
                                                    static_cast<std::size_t>(u));
      if (!thinning_keeps(index, r2, in.thin2)) continue;
      out.push_back(p);
    }
  }
  return out.size() - before;
}

}  // namespace tidewatch::surface
