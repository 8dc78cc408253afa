#include "tidewatch/sim/rov_dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace tidewatch::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

double wrap_angle(double a) {
  if (!std::isfinite(a)) return 0.0;
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

void require_positive(double v, const char* key) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw ConfigError(std::string(key) + " = " + std::to_string(v) + ": expected a positive finite number");
  }
}
void require_non_negative(double v, const char* key) {
  if (!(v >= 0.0) || !std::isfinite(v)) {
    throw ConfigError(std::string(key) + " = " + std::to_string(v) + ": expected a finite number >= 0");
  }
}

/// Body velocities and pose as one vector for RK4: u, v, w, r, x, y, z, yaw.
struct Vec8 {
  double a[8];
};

Vec8 pack(const RovState& s) {
  return Vec8{{s.surge_mps, s.sway_mps, s.heave_mps, s.yaw_rate_radps, s.x_m, s.y_m, s.z_m, s.yaw_rad}};
}

Vec8 axpy(const Vec8& x, double h, const Vec8& k) {
  Vec8 out;
  for (int i = 0; i < 8; ++i) out.a[i] = x.a[i] + h * k.a[i];
  return out;
}

Vec8 derivative(const Vec8& s, const BodyForces& f, const RovParams& p) {
  const double u = s.a[0], v = s.a[1], w = s.a[2], r = s.a[3], yaw = s.a[7];
  const double m_u = p.mass_kg + p.added_mass_surge_kg;
  const double m_v = p.mass_kg + p.added_mass_sway_kg;
  const double m_w = p.mass_kg + p.added_mass_heave_kg;
  const double i_r = p.yaw_inertia_kg_m2 + p.added_yaw_inertia_kg_m2;
  Vec8 d;
  d.a[0] = (f.surge_n + m_v * v * r - p.linear_drag_surge_n_s_per_m * u -
            p.quadratic_drag_surge_n_s2_per_m2 * u * std::abs(u)) / m_u;
  d.a[1] = (-m_u * u * r - p.linear_drag_sway_n_s_per_m * v - p.quadratic_drag_sway_n_s2_per_m2 * v * std::abs(v)) /
           m_v;
  d.a[2] = (f.heave_n + p.net_buoyancy_n - p.linear_drag_heave_n_s_per_m * w -
            p.quadratic_drag_heave_n_s2_per_m2 * w * std::abs(w)) / m_w;
  d.a[3] = (f.yaw_n_m - (p.added_mass_sway_kg - p.added_mass_surge_kg) * u * v - p.linear_drag_yaw_n_m_s * r -
            p.quadratic_drag_yaw_n_m_s2 * r * std::abs(r)) / i_r;
  d.a[4] = u * std::cos(yaw) - v * std::sin(yaw);
  d.a[5] = u * std::sin(yaw) + v * std::cos(yaw);
  d.a[6] = w;
  d.a[7] = r;
  return d;
}

}  // namespace

void RovParams::describe(ParamList& list) {
  list.add("mass_kg", &mass_kg, 0.1, 1000.0, "kg", "m, vehicle mass (neutrally buoyant)");
  list.add("added_mass_surge_kg", &added_mass_surge_kg, 0.0, 1000.0, "kg", "X_u', added mass in surge");
  list.add("added_mass_sway_kg", &added_mass_sway_kg, 0.0, 1000.0, "kg", "Y_v', added mass in sway");
  list.add("added_mass_heave_kg", &added_mass_heave_kg, 0.0, 1000.0, "kg", "Z_w', added mass in heave");
  list.add("yaw_inertia_kg_m2", &yaw_inertia_kg_m2, 1e-4, 100.0, "kg m^2", "I_z, moment of inertia about z");
  list.add("added_yaw_inertia_kg_m2", &added_yaw_inertia_kg_m2, 0.0, 100.0, "kg m^2", "N_r', added inertia in yaw");
  list.add("linear_drag_surge_n_s_per_m", &linear_drag_surge_n_s_per_m, 0.0, 1000.0, "N s/m", "d1_u, linear surge drag");
  list.add("quadratic_drag_surge_n_s2_per_m2", &quadratic_drag_surge_n_s2_per_m2, 0.0, 1000.0, "N s^2/m^2",
           "d2_u, quadratic surge drag");
  list.add("linear_drag_sway_n_s_per_m", &linear_drag_sway_n_s_per_m, 0.0, 1000.0, "N s/m", "d1_v, linear sway drag");
  list.add("quadratic_drag_sway_n_s2_per_m2", &quadratic_drag_sway_n_s2_per_m2, 0.0, 1000.0, "N s^2/m^2",
           "d2_v, quadratic sway drag");
  list.add("linear_drag_heave_n_s_per_m", &linear_drag_heave_n_s_per_m, 0.0, 1000.0, "N s/m", "d1_w, linear heave drag");
  list.add("quadratic_drag_heave_n_s2_per_m2", &quadratic_drag_heave_n_s2_per_m2, 0.0, 1000.0, "N s^2/m^2",
           "d2_w, quadratic heave drag");
  list.add("linear_drag_yaw_n_m_s", &linear_drag_yaw_n_m_s, 0.0, 100.0, "N m s/rad", "d1_r, linear yaw drag");
  list.add("quadratic_drag_yaw_n_m_s2", &quadratic_drag_yaw_n_m_s2, 0.0, 100.0, "N m s^2/rad^2",
           "d2_r, quadratic yaw drag");
  list.add("max_forward_thrust_n", &max_forward_thrust_n, 0.0, 1000.0, "N", "thrust of one thruster at command +1");
  list.add("max_reverse_thrust_n", &max_reverse_thrust_n, 0.0, 1000.0, "N", "thrust of one thruster at command -1");
  list.add("yaw_arm_m", &yaw_arm_m, 0.0, 5.0, "m", "lateral offset of the horizontal thrusters (yaw lever)");
  list.add("net_buoyancy_n", &net_buoyancy_n, -1000.0, 1000.0, "N", "B, buoyancy minus weight, > 0 floats up");
  list.add("surface_z_m", &surface_z_m, -1000.0, 1000.0, "m", "world z of the water surface");
  list.add("step_s", &step_s, 1e-4, 0.1, "s", "fixed integration step (RK4)");
}

void RovParams::validate() const {
  require_positive(mass_kg, "dynamics.mass_kg");
  require_positive(yaw_inertia_kg_m2, "dynamics.yaw_inertia_kg_m2");
  require_positive(step_s, "dynamics.step_s");
  require_non_negative(added_mass_surge_kg, "dynamics.added_mass_surge_kg");
  require_non_negative(added_mass_sway_kg, "dynamics.added_mass_sway_kg");
  require_non_negative(added_mass_heave_kg, "dynamics.added_mass_heave_kg");
  require_non_negative(added_yaw_inertia_kg_m2, "dynamics.added_yaw_inertia_kg_m2");
  require_non_negative(linear_drag_surge_n_s_per_m, "dynamics.linear_drag_surge_n_s_per_m");
  require_non_negative(quadratic_drag_surge_n_s2_per_m2, "dynamics.quadratic_drag_surge_n_s2_per_m2");
  require_non_negative(linear_drag_sway_n_s_per_m, "dynamics.linear_drag_sway_n_s_per_m");
  require_non_negative(quadratic_drag_sway_n_s2_per_m2, "dynamics.quadratic_drag_sway_n_s2_per_m2");
  require_non_negative(linear_drag_heave_n_s_per_m, "dynamics.linear_drag_heave_n_s_per_m");
  require_non_negative(quadratic_drag_heave_n_s2_per_m2, "dynamics.quadratic_drag_heave_n_s2_per_m2");
  require_non_negative(linear_drag_yaw_n_m_s, "dynamics.linear_drag_yaw_n_m_s");
  require_non_negative(quadratic_drag_yaw_n_m_s2, "dynamics.quadratic_drag_yaw_n_m_s2");
  require_non_negative(max_forward_thrust_n, "dynamics.max_forward_thrust_n");
  require_non_negative(max_reverse_thrust_n, "dynamics.max_reverse_thrust_n");
  require_non_negative(yaw_arm_m, "dynamics.yaw_arm_m");
  if (!std::isfinite(net_buoyancy_n) || !std::isfinite(surface_z_m)) {
    throw ConfigError("dynamics.net_buoyancy_n / surface_z_m: expected finite numbers");
  }
}

RovDynamics::RovDynamics(const RovParams& params, std::vector<double> allocation, const RovState& initial)
    : params_(params), allocation_(std::move(allocation)), state_(initial) {
  params_.validate();
  if (allocation_.empty() || allocation_.size() % 3 != 0) {
    throw ConfigError("thrusters.allocation: " + std::to_string(allocation_.size()) +
                      " numbers; expected a non-empty multiple of 3 (one row [u_s, u_y, u_h] per thruster)");
  }
  thrust_.assign(allocation_.size() / 3, 0.0);
  state_.yaw_rad = wrap_angle(state_.yaw_rad);
}

BodyForces RovDynamics::forces(const std::vector<double>& thrust) const {
  BodyForces f;
  const std::size_t n = std::min(thrust.size(), thruster_count());
  for (std::size_t i = 0; i < n; ++i) {
    const double t = std::isfinite(thrust[i]) ? std::clamp(thrust[i], -1.0, 1.0) : 0.0;
    const double force = t >= 0.0 ? t * params_.max_forward_thrust_n : t * params_.max_reverse_thrust_n;
    f.surge_n += allocation_[3 * i + 0] * force;
    f.yaw_n_m -= allocation_[3 * i + 1] * params_.yaw_arm_m * force;  // a_y > 0 turns right = negative yaw
    f.heave_n += allocation_[3 * i + 2] * force;
  }
  return f;
}

void RovDynamics::set_thrust(const std::vector<double>& thrust) {
  if (thrust.size() != thruster_count()) {
    throw std::invalid_argument("RovDynamics::set_thrust: " + std::to_string(thrust.size()) + " commands for " +
                                std::to_string(thruster_count()) + " thrusters");
  }
  thrust_ = thrust;
  forces_ = forces(thrust_);
}

void RovDynamics::step() {
  const double h = params_.step_s;
  const Vec8 s0 = pack(state_);
  const Vec8 k1 = derivative(s0, forces_, params_);
  const Vec8 k2 = derivative(axpy(s0, h / 2, k1), forces_, params_);
  const Vec8 k3 = derivative(axpy(s0, h / 2, k2), forces_, params_);
  const Vec8 k4 = derivative(axpy(s0, h, k3), forces_, params_);
  Vec8 s1;
  for (int i = 0; i < 8; ++i) s1.a[i] = s0.a[i] + h / 6.0 * (k1.a[i] + 2.0 * k2.a[i] + 2.0 * k3.a[i] + k4.a[i]);
  state_.surge_mps = s1.a[0];
  state_.sway_mps = s1.a[1];
  state_.heave_mps = s1.a[2];
  state_.yaw_rate_radps = s1.a[3];
  state_.x_m = s1.a[4];
  state_.y_m = s1.a[5];
  state_.z_m = s1.a[6];
  state_.yaw_rad = wrap_angle(s1.a[7]);
  if (state_.z_m > params_.surface_z_m) {  // at the surface: cannot rise out of the water
    state_.z_m = params_.surface_z_m;
    state_.heave_mps = std::min(state_.heave_mps, 0.0);
  }
  ++steps_;
}

void RovDynamics::advance_to(double t_s) {
  // Half a step of slack, so that floating-point time never adds a spurious step.
  while (time_s() + 0.5 * params_.step_s <= t_s) step();
}

// ---- vehicle with pilot input -----------------------------------------------------------------

void SimulatedRovConfig::describe(ParamList& list) {
  {
    ScopedPrefix s(list, "dynamics");
    dynamics.describe(list);
  }
  {
    ScopedPrefix s(list, "thrusters");
    thrusters.describe(list);
  }
  list.add("failsafe_timeout_s", &failsafe_timeout_s, 0.05, 60.0, "s",
           "pilot-input failsafe: neutral thrust after this long without MANUAL_CONTROL (ArduSub FS_PILOT_TIMEOUT 3 s)");
  list.add("system_id", &system_id, 1, 255, "1", "this vehicle's MAVLink system id (SYSID_THISMAV)");
}

void SimulatedRovConfig::validate() const {
  dynamics.validate();
  thrusters.validate();
  if (!(failsafe_timeout_s > 0.0) || !std::isfinite(failsafe_timeout_s)) {
    throw ConfigError("failsafe_timeout_s = " + std::to_string(failsafe_timeout_s) + ": expected a positive time");
  }
  if (system_id < 1 || system_id > 255) {
    throw ConfigError("system_id = " + std::to_string(system_id) + ": expected 1..255");
  }
}

SimulatedRov::SimulatedRov(const SimulatedRovConfig& config, const RovState& initial)
    : config_(config), mixer_(config.thrusters), dynamics_(config.dynamics, config.thrusters.allocation, initial) {
  config_.validate();
  command_ = mixer_.neutral();
}

void SimulatedRov::accept(const Setpoints& u) {
  setpoints_ = u;
  last_input_s_ = time_s();
  had_input_ = true;
  ++pilot_inputs_;
}

void SimulatedRov::on_manual_control(const link::ManualControl& m) {
  if (m.target != 0 && m.target != config_.system_id) return;
  accept(link::setpoints_from_manual_control(m));
}

void SimulatedRov::on_rc_override(const link::RcChannelsOverride& m) {
  if (m.target_system != 0 && m.target_system != config_.system_id) return;
  accept(link::setpoints_from_rc_override(m, config_.mapping));
}

bool SimulatedRov::on_frame(const link::Frame& frame) {
  const std::uint64_t before = pilot_inputs_;
  if (auto mc = link::decode<link::ManualControl>(frame)) on_manual_control(*mc);
  if (auto rc = link::decode<link::RcChannelsOverride>(frame)) on_rc_override(*rc);
  return pilot_inputs_ != before;
}

bool SimulatedRov::failsafe_active() const {
  return !had_input_ || time_s() - last_input_s_ > config_.failsafe_timeout_s;
}

void SimulatedRov::step() {
  const bool failsafe = failsafe_active();
  if (failsafe && !was_failsafe_) {
    ++failsafe_trips_;
    last_trip_s_ = time_s();
  }
  was_failsafe_ = failsafe;
  command_ = failsafe ? mixer_.neutral() : mixer_.mix(setpoints_);
  dynamics_.set_thrust(command_.thrust);
  dynamics_.step();
}

void SimulatedRov::advance_to(double t_s) {
  const double h = config_.dynamics.step_s;
  while (time_s() + 0.5 * h <= t_s) step();
}

}  // namespace tidewatch::sim
