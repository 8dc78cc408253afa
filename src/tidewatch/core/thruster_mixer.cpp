#include "tidewatch/core/thruster_mixer.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace tidewatch {

void ThrusterOptions::describe(ParamList& list) {
  list.add("allocation", &allocation, -10.0, 10.0, 3, 3 * 16, "1",
           "row-major thrusters x [u_s, u_y, u_h] mixing matrix (the thruster geometry)");
  list.add("pwm_min_us", &pwm_min_us, 500, 2500, "us", "ESC pulse at full reverse");
  list.add("pwm_neutral_us", &pwm_neutral_us, 500, 2500, "us", "ESC pulse at rest");
  list.add("pwm_max_us", &pwm_max_us, 500, 2500, "us", "ESC pulse at full forward");
}

void ThrusterOptions::validate() const {
  if (allocation.empty() || allocation.size() % 3 != 0) {
    throw ConfigError("thrusters.allocation: " + std::to_string(allocation.size()) +
                      " numbers; expected a non-empty multiple of 3 (one row [u_s, u_y, u_h] per thruster)");
  }
  if (!(pwm_min_us < pwm_neutral_us && pwm_neutral_us < pwm_max_us)) {
    throw ConfigError("thrusters: expected pwm_min_us < pwm_neutral_us < pwm_max_us, got " +
                      std::to_string(pwm_min_us) + ", " + std::to_string(pwm_neutral_us) + ", " +
                      std::to_string(pwm_max_us));
  }
}

ThrusterMixer::ThrusterMixer(const ThrusterOptions& options)
    : options_(options), rows_(options.allocation.size() / 3) {}

int ThrusterMixer::pulse_width_us(double thrust) const {
  const double t = std::clamp(std::isfinite(thrust) ? thrust : 0.0, -1.0, 1.0);
  const double span = t >= 0 ? options_.pwm_max_us - options_.pwm_neutral_us
                             : options_.pwm_neutral_us - options_.pwm_min_us;
  return static_cast<int>(std::lround(options_.pwm_neutral_us + t * span));
}

ThrusterCommand ThrusterMixer::mix(const Setpoints& u) const {
  ThrusterCommand out;
  out.thrust.resize(rows_);
  const double in[3] = {std::isfinite(u.surge) ? u.surge : 0.0, std::isfinite(u.yaw) ? u.yaw : 0.0,
                        std::isfinite(u.heave) ? u.heave : 0.0};
  double peak = 0.0;
  for (std::size_t i = 0; i < rows_; ++i) {
    double t = 0.0;
    for (std::size_t j = 0; j < 3; ++j) t += options_.allocation[3 * i + j] * in[j];
    out.thrust[i] = t;
    peak = std::max(peak, std::abs(t));
  }
  if (peak > 1.0) {
    out.saturated = true;
    for (double& t : out.thrust) t /= peak;
  }
  out.pwm_us.reserve(rows_);
  for (double t : out.thrust) out.pwm_us.push_back(pulse_width_us(t));
  return out;
}

ThrusterCommand ThrusterMixer::neutral() const {
  ThrusterCommand out;
  out.thrust.assign(rows_, 0.0);
  out.pwm_us.assign(rows_, options_.pwm_neutral_us);
  return out;
}

}  // namespace tidewatch
