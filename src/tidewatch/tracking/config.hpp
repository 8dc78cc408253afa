#pragma once
// Parameters of the obstacle tracker (paper 002, sections 3.3-3.4 and 4.1) plus two additions beyond the
// paper (Kalman prediction, ego-motion compensation), each switchable.
#include <string>

#include "tidewatch/core/params.hpp"
#include "tidewatch/tracking/fingerprint.hpp"
#include "tidewatch/tracking/kalman.hpp"

namespace tidewatch::tracking {

/// Eq. 1 and its gates.
struct AssociationOptions {
  /// alpha of Eq. 1, [0, 1]: weight of the Euclidean centre distance; 1 - alpha weighs the Hellinger
  /// distance of the depth fingerprints. 1 = plain Munkres (fingerprints unused, Hellinger gate off).
  /// Paper: 0.5.
  double alpha = 0.5;
  /// m, > 0: pairs whose centres are farther apart are not assignable (paper: 1 m).
  double gate_distance_m = 1.0;
  /// [0, 1]: pairs whose Hellinger distance is larger are not assignable (paper: 0.2). Off when alpha = 1.
  double gate_hellinger = 0.2;
};

struct EgoMotionOptions {
  /// Rotate track positions by -(yaw change) about the camera's vertical axis before association,
  /// using the yaw the frames carry (FrameInput::yaw_rad). Frames without yaw are not compensated.
  bool enabled = false;
};

struct TrackerConfig {
  AssociationOptions association;
  /// N of section 3.3, >= 1: a potential object becomes tracked on its N-th consecutive detection.
  int promote_after = 5;
  /// >= 1: a tracked object is removed when its lost counter reaches this many consecutive misses.
  int drop_after = 5;
  /// "hungarian" (optimal, the paper's Munkres) or "greedy" (for comparison).
  std::string solver = "hungarian";
  FingerprintOptions fingerprint;
  KalmanOptions kalman;
  EgoMotionOptions ego_motion;

  void describe(ParamList& list);
  /// Cross-field checks; throws ConfigError naming the field.
  void validate() const;
};

}  // namespace tidewatch::tracking
