#include "tidewatch/baseline/water_model.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "tidewatch/io/file_storage_guard.hpp"

namespace tidewatch::baseline {

namespace {

constexpr const char* kEndMarker = "end_of_model";
/// 100000 prototypes of 3 values: far more than training makes (k-means centres), bounded all the same.
constexpr std::size_t kMaxPrototypeValues = 300000;

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw ModelError("model file '" + path + "': " + what);
}

double read_double(const cv::FileNode& root, const char* key, const std::string& path) {
  const cv::FileNode n = root[key];
  if (n.empty() || !n.isReal()) {
    if (!n.empty() && n.isInt()) return static_cast<double>(static_cast<int>(n));
    fail(path, std::string("missing or non-numeric '") + key + "' (truncated or corrupt?)");
  }
  return static_cast<double>(n);
}

int read_int(const cv::FileNode& root, const char* key, const std::string& path) {
  const cv::FileNode n = root[key];
  if (n.empty() || !n.isInt()) fail(path, std::string("missing or non-integer '") + key + "' (truncated or corrupt?)");
  return static_cast<int>(n);
}

}  // namespace

double WaterModel::nearest_ssd(const cv::Vec3d& feature) const {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& c : prototypes) {
    const cv::Vec3d d = feature - c;
    best = std::min(best, d.dot(d));
  }
  return best;
}

void WaterModel::validate(const std::string& where) const {
  if (prototypes.empty()) throw ModelError(where + ": no prototypes (expected at least one)");
  for (const auto& c : prototypes) {
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(c[i]) || std::abs(c[i]) > 1000.0) {
        throw ModelError(where + ": prototype value " + std::to_string(c[i]) + " out of range (expected finite Lab)");
      }
    }
  }
  if (!std::isfinite(ssd_threshold) || ssd_threshold < 0.0) {
    throw ModelError(where + ": ssd_threshold = " + std::to_string(ssd_threshold) + " (expected finite, >= 0)");
  }
  if (!std::isfinite(lightness_weight) || lightness_weight < 0.0 || lightness_weight > 2.0) {
    throw ModelError(where + ": lightness_weight = " + std::to_string(lightness_weight) + " (expected [0, 2])");
  }
}

std::string model_to_yaml(const WaterModel& model) {
  model.validate("model to save");
  cv::Mat centres(static_cast<int>(model.prototypes.size()), 3, CV_64F);
  for (int k = 0; k < centres.rows; ++k) {
    for (int i = 0; i < 3; ++i) centres.at<double>(k, i) = model.prototypes[static_cast<std::size_t>(k)][i];
  }
  cv::FileStorage fs("model.yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  fs << "kind" << kWaterModelKind;
  fs << "version" << kWaterModelVersion;
  fs << "feature" << "lab_mean";
  fs << "lightness_weight" << model.lightness_weight;
  fs << "ssd_threshold" << model.ssd_threshold;
  fs << "prototypes" << centres;
  const TrainingSummary& t = model.training;
  fs << "training" << "{";
  fs << "images" << t.images << "free_examples" << t.free_examples << "obstacle_examples" << t.obstacle_examples
     << "ignored_examples" << t.ignored_examples << "true_free_rate" << t.true_free_rate << "true_obstacle_rate"
     << t.true_obstacle_rate << "balanced_accuracy" << t.balanced_accuracy << "slic_algorithm"
     << (t.slic_algorithm.empty() ? std::string("unknown") : t.slic_algorithm) << "region_size_px"
     << t.region_size_px << "slic_scale" << t.slic_scale << "width_px" << t.width_px << "height_px" << t.height_px;
  fs << "}";
  fs << kEndMarker << 1;
  return fs.releaseAndGetString();
}

void save_model(const WaterModel& model, const std::string& path) {
  model.validate("model to save as '" + path + "'");
  std::error_code ec;
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec)) {
    fail(path, "directory '" + parent.string() + "' does not exist");
  }
  std::string text;
  try {
    text = model_to_yaml(model);
  } catch (const cv::Exception& e) {
    fail(path, std::string("cannot write: ") + e.err);
  }
  std::ofstream out(path, std::ios::binary);
  if (!out) fail(path, "cannot open for writing");
  out << text;
  out.close();
  if (!out) fail(path, "cannot write (disk full?)");
}

WaterModel load_model(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail(path, "does not exist (expected a model from `tidewatch baseline train`)");
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, "is not a regular file");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  if (in) text << in.rdbuf();
  if (!in || in.bad()) fail(path, "cannot be read");
  return parse_model(text.str(), path);
}

WaterModel parse_model(const std::string& text, const std::string& path) {
  {
    // OpenCV reads YAML only with its "%YAML:1.0" first line; anything else is not a file save_model wrote.
    const std::string first = text.substr(0, text.find('\n'));
    if (text.empty()) fail(path, "is empty or unreadable (truncated?)");
    if (first.rfind("%YAML", 0) != 0) {
      fail(path, std::string("is not an OpenCV YAML file (first line '") + first.substr(0, 40) +
                     "', expected '%YAML:1.0'); expected a model of kind '" + kWaterModelKind +
                     "' written by `tidewatch baseline train`");
    }
  }
  std::string checked;
  try {
    checked = io::checked_file_storage_text(text);
  } catch (const std::invalid_argument& e) {
    fail(path, std::string("does not parse (truncated or corrupt?): ") + e.what());
  }
  WaterModel model;
  try {
    cv::FileStorage fs(checked, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) fail(path, "cannot be opened or parsed as YAML (truncated or corrupt?)");
    const cv::FileNode root = fs.root();
    const cv::FileNode kind = root["kind"];
    if (kind.empty() || !kind.isString()) {
      fail(path, std::string("no 'kind' key; expected kind: ") + kWaterModelKind + " (not a superpixel water model?)");
    }
    if (static_cast<std::string>(kind) != kWaterModelKind) {
      fail(path, "kind is '" + static_cast<std::string>(kind) + "', expected '" + kWaterModelKind + "'");
    }
    const int version = read_int(root, "version", path);
    if (version != kWaterModelVersion) {
      fail(path, "version " + std::to_string(version) + " is not supported (expected " +
                     std::to_string(kWaterModelVersion) + ")");
    }
    if (root[kEndMarker].empty()) fail(path, std::string("no '") + kEndMarker + "' marker: the file is truncated");
    model.lightness_weight = read_double(root, "lightness_weight", path);
    model.ssd_threshold = read_double(root, "ssd_threshold", path);
    cv::Mat centres;
    try {
      centres = io::read_file_storage_matrix(root["prototypes"], kMaxPrototypeValues);
    } catch (const std::invalid_argument& e) {
      fail(path, std::string("'prototypes' is not a k x 3 matrix: ") + e.what() + " (truncated or corrupt?)");
    }
    if (centres.empty() || centres.cols != 3 || centres.channels() != 1) {
      fail(path, "'prototypes' missing or not a k x 3 matrix (truncated or corrupt?)");
    }
    centres.convertTo(centres, CV_64F);
    for (int k = 0; k < centres.rows; ++k) {
      model.prototypes.emplace_back(centres.at<double>(k, 0), centres.at<double>(k, 1), centres.at<double>(k, 2));
    }
    const cv::FileNode t = root["training"];
    if (t.isMap()) {
      auto get_int = [&](const char* key, int& out) {
        if (t[key].isInt()) out = static_cast<int>(t[key]);
      };
      auto get_real = [&](const char* key, double& out) {
        if (t[key].isReal() || t[key].isInt()) out = static_cast<double>(t[key]);
      };
      TrainingSummary& s = model.training;
      get_int("images", s.images);
      get_int("free_examples", s.free_examples);
      get_int("obstacle_examples", s.obstacle_examples);
      get_int("ignored_examples", s.ignored_examples);
      get_real("true_free_rate", s.true_free_rate);
      get_real("true_obstacle_rate", s.true_obstacle_rate);
      get_real("balanced_accuracy", s.balanced_accuracy);
      if (t["slic_algorithm"].isString()) s.slic_algorithm = static_cast<std::string>(t["slic_algorithm"]);
      get_int("region_size_px", s.region_size_px);
      get_real("slic_scale", s.slic_scale);
      get_int("width_px", s.width_px);
      get_int("height_px", s.height_px);
    }
  } catch (const cv::Exception& e) {
    fail(path, std::string("does not parse (truncated or corrupt?): ") + e.err);
  } catch (const std::length_error& e) {  // OpenCV's parser on some malformed input
    fail(path, std::string("does not parse (truncated or corrupt?): ") + e.what());
  }
  model.validate("model file '" + path + "'");
  return model;
}

}  // namespace tidewatch::baseline
