#include "tidewatch/baseline/training.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace tidewatch::baseline {
namespace {

double ssd(const cv::Vec3d& a, const cv::Vec3d& b) {
  const cv::Vec3d d = a - b;
  return d.dot(d);
}

std::string size_text(const cv::Mat& m) { return std::to_string(m.cols) + "x" + std::to_string(m.rows); }

// Nearest centre of p; ties go to the lower index.
int nearest(const std::vector<cv::Vec3d>& centres, const cv::Vec3d& p, double* best_out = nullptr) {
  int best_k = 0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < centres.size(); ++k) {
    const double d = ssd(p, centres[k]);
    if (d < best) {
      best = d;
      best_k = static_cast<int>(k);
    }
  }
  if (best_out != nullptr) *best_out = best;
  return best_k;
}

double rate(long hits, std::size_t n) { return n == 0 ? 0.0 : static_cast<double>(hits) / static_cast<double>(n); }

}  // namespace

cv::Size slic_image_size(const SuperpixelConfig& config) {
  return cv::Size(std::max(1, static_cast<int>(std::lround(config.frame.width_px * config.slic.scale))),
                  std::max(1, static_cast<int>(std::lround(config.frame.height_px * config.slic.scale))));
}

cv::Mat slic_image_bgr(const cv::Mat& bgr, const SuperpixelConfig& config) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw std::invalid_argument("expected a non-empty 8-bit BGR image");
  const cv::Size size = slic_image_size(config);
  cv::Mat out = bgr;
  if (bgr.size() != size) cv::resize(bgr, out, size, 0, 0, cv::INTER_AREA);
  if (config.slic.presmooth_px > 1) {
    cv::Mat smooth;
    cv::GaussianBlur(out, smooth, cv::Size(config.slic.presmooth_px, config.slic.presmooth_px), 0.0);
    out = smooth;
  }
  return out;
}

namespace {

int distinct_count(const std::vector<cv::Vec3d>& points) {
  std::vector<cv::Vec3d> distinct = points;
  std::sort(distinct.begin(), distinct.end(), [](const cv::Vec3d& a, const cv::Vec3d& b) {
    return std::lexicographical_compare(a.val, a.val + 3, b.val, b.val + 3);
  });
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  return static_cast<int>(distinct.size());
}

// k-means++ seeding: each further centre drawn with probability proportional to its squared distance from
// the nearest centre so far (never a duplicate of one).
std::vector<cv::Vec3d> kmeans_plus_plus(const std::vector<cv::Vec3d>& points, int k, std::mt19937& rng) {
  std::vector<cv::Vec3d> centres;
  std::uniform_int_distribution<std::size_t> first(0, points.size() - 1);
  centres.push_back(points[first(rng)]);
  std::vector<double> d2(points.size());
  while (static_cast<int>(centres.size()) < k) {
    double total = 0.0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      nearest(centres, points[i], &d2[i]);
      total += d2[i];
    }
    std::size_t pick = 0;
    if (total > 0.0) {
      double u = std::uniform_real_distribution<double>(0.0, total)(rng);
      for (pick = 0; pick + 1 < points.size(); ++pick) {
        u -= d2[pick];
        if (u < 0.0) break;
      }
      while (d2[pick] == 0.0) pick = (pick + 1) % points.size();  // never a duplicate centre
    }
    centres.push_back(points[pick]);
  }
  return centres;
}

// Each centre moved to the mean of its points; an empty cluster's centre becomes the point farthest from
// its own centre.
void update_centres(const std::vector<cv::Vec3d>& points, PrototypeFit& fit) {
  std::vector<cv::Vec3d> sum(fit.centres.size(), cv::Vec3d(0, 0, 0));
  std::vector<long> n(fit.centres.size(), 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    sum[static_cast<std::size_t>(fit.assignment[i])] += points[i];
    ++n[static_cast<std::size_t>(fit.assignment[i])];
  }
  for (std::size_t c = 0; c < fit.centres.size(); ++c) {
    if (n[c] > 0) {
      fit.centres[c] = sum[c] * (1.0 / static_cast<double>(n[c]));
      continue;
    }
    std::size_t far = 0;
    double far_d = -1.0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double d = ssd(points[i], fit.centres[static_cast<std::size_t>(fit.assignment[i])]);
      if (d > far_d) {
        far_d = d;
        far = i;
      }
    }
    fit.centres[c] = points[far];
  }
}

}  // namespace

PrototypeFit fit_prototypes(const std::vector<cv::Vec3d>& points, int k, int max_iterations, std::uint32_t seed) {
  if (points.empty()) throw std::invalid_argument("fit_prototypes: no points");
  if (k < 1) throw std::invalid_argument("fit_prototypes: k = " + std::to_string(k) + ", expected >= 1");
  // Fewer distinct points than k: as many centres as distinct points.
  k = std::min<int>(k, distinct_count(points));
  std::mt19937 rng(seed);
  PrototypeFit fit;
  fit.centres = kmeans_plus_plus(points, k, rng);

  // Lloyd iterations until no assignment changes.
  fit.assignment.assign(points.size(), -1);
  for (fit.iterations = 0; fit.iterations < max_iterations; ++fit.iterations) {
    bool changed = false;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const int a = nearest(fit.centres, points[i]);
      if (a != fit.assignment[i]) {
        fit.assignment[i] = a;
        changed = true;
      }
    }
    if (!changed) {
      fit.converged = true;
      break;
    }
    update_centres(points, fit);
  }
  fit.inertia = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    fit.assignment[i] = nearest(fit.centres, points[i]);
    fit.inertia += ssd(points[i], fit.centres[static_cast<std::size_t>(fit.assignment[i])]);
  }
  return fit;
}

ThresholdChoice choose_threshold(const std::vector<double>& free_ssd, const std::vector<double>& obstacle_ssd) {
  if (free_ssd.empty()) throw std::invalid_argument("choose_threshold: no free examples");
  ThresholdChoice best;
  if (obstacle_ssd.empty()) {
    best.threshold = *std::max_element(free_ssd.begin(), free_ssd.end());
    best.true_free_rate = 1.0;
    best.balanced_accuracy = 1.0;
    return best;
  }
  // (ssd, is_free) sorted by ssd; sweep the threshold upwards past each group of equal values.
  std::vector<std::pair<double, bool>> all;
  all.reserve(free_ssd.size() + obstacle_ssd.size());
  for (double d : free_ssd) all.emplace_back(d, true);
  for (double d : obstacle_ssd) all.emplace_back(d, false);
  std::sort(all.begin(), all.end());
  const double nf = static_cast<double>(free_ssd.size());
  const double no = static_cast<double>(obstacle_ssd.size());
  long free_below = 0;
  long obstacle_below = 0;
  best.balanced_accuracy = -1.0;
  std::size_t i = 0;
  while (i < all.size()) {
    const double v = all[i].first;
    while (i < all.size() && all[i].first == v) {
      (all[i].second ? free_below : obstacle_below) += 1;
      ++i;
    }
    const double tfr = static_cast<double>(free_below) / nf;
    const double tor = 1.0 - static_cast<double>(obstacle_below) / no;
    const double ba = 0.5 * (tfr + tor);
    if (ba > best.balanced_accuracy) {
      best.balanced_accuracy = ba;
      best.true_free_rate = tfr;
      best.true_obstacle_rate = tor;
      best.threshold = i < all.size() ? 0.5 * (v + all[i].first) : v;
    }
  }
  // Recount at the chosen threshold so the rates describe exactly the rule ssd <= tau.
  long ff = 0;
  long oo = 0;
  for (double d : free_ssd) ff += d <= best.threshold ? 1 : 0;
  for (double d : obstacle_ssd) oo += d > best.threshold ? 1 : 0;
  best.true_free_rate = rate(ff, free_ssd.size());
  best.true_obstacle_rate = rate(oo, obstacle_ssd.size());
  best.balanced_accuracy = 0.5 * (best.true_free_rate + best.true_obstacle_rate);
  return best;
}

LabelledSuperpixels label_superpixels(const TrainingSample& sample, const SuperpixelConfig& config) {
  const std::string who = "training image '" + sample.name + "'";
  if (sample.bgr.empty() || sample.bgr.type() != CV_8UC3) throw std::invalid_argument(who + ": empty or not 8-bit BGR");
  if (sample.free_mask.empty() || sample.free_mask.type() != CV_8U) {
    throw std::invalid_argument(who + ": its mask is empty or not a single-channel 8-bit image");
  }
  if (sample.free_mask.size() != sample.bgr.size()) {
    const double ai = static_cast<double>(sample.bgr.cols) / sample.bgr.rows;
    const double am = static_cast<double>(sample.free_mask.cols) / sample.free_mask.rows;
    if (std::abs(ai - am) > 0.02 * ai) {
      throw std::invalid_argument(who + ": image is " + size_text(sample.bgr) + " but its mask is " +
                                  size_text(sample.free_mask) + " (expected the same size or aspect ratio)");
    }
  }
  const cv::Mat small = slic_image_bgr(sample.bgr, config);
  const cv::Mat lab = to_lab8(small);
  cv::Mat mask;
  cv::resize(sample.free_mask, mask, small.size(), 0, 0, cv::INTER_NEAREST);
  LabelledSuperpixels out;
  out.superpixels = segment_superpixels(lab, config.slic);
  out.features = superpixel_features(out.superpixels, lab, config.features.lightness_weight);
  out.free_share = superpixel_free_share(out.superpixels, mask);
  return out;
}

TrainingResult train_water_model(const std::vector<TrainingSample>& samples, const SuperpixelConfig& config) {
  {
    SuperpixelConfig copy = config;  // describe() needs a mutable object; only the ranges are checked
    describe(copy).validate();
  }
  config.validate();
  if (samples.empty()) throw std::invalid_argument("training: no images");
  std::vector<cv::Vec3d> free_features;
  std::vector<cv::Vec3d> obstacle_features;
  int ignored = 0;
  for (const auto& sample : samples) {
    const LabelledSuperpixels l = label_superpixels(sample, config);
    for (std::size_t k = 0; k < l.features.size(); ++k) {
      if (l.free_share[k] >= config.training.free_share_min) {
        free_features.push_back(l.features[k]);
      } else if (l.free_share[k] <= config.training.obstacle_share_max) {
        obstacle_features.push_back(l.features[k]);
      } else {
        ++ignored;
      }
    }
  }
  if (free_features.empty()) {
    throw std::invalid_argument("training: no superpixel of the " + std::to_string(samples.size()) +
                                " images is at least " + std::to_string(config.training.free_share_min) +
                                " free in its mask (wrong --mask-kind, or no free water in the masks?)");
  }
  TrainingResult result;
  result.prototypes = fit_prototypes(free_features, config.training.prototypes, config.training.kmeans_iterations,
                                     static_cast<std::uint32_t>(config.training.seed));
  WaterModel& model = result.model;
  model.prototypes = result.prototypes.centres;
  model.lightness_weight = config.features.lightness_weight;
  std::vector<double> free_ssd;
  std::vector<double> obstacle_ssd;
  for (const auto& f : free_features) free_ssd.push_back(model.nearest_ssd(f));
  for (const auto& f : obstacle_features) obstacle_ssd.push_back(model.nearest_ssd(f));
  result.threshold = choose_threshold(free_ssd, obstacle_ssd);
  model.ssd_threshold = result.threshold.threshold;

  TrainingSummary& s = model.training;
  s.images = static_cast<int>(samples.size());
  s.free_examples = static_cast<int>(free_features.size());
  s.obstacle_examples = static_cast<int>(obstacle_features.size());
  s.ignored_examples = ignored;
  s.true_free_rate = result.threshold.true_free_rate;
  s.true_obstacle_rate = result.threshold.true_obstacle_rate;
  s.balanced_accuracy = result.threshold.balanced_accuracy;
  s.slic_algorithm = config.slic.algorithm;
  s.region_size_px = config.slic.region_size_px;
  s.slic_scale = config.slic.scale;
  s.width_px = config.frame.width_px;
  s.height_px = config.frame.height_px;
  return result;
}

}  // namespace tidewatch::baseline
