#pragma once
// The colour model of free water learned offline: free-space appearance prototypes in the feature space
// (w_L L, a, b) and an SSD threshold (after the floor-segmentation idea of Rodriguez-Telles and
// Torres-Mendez, CRV 2013, which [12] builds on). Stored as an OpenCV FileStorage YAML file.
#include <opencv2/core.hpp>

#include <stdexcept>
#include <string>
#include <vector>

namespace tidewatch::baseline {

/// Value of the `kind` key of a model file.
inline constexpr const char* kWaterModelKind = "tidewatch-superpixel-water-model";
/// Format version written by save_model and the only one load_model accepts.
inline constexpr int kWaterModelVersion = 1;

/// A model file that is missing, unreadable, truncated, corrupt or of another kind; the message names the file.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where a model came from (written to the file, informational: the per-frame settings come from the config).
struct TrainingSummary {
  int images = 0;              ///< training images
  int free_examples = 0;       ///< superpixels used as free examples
  int obstacle_examples = 0;   ///< superpixels used as obstacle examples
  int ignored_examples = 0;    ///< mixed superpixels left out
  double true_free_rate = 0.0;      ///< share of free examples the threshold classifies free
  double true_obstacle_rate = 0.0;  ///< share of obstacle examples classified obstacle (0 if there are none)
  double balanced_accuracy = 0.0;   ///< mean of the two rates (the true-free rate if there are no obstacles)
  std::string slic_algorithm;  ///< SLIC settings of the training run
  int region_size_px = 0;
  double slic_scale = 1.0;
  int width_px = 0;            ///< working size of the training run
  int height_px = 0;
};

struct WaterModel {
  std::vector<cv::Vec3d> prototypes;  ///< free-water prototypes c_k in (w_L L, a, b), CIE Lab units
  double lightness_weight = 1.0;      ///< w_L the prototypes were computed with
  double ssd_threshold = 0.0;         ///< tau: free if min_k ||f - c_k||^2 <= tau, in (CIE Lab units)^2
  TrainingSummary training;

  /// min_k ||f - c_k||^2 (squared colour distance to the nearest prototype); +inf without prototypes.
  double nearest_ssd(const cv::Vec3d& feature) const;
  bool is_free(const cv::Vec3d& feature) const { return nearest_ssd(feature) <= ssd_threshold; }
  /// Throws ModelError (prefixed with `where`) if empty, non-finite or out of range.
  void validate(const std::string& where) const;
};

/// The model file's text (OpenCV FileStorage YAML); throws ModelError for an invalid model.
std::string model_to_yaml(const WaterModel& model);
/// Writes the model; throws ModelError naming the path if it cannot be written.
void save_model(const WaterModel& model, const std::string& path);
/// Reads a model written by save_model. Throws ModelError naming the path and what was expected for a
/// missing file, a file that does not parse (truncated or corrupt), another `kind`, another `version`,
/// missing or malformed fields, or a file that lacks the end marker (truncated).
WaterModel load_model(const std::string& path);
/// The same from the text of a model file; `source` names it in messages. The prototype matrix is checked
/// against its data before it is allocated.
WaterModel parse_model(const std::string& text, const std::string& source);

}  // namespace tidewatch::baseline
