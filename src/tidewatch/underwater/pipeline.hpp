#pragma once
// The monocular underwater obstacle-avoidance pipeline of paper 000, one frame at a time.
#include <opencv2/core.hpp>

#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "tidewatch/image/disk_erosion.hpp"
#include "tidewatch/image/gaussian_u8.hpp"
#include "tidewatch/image/lut_u8.hpp"
#include "tidewatch/image/median5_u8.hpp"
#include "tidewatch/image/min_filter.hpp"
#include "tidewatch/underwater/config.hpp"
#include "tidewatch/underwater/control.hpp"
#include "tidewatch/underwater/depth_filter.hpp"
#include "tidewatch/underwater/free_space.hpp"
#include "tidewatch/underwater/roi.hpp"
#include "tidewatch/underwater/udcp.hpp"

namespace tidewatch::underwater {

/// Wall-clock time of each stage of one frame, in milliseconds.
struct StageTimes {
  double resize_ms = 0;
  double dark_channel_ms = 0;   ///< Eq. 5 for the global light
  double global_light_ms = 0;
  double depth_ms = 0;          ///< Eq. 6-7: normalised code, patch minimum, LUT
  double filter_ms = 0;         ///< median, Gaussian
  double segmentation_ms = 0;   ///< threshold
  double erosion_ms = 0;        ///< disk erosion (obstacle inflation)
  double rois_ms = 0;           ///< connected regions, areas, mean depth
  double escape_ms = 0;         ///< ellipse fits, circle tests
  double control_ms = 0;        ///< Eq. 8-9, mixing
  double total_ms = 0;
};

/// One RoI tried for the escape direction, in the order tried.
struct EscapeAttempt {
  int roi_index = -1;                       ///< index into UnderwaterFrameResult::rois
  std::optional<cv::RotatedRect> ellipse;   ///< fitted ellipse (none if the fit failed)
  bool circle_inside = false;               ///< accepted
};

/// Everything a viewer needs about one frame. Images are at the working resolution.
struct UnderwaterFrameResult {
  int index = 0;
  double time_s = 0;
  /// false: the frame could not be used (empty, black, saturated, or without structure); control is neutral
  bool processed = false;
  std::string failure;           ///< why not processed
  ScaledSizes sizes{};
  cv::Mat bgr;                   ///< CV_8UC3 working-resolution input
  cv::Mat dark_channel;          ///< CV_8UC1 J^UDCP (Eq. 5)
  GlobalLight global_light;
  cv::Mat transmission;          ///< CV_32FC1 t_r before filtering (only with keep_transmission)
  // The next four are at the analysis grid: the working resolution unless frame.analysis_step > 1.
  cv::Mat depth;                 ///< CV_32FC1 relative depth D after median + Gaussian (or the guided filter)
  FreeSpaceLevel segmentation;   ///< the free-space threshold of this frame and its structure check
  cv::Mat free_mask;             ///< CV_8UC1 255 = free (N >= segmentation.threshold_N)
  cv::Mat safe_mask;             ///< free space eroded by the disk of radius r
  cv::Mat roi_labels;            ///< CV_32SC1 labels of safe_mask's regions
  std::vector<Roi> rois;         ///< area >= pi r^2, largest first; in working-resolution pixels
  std::vector<EscapeAttempt> attempts;
  int selected_roi = -1;         ///< index into rois of the accepted one, -1 if none
  std::optional<cv::RotatedRect> ellipse;  ///< the accepted RoI's ellipse
  ControlOutput control;         ///< escape point, errors, setpoints, thrusters
  StageTimes times;

  bool valid_escape() const { return control.source == EscapeSource::kRoi; }
  bool fallback() const { return control.source != EscapeSource::kRoi; }
};

struct PipelineRunOptions {
  bool keep_transmission = false;  ///< also fill UnderwaterFrameResult::transmission
};

/// Stateful per stream (the stable escape point remembers the previous valid one).
class UnderwaterPipeline {
 public:
  /// Throws ConfigError if the config is inconsistent.
  explicit UnderwaterPipeline(const UnderwaterConfig& config, PipelineRunOptions run = {});

  /// The per-frame API (a layer above, such as a pilot, builds on it): processes one BGR 8-bit frame of
  /// any size (resized to the working resolution). Never throws for bad image content: an empty, black or
  /// saturated frame, or one without structure (segmentation.min_contrast), yields processed = false,
  /// the reason in `failure`, and neutral thrust.
  UnderwaterFrameResult process(const cv::Mat& frame, int index = 0, double time_s = 0.0);

  /// Same, writing into `out` and reusing its images' memory when the sizes match (no allocation in
  /// a video loop). Images of `out` from the previous call are overwritten: clone what you keep.
  void process(const cv::Mat& frame, UnderwaterFrameResult& out, int index = 0, double time_s = 0.0);

  void reset() {
    controller_.reset();
    recent_global_light_.clear();
  }
  const UnderwaterConfig& config() const { return config_; }

 private:
  /// Scratch images reused from frame to frame.
  struct Workspace {
    cv::Mat gb, usable_dark, code, patch_code, coarse_code, coarse_guide, smooth_u8;
    image::MinFilterBuffers min_filter;
    DepthFilterBuffers depth_filter;
    image::DiskErosionBuffers erosion;
  };
  /// Step 9: the first RoI (by area, up to roi.max_candidates) whose escape point's circle lies in its
  /// fitted ellipse; fills r.attempts, r.selected_roi, r.ellipse and the RoI's escape_px, in
  /// working-resolution pixels.
  void select_escape(UnderwaterFrameResult& r) const;

  UnderwaterConfig config_;
  PipelineRunOptions run_;
  EscapeController controller_;
  Workspace ws_;
  std::deque<cv::Vec3f> recent_global_light_;  ///< udcp.global_light_hold_frames > 1 only
};

/// Why a frame cannot be used, or empty if it can: empty, wrong type, all black, all saturated.
std::string check_frame(const cv::Mat& bgr);

}  // namespace tidewatch::underwater
