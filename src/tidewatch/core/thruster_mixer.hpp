#pragma once
// Mixing of setpoints (u_s, u_y, u_h) into per-thruster commands and ESC pulse widths (paper 000,
// section II-C). Shared by the pipelines that steer and by the simulated vehicle, whose thrusters are
// mixed the same way an ArduSub vehicle mixes its pilot input.
#include <cstddef>
#include <vector>

#include "tidewatch/core/control_types.hpp"
#include "tidewatch/core/params.hpp"

namespace tidewatch {

struct ThrusterOptions {
  /// Allocation matrix, row-major, one row per thruster, columns [u_s, u_y, u_h].
  /// Default: OpenROV-like: left = u_s + u_y, right = u_s - u_y, vertical = u_h.
  std::vector<double> allocation = {1, 1, 0, 1, -1, 0, 0, 0, 1};
  int pwm_min_us = 1100;     ///< ESC pulse at full reverse
  int pwm_neutral_us = 1500; ///< ESC pulse at rest
  int pwm_max_us = 1900;     ///< ESC pulse at full forward

  /// The keys, to be listed under the prefix `thrusters`.
  void describe(ParamList& list);
  /// Cross-field checks; throws ConfigError naming the keys (as `thrusters.*`).
  void validate() const;
};

/// Mixes setpoints into thrusters with the allocation matrix.
/// Saturation scales all thrusters by the same factor, so the ratio of surge to yaw (the direction
/// of travel) is kept; each thrust then maps linearly to [min, neutral] or [neutral, max] microseconds.
class ThrusterMixer {
 public:
  explicit ThrusterMixer(const ThrusterOptions& options);
  ThrusterCommand mix(const Setpoints& u) const;
  ThrusterCommand neutral() const;
  std::size_t thruster_count() const { return rows_; }
  int pulse_width_us(double thrust) const;

 private:
  ThrusterOptions options_;
  std::size_t rows_;
};

}  // namespace tidewatch
