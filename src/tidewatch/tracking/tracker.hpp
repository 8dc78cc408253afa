#pragma once
// Obstacle tracker of paper 002, section 3.3: Hungarian assignment with the cost of Eq. 1 (centre
// distance + depth-fingerprint Hellinger distance), and the four-stage lifecycle
//   1. detections are assigned to tracked objects;
//   2. remaining detections are assigned to potential objects, whose counter is incremented;
//   3. new potential objects are created from the remaining detections;
//   4. the lost counter of unassigned tracked objects is incremented, unmatched potentials are removed.
// Additions (switchable): constant-velocity Kalman prediction and ego-motion (IMU yaw) compensation.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <opencv2/core.hpp>

#include "tidewatch/tracking/assignment.hpp"
#include "tidewatch/tracking/config.hpp"
#include "tidewatch/tracking/detection.hpp"
#include "tidewatch/tracking/fingerprint.hpp"
#include "tidewatch/tracking/kalman.hpp"

namespace tidewatch::tracking {

enum class TrackState {
  Potential,  ///< seen on fewer than promote_after consecutive frames (paper: "potential object")
  Tracked,    ///< confirmed and detected in this frame
  Lost,       ///< confirmed, not detected in this frame; `misses` counts the consecutive misses
};
std::string to_string(TrackState state);

/// One object as reported after a tracker step.
struct Track {
  int id = 0;                       ///< unique within one Tracker instance, never reused, from 1
  TrackState state = TrackState::Potential;
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();  ///< current (filtered / predicted) centre
  Eigen::Vector3d min_m = Eigen::Vector3d::Zero();     ///< cuboid of the last detection, moved with the centre
  Eigen::Vector3d max_m = Eigen::Vector3d::Zero();
  double range_m = 0.0;             ///< range of the last assigned detection
  cv::Rect2d box_px;                ///< image box of the last assigned detection
  DepthFingerprint fingerprint;     ///< fingerprint of the last assigned detection
  bool has_velocity = false;        ///< true when the Kalman filter is enabled
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();  ///< (vx, 0, vz) when has_velocity
  int age_frames = 0;               ///< frames since creation, including the current one
  int hits = 0;                     ///< frames with an assigned detection (consecutive while Potential)
  int misses = 0;                   ///< consecutive frames without a detection (the lost counter)
  int detection_index = -1;         ///< index of the detection assigned in this frame, or -1
};

/// One frame of input.
struct FrameInput {
  std::vector<Detection> detections;
  std::optional<double> timestamp_s;  ///< for the Kalman time step; else kalman.frame_dt_s
  /// Vessel heading, rad, positive when turning right (clockwise seen from above, like a compass).
  std::optional<double> yaw_rad;
};

struct TrackerStepResult {
  int frame_index = 0;                   ///< 0-based count of steps of this tracker
  std::vector<Track> tracks;             ///< all live objects after the step (tracked, lost, potential), by id
  std::vector<int> detection_track_ids;  ///< per input detection: id of the object it now belongs to
  // Diagnostics, one per lifecycle stage.
  int assigned_to_tracked = 0;           ///< stage 1
  int assigned_to_potential = 0;         ///< stage 2
  int promoted = 0;                      ///< potentials that reached promote_after in stages 2-3
  int created_potential = 0;             ///< stage 3
  std::vector<int> dropped_ids;          ///< stage 4: tracked objects removed (lost counter reached drop_after)
  std::vector<int> removed_potential_ids;  ///< stage 4: unmatched potentials removed
  double dt_s = 0.0;                     ///< time step used for the Kalman prediction
  double yaw_change_rad = 0.0;           ///< rotation applied by ego-motion compensation (0 when off)

  /// Tracks in state Tracked (confirmed and detected now): what an evaluation reports by default.
  std::vector<Track> confirmed(bool include_lost = false) const;
};

/// Eq. 1 with the gates of section 4.1: alpha * |a_c - b_c| + (1 - alpha) * H(a_h, b_h), or
/// CostMatrix::kForbidden when |a_c - b_c| > gate_distance_m or (alpha < 1 and H > gate_hellinger).
double association_cost(const Eigen::Vector3d& track_centre_m, const DepthFingerprint& track_fingerprint,
                        const Eigen::Vector3d& detection_centre_m, const DepthFingerprint& detection_fingerprint,
                        const AssociationOptions& options);

class Tracker {
 public:
  /// Throws ConfigError for an invalid config.
  explicit Tracker(TrackerConfig config);

  TrackerStepResult step(const FrameInput& frame);
  TrackerStepResult step(const std::vector<Detection>& detections);

  const TrackerConfig& config() const { return config_; }
  int next_id() const { return next_id_; }

 private:
  struct Object {
    Track track;
    std::optional<ConstantVelocityKalman> kalman;
    Eigen::Vector3d min_offset_m = Eigen::Vector3d::Zero();  ///< min_m - centre of the last detection
    Eigen::Vector3d max_offset_m = Eigen::Vector3d::Zero();
    std::vector<double> sqrt_bins;                            ///< sqrt of the fingerprint bins, for Eq. 2
  };
  struct Prepared {
    const Detection* detection;
    DepthFingerprint fingerprint;
    std::vector<double> sqrt_bins;
  };

  // The steps of step(), in order.
  static void check_detections(const std::vector<Detection>& detections);
  double advance_time(const std::optional<double>& timestamp_s);         ///< the Kalman time step
  double compensate_ego_motion(const std::optional<double>& yaw_rad);   ///< the rotation applied
  void predict(double dt_s);
  std::vector<Prepared> prepare(const std::vector<Detection>& detections) const;
  /// Optimal assignment of the unused detections to `objects`; assigned ones update their object and are
  /// marked used. Returns per object whether it was matched; adds the matches to *assigned.
  std::vector<char> associate_and_update(std::vector<Object>& objects, const std::vector<Prepared>& detections,
                                         std::vector<char>& used, int* assigned) const;
  std::vector<Object> birth(const std::vector<Prepared>& detections, std::vector<char>& used, int* created);
  void retire(const std::vector<char>& tracked_matched, const std::vector<char>& potential_matched,
              std::vector<Object> created, TrackerStepResult& out);
  void report(std::size_t detections, TrackerStepResult& out) const;

  CostMatrix costs(const std::vector<Object>& objects, const std::vector<Prepared>& detections,
                   const std::vector<int>& detection_indices) const;
  void assign_detection(Object& object, const Prepared& detection, int detection_index, bool update_filter) const;
  Object new_object(const Prepared& detection, int detection_index);
  void rotate_objects(double angle_rad);

  TrackerConfig config_;
  std::unique_ptr<AssignmentSolver> solver_;
  std::vector<Object> tracked_;    ///< Tracked and Lost
  std::vector<Object> potential_;  ///< Potential
  int next_id_ = 1;
  int frame_index_ = 0;
  std::optional<double> last_timestamp_s_;
  std::optional<double> last_yaw_rad_;
};

}  // namespace tidewatch::tracking
