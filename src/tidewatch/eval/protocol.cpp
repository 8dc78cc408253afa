#include "tidewatch/eval/protocol.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <tuple>

#include "tidewatch/tracking/assignment.hpp"

namespace tidewatch::eval {

double intersection_area(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double w = std::min(a.x + a.width, b.x + b.width) - std::max(a.x, b.x);
  const double h = std::min(a.y + a.height, b.y + b.height) - std::max(a.y, b.y);
  return (w > 0.0 && h > 0.0) ? w * h : 0.0;
}

double box_iou(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double area_a = a.width * a.height;
  const double area_b = b.width * b.height;
  if (!(area_a > 0.0) || !(area_b > 0.0)) return 0.0;
  const double inter = intersection_area(a, b);
  return inter / (area_a + area_b - inter);
}

void EvalOptions::describe(ParamList& list) {
  list.add("min_iou", &min_iou, 1e-6, 1.0, "1", "minimum IoU of a match (paper 0.5, MODD2 0.15)");
  list.add("matcher", &matcher, {"optimal", "greedy"}, "one-to-one matching: optimal (most matches, max IoU) or greedy");
  list.add("max_distance_m", &max_distance_m, -1.0, 1e4, "m", "ground truth farther away is ignored (paper 20 m); <= 0 off");
  list.add("count_unknown_distance", &count_unknown_distance,
           "ground truth whose distance is unknown (no depth) is counted (true) or ignored");
  list.add("min_box_area_px2", &min_box_area_px2, 0.0, 1e7, "px^2", "smaller boxes are dropped (MODD2 25)");
  list.add("max_inside_fraction", &max_inside_fraction, 0.0, 2.0, "1",
           "reported box dropped when this share of it lies inside a larger one; > 1 off");
  list.add("sea_edge_rules", &sea_edge_rules, "MODD2: ignore reports above the sea edge; count only GT fully below it");
  list.add("above_sea_edge_fraction", &above_sea_edge_fraction, 0.0, 1.0, "1",
           "a reported box is 'mostly above' the sea edge beyond this share of its area");
  list.add("duplicate_not_false_positive", &duplicate_not_false_positive,
           "MODD2: a second report on an already matched obstacle is not a false positive");
  list.add("ignored_ground_truth_absorbs", &ignored_ground_truth_absorbs,
           "a report on ignored ground truth (too far, above the sea edge) is not a false positive");
}

void EvalOptions::validate() const {
  if (!(min_iou > 0.0 && min_iou <= 1.0)) {
    throw std::invalid_argument("eval.min_iou = " + std::to_string(min_iou) + ": expected in (0, 1]");
  }
  if (matcher != "optimal" && matcher != "greedy") {
    throw std::invalid_argument("eval.matcher = '" + matcher + "': expected 'optimal' or 'greedy'");
  }
  if (!(min_box_area_px2 >= 0.0)) {
    throw std::invalid_argument("eval.min_box_area_px2 = " + std::to_string(min_box_area_px2) + ": expected >= 0");
  }
  if (!(above_sea_edge_fraction >= 0.0 && above_sea_edge_fraction <= 1.0)) {
    throw std::invalid_argument("eval.above_sea_edge_fraction = " + std::to_string(above_sea_edge_fraction) +
                                ": expected in [0, 1]");
  }
  if (std::isnan(max_distance_m) || std::isnan(max_inside_fraction)) {
    throw std::invalid_argument("eval: max_distance_m and max_inside_fraction must be numbers");
  }
}

EvalOptions paper_protocol() { return EvalOptions{}; }

EvalOptions modd2_protocol() {
  EvalOptions o;
  o.min_iou = 0.15;
  o.min_box_area_px2 = 25.0;
  o.max_distance_m = 0.0;  // the official evaluation has no range limit
  o.max_inside_fraction = 2.0;  // duplicates are handled by duplicate_not_false_positive instead
  o.sea_edge_rules = true;
  o.duplicate_not_false_positive = true;
  return o;
}

double sea_edge_y(const std::vector<cv::Point2d>& edge, double x) {
  if (edge.empty()) throw std::invalid_argument("sea_edge_y: empty sea-edge polyline");
  std::vector<cv::Point2d> p(edge);
  std::sort(p.begin(), p.end(), [](const cv::Point2d& a, const cv::Point2d& b) { return a.x < b.x; });
  if (x <= p.front().x) return p.front().y;
  if (x >= p.back().x) return p.back().y;
  for (std::size_t i = 1; i < p.size(); ++i) {
    if (x <= p[i].x) {
      const double dx = p[i].x - p[i - 1].x;
      if (dx <= 0.0) return std::max(p[i].y, p[i - 1].y);
      const double t = (x - p[i - 1].x) / dx;
      return p[i - 1].y + t * (p[i].y - p[i - 1].y);
    }
  }
  return p.back().y;
}

double fraction_above_sea_edge(const std::vector<cv::Point2d>& edge, const cv::Rect2d& box) {
  if (!(box.width > 0.0) || !(box.height > 0.0)) return 0.0;
  const int samples = std::clamp(static_cast<int>(std::ceil(box.width)), 1, 2000);
  double above = 0.0;
  for (int s = 0; s < samples; ++s) {
    const double x = box.x + (s + 0.5) * box.width / samples;
    const double ey = sea_edge_y(edge, x);
    above += std::clamp(ey - box.y, 0.0, box.height);
  }
  return above / (samples * box.height);
}

bool fully_below_sea_edge(const std::vector<cv::Point2d>& edge, const cv::Rect2d& box) {
  // The polyline's maximum height over [x0, x1] is reached at an end or at a vertex.
  double highest_edge = std::max(sea_edge_y(edge, box.x), sea_edge_y(edge, box.x + box.width));
  for (const cv::Point2d& p : edge) {
    if (p.x > box.x && p.x < box.x + box.width) highest_edge = std::max(highest_edge, p.y);
  }
  return box.y >= highest_edge;
}

std::optional<double> median_depth_in_box(const cv::Mat& depth_m, const cv::Rect2d& box) {
  if (depth_m.empty()) return std::nullopt;
  if (depth_m.type() != CV_32FC1) {
    throw std::invalid_argument("median_depth_in_box: depth map must be CV_32FC1 (metres)");
  }
  const int x0 = std::max(0, static_cast<int>(std::floor(box.x)));
  const int y0 = std::max(0, static_cast<int>(std::floor(box.y)));
  const int x1 = std::min(depth_m.cols, static_cast<int>(std::ceil(box.x + box.width)));
  const int y1 = std::min(depth_m.rows, static_cast<int>(std::ceil(box.y + box.height)));
  std::vector<float> v;
  for (int y = y0; y < y1; ++y) {
    const float* row = depth_m.ptr<float>(y);
    for (int x = x0; x < x1; ++x) {
      if (std::isfinite(row[x]) && row[x] > 0.0f) v.push_back(row[x]);
    }
  }
  if (v.empty()) return std::nullopt;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  const double upper = v[mid];
  if (v.size() % 2 == 1) return upper;
  const double lower = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lower + upper);
}

std::vector<ReportedBox> reported_from_tracks(const std::vector<tracking::Track>& tracks, bool include_lost) {
  std::vector<ReportedBox> out;
  for (const tracking::Track& t : tracks) {
    if (t.state == tracking::TrackState::Tracked || (include_lost && t.state == tracking::TrackState::Lost)) {
      out.push_back(ReportedBox{t.box_px, t.id});
    }
  }
  return out;
}

std::vector<ReportedBox> reported_from_detections(const std::vector<tracking::Detection>& detections) {
  std::vector<ReportedBox> out;
  for (const tracking::Detection& d : detections) out.push_back(ReportedBox{d.box_px, -1});
  return out;
}

namespace {

void check_box(const cv::Rect2d& b, const char* what, std::size_t index) {
  if (!std::isfinite(b.x) || !std::isfinite(b.y) || !std::isfinite(b.width) || !std::isfinite(b.height) ||
      b.width < 0.0 || b.height < 0.0) {
    throw std::invalid_argument(std::string("evaluate_frame: ") + what + " box " + std::to_string(index) +
                                " is not finite or has a negative size");
  }
}

double area(const cv::Rect2d& b) { return b.width * b.height; }

// Ground truth taking part: large enough, within range, fully below the sea edge (MODD2). Sets
// out.gt_counted and the counters; returns per box whether it is ignored (and so may absorb reports).
std::vector<char> select_ground_truth(const EvalFrame& frame, const EvalOptions& options, const BoxDepthFn& depth,
                                      bool use_sea_edge, FrameEvaluation& out) {
  std::vector<char> gt_ignored(frame.ground_truth.size(), 0);
  for (std::size_t g = 0; g < frame.ground_truth.size(); ++g) {
    const GroundTruthBox& gt = frame.ground_truth[g];
    bool counted = !gt.ignore && area(gt.box_px) >= options.min_box_area_px2;
    if (counted && options.max_distance_m > 0.0) {
      std::optional<double> d = gt.distance_m;
      if (!d && depth) {
        d = depth(gt.box_px);
        if (d) ++out.distances_from_callback;
      }
      counted = d ? (*d <= options.max_distance_m) : options.count_unknown_distance;
    }
    if (counted && use_sea_edge) counted = fully_below_sea_edge(frame.sea_edge_px, gt.box_px);
    out.gt_counted[g] = counted ? 1 : 0;
    gt_ignored[g] = counted ? 0 : 1;
    if (counted) {
      ++out.ground_truth_counted;
    } else {
      ++out.ground_truth_ignored;
    }
  }
  return gt_ignored;
}

// Reported boxes that may match: small ones and ones mostly inside a larger kept one are dropped, ones
// mostly above the sea edge (MODD2) ignored. Returns per box whether it is a match candidate.
std::vector<char> select_reported(const EvalFrame& frame, const EvalOptions& options, bool use_sea_edge,
                                  FrameEvaluation& out) {
  const std::size_t n_rep = frame.reported.size();
  std::vector<std::size_t> order(n_rep);  // largest first
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return area(frame.reported[a].box_px) > area(frame.reported[b].box_px);
  });
  std::vector<char> candidate(n_rep, 0);
  std::vector<std::size_t> kept;
  for (std::size_t r : order) {
    const cv::Rect2d& b = frame.reported[r].box_px;
    bool keep = area(b) >= options.min_box_area_px2 && area(b) > 0.0;
    if (keep && options.max_inside_fraction <= 1.0) {
      for (std::size_t k : kept) {
        if (intersection_area(b, frame.reported[k].box_px) >= options.max_inside_fraction * area(b)) {
          keep = false;
          break;
        }
      }
    }
    if (!keep) {
      ++out.reported_dropped;
      continue;
    }
    kept.push_back(r);
    if (use_sea_edge && fraction_above_sea_edge(frame.sea_edge_px, b) > options.above_sea_edge_fraction) {
      ++out.reported_ignored;
      continue;
    }
    candidate[r] = 1;
  }
  return candidate;
}

struct Match {
  int gt;
  int reported;
  double iou;
};

double iou_of(const EvalFrame& frame, int g, int r) {
  return box_iou(frame.ground_truth[static_cast<std::size_t>(g)].box_px,
                 frame.reported[static_cast<std::size_t>(r)].box_px);
}

// Most matches with IoU >= min_iou, then the largest total IoU (Hungarian on 1 - IoU).
std::vector<Match> match_optimal(const EvalFrame& frame, const std::vector<int>& gt_rows,
                                 const std::vector<int>& rep_cols, double min_iou) {
  tracking::CostMatrix c(static_cast<int>(gt_rows.size()), static_cast<int>(rep_cols.size()));
  for (std::size_t a = 0; a < gt_rows.size(); ++a) {
    for (std::size_t b = 0; b < rep_cols.size(); ++b) {
      const double iou = iou_of(frame, gt_rows[a], rep_cols[b]);
      if (iou >= min_iou) c(static_cast<int>(a), static_cast<int>(b)) = 1.0 - iou;
    }
  }
  const tracking::AssignmentResult res = tracking::HungarianSolver().solve(c);
  std::vector<Match> matches;
  for (std::size_t a = 0; a < gt_rows.size(); ++a) {
    const int b = res.col_for_row[a];
    if (b < 0) continue;
    const int g = gt_rows[a];
    const int r = rep_cols[static_cast<std::size_t>(b)];
    matches.push_back({g, r, iou_of(frame, g, r)});
  }
  return matches;
}

// Pairs with IoU >= min_iou taken by decreasing IoU, each box at most once.
std::vector<Match> match_greedy(const EvalFrame& frame, const std::vector<int>& gt_rows,
                                const std::vector<int>& rep_cols, double min_iou) {
  std::vector<std::tuple<double, int, int>> pairs;
  for (int g : gt_rows) {
    for (int r : rep_cols) {
      const double iou = iou_of(frame, g, r);
      if (iou >= min_iou) pairs.emplace_back(-iou, g, r);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<char> gt_used(frame.ground_truth.size(), 0), rep_used(frame.reported.size(), 0);
  std::vector<Match> matches;
  for (const auto& [neg_iou, g, r] : pairs) {
    if (gt_used[static_cast<std::size_t>(g)] || rep_used[static_cast<std::size_t>(r)]) continue;
    gt_used[static_cast<std::size_t>(g)] = 1;
    rep_used[static_cast<std::size_t>(r)] = 1;
    matches.push_back({g, r, -neg_iou});
  }
  return matches;
}

// Unmatched candidate reports: ignored when they overlap (IoU >= min_iou) ignored ground truth or, with
// duplicate_not_false_positive, already matched ground truth; false positives otherwise.
void classify_unmatched_reports(const EvalFrame& frame, const EvalOptions& options, const std::vector<int>& rep_cols,
                                const std::vector<char>& gt_ignored, const std::vector<char>& gt_matched,
                                const std::vector<char>& rep_matched, FrameEvaluation& out) {
  for (int r : rep_cols) {
    const auto ru = static_cast<std::size_t>(r);
    if (rep_matched[ru]) {
      out.reported_counted[ru] = 1;
      continue;
    }
    const cv::Rect2d& b = frame.reported[ru].box_px;
    bool ignore = false;
    for (std::size_t g = 0; g < frame.ground_truth.size() && !ignore; ++g) {
      const double iou = box_iou(b, frame.ground_truth[g].box_px);
      if (iou < options.min_iou) continue;
      if (options.ignored_ground_truth_absorbs && gt_ignored[g]) ignore = true;
      if (options.duplicate_not_false_positive && gt_matched[g]) ignore = true;
    }
    if (ignore) {
      ++out.reported_ignored;
    } else {
      out.reported_counted[ru] = 1;
      out.false_positives.push_back(r);
    }
  }
}

std::vector<int> indices_of(const std::vector<char>& flags) {
  std::vector<int> out;
  for (std::size_t i = 0; i < flags.size(); ++i) {
    if (flags[i]) out.push_back(static_cast<int>(i));
  }
  return out;
}

}  // namespace

FrameEvaluation evaluate_frame(const EvalFrame& frame, const EvalOptions& options, const BoxDepthFn& depth) {
  options.validate();
  const std::size_t n_gt = frame.ground_truth.size();
  const std::size_t n_rep = frame.reported.size();
  for (std::size_t i = 0; i < n_gt; ++i) check_box(frame.ground_truth[i].box_px, "ground-truth", i);
  for (std::size_t i = 0; i < n_rep; ++i) check_box(frame.reported[i].box_px, "reported", i);
  const bool use_sea_edge = options.sea_edge_rules && !frame.sea_edge_px.empty();

  FrameEvaluation out;
  out.gt_counted.assign(n_gt, 0);
  out.reported_counted.assign(n_rep, 0);
  const std::vector<char> gt_ignored = select_ground_truth(frame, options, depth, use_sea_edge, out);
  const std::vector<char> candidate = select_reported(frame, options, use_sea_edge, out);

  // One-to-one matching of counted ground truth and candidate reports with IoU >= min_iou, in
  // ground-truth order for stable output.
  const std::vector<int> gt_rows = indices_of(out.gt_counted), rep_cols = indices_of(candidate);
  std::vector<Match> matches = options.matcher == "optimal" ? match_optimal(frame, gt_rows, rep_cols, options.min_iou)
                                                            : match_greedy(frame, gt_rows, rep_cols, options.min_iou);
  std::sort(matches.begin(), matches.end(), [](const Match& a, const Match& b) { return a.gt < b.gt; });
  std::vector<char> gt_matched(n_gt, 0), rep_matched(n_rep, 0);
  for (const Match& m : matches) {
    out.match_gt.push_back(m.gt);
    out.match_reported.push_back(m.reported);
    out.match_iou.push_back(m.iou);
    gt_matched[static_cast<std::size_t>(m.gt)] = 1;
    rep_matched[static_cast<std::size_t>(m.reported)] = 1;
  }
  out.tp = static_cast<int>(matches.size());

  classify_unmatched_reports(frame, options, rep_cols, gt_ignored, gt_matched, rep_matched, out);
  for (int g : gt_rows) {
    if (!gt_matched[static_cast<std::size_t>(g)]) out.false_negatives.push_back(g);
  }
  out.fp = static_cast<int>(out.false_positives.size());
  out.fn = static_cast<int>(out.false_negatives.size());
  return out;
}

}  // namespace tidewatch::eval
