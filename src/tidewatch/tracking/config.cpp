#include "tidewatch/tracking/config.hpp"

#include <stdexcept>

namespace tidewatch::tracking {

void TrackerConfig::describe(ParamList& list) {
  {
    ScopedPrefix s(list, "association");
    list.add("alpha", &association.alpha, 0.0, 1.0, "1",
             "alpha of Eq. 1: weight of the centre distance vs. the fingerprint Hellinger distance; 1 = plain Munkres");
    list.add("gate_distance_m", &association.gate_distance_m, 1e-3, 100.0, "m",
             "pairs with centres farther apart are not assignable (paper 1 m)");
    list.add("gate_hellinger", &association.gate_hellinger, 0.0, 1.0, "1",
             "pairs with a larger Hellinger distance (Eq. 2) are not assignable (paper 0.2); off when alpha = 1");
  }
  list.add("promote_after", &promote_after, 1, 1000, "frames",
           "N of section 3.3: potential -> tracked on the N-th consecutive detection (paper 5)");
  list.add("drop_after", &drop_after, 1, 1000, "frames",
           "tracked object removed when its lost counter reaches this many consecutive misses (paper 5)");
  list.add("solver", &solver, {"hungarian", "greedy"}, "assignment: optimal Hungarian (paper) or greedy");
  {
    ScopedPrefix s(list, "fingerprint");
    list.add("bin_width_m", &fingerprint.bin_width_m, 1e-3, 10.0, "m", "depth fingerprint bin width (section 3.4)");
    list.add("range_m", &fingerprint.range_m, 1e-3, 100.0, "m",
             "depth fingerprint half-width: relative depths in [-range, range] are binned");
    list.add("clamp_outside", &fingerprint.clamp_outside,
             "relative depths beyond +-range go to the edge bins (true) or are ignored (false)");
  }
  {
    ScopedPrefix s(list, "kalman");
    list.add("enabled", &kalman.enabled, "constant-velocity Kalman prediction of each track (not in the paper)");
    list.add("frame_dt_s", &kalman.frame_dt_s, 1e-4, 10.0, "s", "frame period when frames carry no timestamp");
    list.add("accel_noise_mps2", &kalman.accel_noise_mps2, 1e-6, 100.0, "m/s^2", "process noise: white acceleration std");
    list.add("measurement_noise_m", &kalman.measurement_noise_m, 1e-6, 100.0, "m", "std of a detection centre in X and Z");
    list.add("initial_velocity_std_mps", &kalman.initial_velocity_std_mps, 1e-6, 100.0, "m/s",
             "prior std of a new track's velocity");
  }
  {
    ScopedPrefix s(list, "ego_motion");
    list.add("enabled", &ego_motion.enabled,
             "rotate track positions by -(IMU yaw change) about the vertical axis before association (not in the paper)");
  }
}

void TrackerConfig::validate() const {
  if (!(association.alpha >= 0.0 && association.alpha <= 1.0)) {
    throw ConfigError("association.alpha = " + std::to_string(association.alpha) + ": expected in [0, 1]");
  }
  if (!(association.gate_distance_m > 0.0)) {
    throw ConfigError("association.gate_distance_m = " + std::to_string(association.gate_distance_m) + ": expected > 0");
  }
  if (!(association.gate_hellinger >= 0.0 && association.gate_hellinger <= 1.0)) {
    throw ConfigError("association.gate_hellinger = " + std::to_string(association.gate_hellinger) +
                      ": expected in [0, 1]");
  }
  if (promote_after < 1) throw ConfigError("promote_after = " + std::to_string(promote_after) + ": expected >= 1");
  if (drop_after < 1) throw ConfigError("drop_after = " + std::to_string(drop_after) + ": expected >= 1");
  if (solver != "hungarian" && solver != "greedy") {
    throw ConfigError("solver = '" + solver + "': expected 'hungarian' or 'greedy'");
  }
  try {
    fingerprint.validate();
  } catch (const std::invalid_argument& e) {
    throw ConfigError(e.what());
  }
  if (!(kalman.frame_dt_s > 0.0 && kalman.accel_noise_mps2 > 0.0 && kalman.measurement_noise_m > 0.0 &&
        kalman.initial_velocity_std_mps > 0.0)) {
    throw ConfigError("kalman: frame_dt_s, accel_noise_mps2, measurement_noise_m and initial_velocity_std_mps must be > 0");
  }
}

}  // namespace tidewatch::tracking
