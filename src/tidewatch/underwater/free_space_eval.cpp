#include "tidewatch/underwater/free_space_eval.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <stdexcept>

namespace tidewatch::underwater {

const char* to_string(FreeSpaceOutcome outcome) {
  switch (outcome) {
    case FreeSpaceOutcome::kEscapeInOpenWater: return "escape_in_open_water";
    case FreeSpaceOutcome::kEscapeOnObstacle: return "escape_on_obstacle";
    case FreeSpaceOutcome::kMissedOpenWater: return "no_escape_water_visible";
    case FreeSpaceOutcome::kRefusedNoWater: return "no_escape_no_water";
  }
  return "?";
}

FreeSpaceTruth make_free_space_truth(const cv::Mat& open_water, cv::Size working, double radius_px) {
  if (open_water.empty() || open_water.type() != CV_8UC1) {
    throw std::invalid_argument("make_free_space_truth: expected a non-empty CV_8UC1 open-water mask");
  }
  FreeSpaceTruth t;
  cv::Mat resized;
  cv::resize(open_water, resized, working, 0, 0, cv::INTER_NEAREST);
  cv::threshold(resized, t.open_water, 127, 255, cv::THRESH_BINARY);
  // The largest inscribed disk: the distance from an open-water pixel to the nearest pixel that is not
  // open water, with the outside of the image counted as not open water (a zero border).
  cv::Mat padded;
  cv::copyMakeBorder(t.open_water, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat dist;
  cv::distanceTransform(padded, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  double widest = 0;
  cv::minMaxLoc(dist, nullptr, &widest);
  // A pixel at distance d from the nearest obstacle pixel centre is the centre of a disk of radius about
  // d - 0.5 that holds only open-water pixel centres.
  t.largest_open_disk_px = std::max(0.0, widest - 0.5);
  t.open_share = cv::countNonZero(t.open_water) / static_cast<double>(t.open_water.total());
  t.visible = t.largest_open_disk_px >= radius_px;
  return t;
}

FreeSpaceJudgement judge_free_space(bool escape_found, const cv::Point2d& escape_px, double radius_px,
                                    const FreeSpaceTruth& truth) {
  FreeSpaceJudgement j;
  if (!escape_found) {
    j.outcome = truth.visible ? FreeSpaceOutcome::kMissedOpenWater : FreeSpaceOutcome::kRefusedNoWater;
    return j;
  }
  // The circle as the pixels whose centres lie within r of the escape point, in a canvas padded by r
  // so that its part outside the image is counted (as not open water).
  const int pad = static_cast<int>(std::ceil(radius_px)) + 1;
  const cv::Size size = truth.open_water.size();
  cv::Mat canvas = cv::Mat::zeros(size.height + 2 * pad, size.width + 2 * pad, CV_8UC1);
  const double r2 = radius_px * radius_px;
  long inside = 0, open = 0;
  for (int y = static_cast<int>(std::floor(escape_px.y - radius_px)); y <= static_cast<int>(std::ceil(escape_px.y + radius_px)); ++y) {
    for (int x = static_cast<int>(std::floor(escape_px.x - radius_px)); x <= static_cast<int>(std::ceil(escape_px.x + radius_px)); ++x) {
      const double dx = x - escape_px.x, dy = y - escape_px.y;
      if (dx * dx + dy * dy > r2) continue;
      ++inside;
      const bool in_image = x >= 0 && y >= 0 && x < size.width && y < size.height;
      if (in_image && truth.open_water.at<uchar>(y, x)) ++open;
      if (y + pad >= 0 && x + pad >= 0 && y + pad < canvas.rows && x + pad < canvas.cols) canvas.at<uchar>(y + pad, x + pad) = 255;
    }
  }
  j.circle = canvas(cv::Rect(pad, pad, size.width, size.height)).clone();
  j.circle_open_share = inside > 0 ? static_cast<double>(open) / static_cast<double>(inside) : 0.0;
  j.outcome = inside > 0 && open == inside ? FreeSpaceOutcome::kEscapeInOpenWater : FreeSpaceOutcome::kEscapeOnObstacle;
  return j;
}

}  // namespace tidewatch::underwater
