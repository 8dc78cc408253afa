#include "tidewatch/baseline/config.hpp"

namespace tidewatch::baseline {

void SuperpixelConfig::describe(ParamList& list) {
  {
    ScopedPrefix s(list, "frame");
    list.add("width_px", &frame.width_px, 64, 4096, "px", "working width; input frames are resized to it");
    list.add("height_px", &frame.height_px, 36, 4096, "px", "working height");
  }
  {
    ScopedPrefix s(list, "slic");
    list.add("algorithm", &slic.algorithm, {"SLIC", "SLICO", "MSLIC"}, "OpenCV ximgproc SLIC variant ([13])");
    list.add("scale", &slic.scale, 0.1, 1.0, "1", "share of the working size SLIC runs on ([12]: low resolution)");
    list.add("presmooth_px", &slic.presmooth_px, 0, 15, "px", "Gaussian kernel before Lab/SLIC, odd; 0 = off");
    list.add("region_size_px", &slic.region_size_px, 4, 200, "px", "average superpixel side S in the SLIC image");
    list.add("ruler", &slic.ruler, 0.1, 100.0, "1", "SLIC compactness m (SLICO adapts it)");
    list.add("iterations", &slic.iterations, 1, 50, "1", "SLIC iterations");
    list.add("min_element_size_percent", &slic.min_element_size_percent, 0, 100, "%",
             "merge superpixels smaller than this share of the average; 0 = off");
  }
  {
    ScopedPrefix s(list, "features");
    list.add("lightness_weight", &features.lightness_weight, 0.0, 2.0, "1",
             "weight w_L on CIE L in the feature (w_L L, a, b)");
  }
  {
    ScopedPrefix s(list, "training");
    list.add("free_share_min", &training.free_share_min, 0.5, 1.0, "1", "free example if this share is free");
    list.add("obstacle_share_max", &training.obstacle_share_max, 0.0, 0.5, "1",
             "obstacle example if at most this share is free");
    list.add("prototypes", &training.prototypes, 1, 64, "1", "k free-water prototypes (k-means)");
    list.add("kmeans_iterations", &training.kmeans_iterations, 1, 1000, "1", "Lloyd iterations at most");
    list.add("seed", &training.seed, 0, 2147483647, "1", "seed of the k-means++ initialisation");
  }
  {
    ScopedPrefix s(list, "classify");
    list.add("ssd_threshold_scale", &classify.ssd_threshold_scale, 0.1, 10.0, "1",
             "multiplies the trained SSD threshold tau: free if SSD <= tau * scale");
  }
  {
    ScopedPrefix s(list, "escape");
    list.add("radius_px", &escape.radius_px, 1.0, 200.0, "px", "safety circle radius r at 640 px width");
    list.add("region", &escape.region, {"largest", "all"},
             "centre of mass of connected free regions by area, or of all free pixels");
    list.add("max_candidates", &escape.max_candidates, 1, 64, "1", "regions tried in area order");
    list.add("require_circle_free", &escape.require_circle_free,
             "the circle of radius r at the centre of mass must lie in free pixels");
    list.add("surge_error", &escape.surge_error, 0.0, 10.0, "D", "e_x of Eq. 8 for a valid escape (no depth map)");
  }
}

void SuperpixelConfig::validate() const {
  if (training.obstacle_share_max >= training.free_share_min) {
    throw ConfigError("training: expected obstacle_share_max < free_share_min, got " +
                      std::to_string(training.obstacle_share_max) + " and " + std::to_string(training.free_share_min));
  }
  if (slic.presmooth_px != 0 && slic.presmooth_px % 2 == 0) {
    throw ConfigError("slic.presmooth_px = " + std::to_string(slic.presmooth_px) + ": expected 0 (off) or odd");
  }
  const int slic_w = static_cast<int>(frame.width_px * slic.scale);
  const int slic_h = static_cast<int>(frame.height_px * slic.scale);
  if (slic_w < 2 * slic.region_size_px || slic_h < 2 * slic.region_size_px) {
    throw ConfigError("slic.region_size_px = " + std::to_string(slic.region_size_px) + ": expected at most half of the " +
                      std::to_string(slic_w) + "x" + std::to_string(slic_h) +
                      " SLIC image (frame size times slic.scale)");
  }
}

double scaled_radius_px(const SuperpixelConfig& config, int width_px) {
  return config.escape.radius_px * static_cast<double>(width_px) / kReferenceWidthPx;
}

}  // namespace tidewatch::baseline
