#pragma once
// Offline training of the superpixel baseline. The paper's user marks free-water superpixels in a few
// images; here the labels come from masks: a superpixel is a free example when most of it is free in the
// mask, an obstacle example when little of it is, and left out when mixed. The free examples' mean colours
// are summarised by k prototypes (k-means), and the SSD threshold to the nearest prototype is chosen to
// maximise the balanced accuracy on all examples.
#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "tidewatch/baseline/config.hpp"
#include "tidewatch/baseline/superpixels.hpp"
#include "tidewatch/baseline/water_model.hpp"

namespace tidewatch::baseline {

/// One labelled image.
struct TrainingSample {
  cv::Mat bgr;        ///< CV_8UC3 image, any size
  cv::Mat free_mask;  ///< CV_8U, 255 = free, of the image's size or the same aspect ratio (resized nearest)
  std::string name;   ///< used in error messages (e.g. the file name)
};

/// The image SLIC runs on: the frame resized (INTER_AREA) to the working size times slic.scale, then
/// smoothed with the slic.presmooth_px Gaussian.
/// Training and per-frame detection both go through it, so their superpixels are alike.
cv::Mat slic_image_bgr(const cv::Mat& bgr, const SuperpixelConfig& config);
/// Size of that image.
cv::Size slic_image_size(const SuperpixelConfig& config);

/// k-means on 3-vectors: k-means++ seeding from std::mt19937(seed), then Lloyd iterations until no
/// assignment changes or `max_iterations`. An emptied cluster is re-seeded with the point farthest from its
/// centre. k is reduced to the number of distinct points if there are fewer.
struct PrototypeFit {
  std::vector<cv::Vec3d> centres;
  std::vector<int> assignment;  ///< index of the centre of each point
  int iterations = 0;           ///< Lloyd iterations run
  bool converged = false;       ///< assignments stopped changing
  double inertia = 0.0;         ///< sum of squared distances to the assigned centres
};
PrototypeFit fit_prototypes(const std::vector<cv::Vec3d>& points, int k, int max_iterations, std::uint32_t seed);

/// The threshold tau on the nearest-prototype SSD (free if ssd <= tau) that maximises the balanced accuracy
/// (TFR + TOR) / 2 over the examples. Candidates are the midpoints between consecutive distinct sorted
/// SSDs and the largest SSD (so at least the closest examples are free); ties go to the smallest tau (the
/// cautious one). With no obstacle examples, tau is the largest free SSD.
struct ThresholdChoice {
  double threshold = 0.0;
  double true_free_rate = 0.0;
  double true_obstacle_rate = 0.0;
  double balanced_accuracy = 0.0;
};
ThresholdChoice choose_threshold(const std::vector<double>& free_ssd, const std::vector<double>& obstacle_ssd);

/// Features and mask shares of every superpixel of one training image (diagnostics and tests).
struct LabelledSuperpixels {
  Superpixels superpixels;           ///< at the SLIC image size
  std::vector<cv::Vec3d> features;   ///< (w_L L, a, b) means
  std::vector<double> free_share;    ///< share of free mask pixels
};
LabelledSuperpixels label_superpixels(const TrainingSample& sample, const SuperpixelConfig& config);

struct TrainingResult {
  WaterModel model;
  PrototypeFit prototypes;
  ThresholdChoice threshold;
};

/// Trains the model. Throws ConfigError for a config out of range, std::invalid_argument naming the sample
/// for an empty image, a mask of another type or aspect ratio, and when there is no free example at all.
/// Deterministic for a given config.
TrainingResult train_water_model(const std::vector<TrainingSample>& samples, const SuperpixelConfig& config);

}  // namespace tidewatch::baseline
