#pragma once
// Writes a rendered maritime sequence in the MODD2 layout so the real-data readers read it:
//   DIR/framesRectified/%08dL.<ext>, %08dR.<ext>   (ext from output.image_format)
//   DIR/calibration.yaml                           (ideal: D = 0, R = I, T = [-B, 0, 0])
//   DIR/imu/%08d.txt                               ("roll pitch yaw" in output.imu_units)
//   DIR/ground_truth/%08d.json                     (MaritimeFrameTruth)
//   DIR/sim_config.yaml                            (the parameters used, for reproduction)
#include <functional>
#include <string>

#include "tidewatch/sim/maritime_config.hpp"

namespace tidewatch::sim {

struct MaritimeWriteResult {
  int frames_written = 0;
  int obstacle_boxes = 0;     ///< ground-truth boxes over all frames
  int distractor_boxes = 0;   ///< reflection + glint boxes over all frames
  double render_seconds = 0;  ///< time spent rendering (without encoding / writing)
};

/// Renders frames [0, frames) into `dir` (which must exist). `progress(done)` is called after each
/// frame when set. Throws std::runtime_error naming the file when a write fails.
MaritimeWriteResult write_maritime_sequence(const std::string& dir, const MaritimeSimConfig& config, int frames,
                                            const std::function<void(int)>& progress = {});

}  // namespace tidewatch::sim
