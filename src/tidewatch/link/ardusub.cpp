#include "tidewatch/link/ardusub.hpp"

#include <algorithm>
#include <cmath>

namespace tidewatch::link {

namespace {

std::int16_t scaled_axis(double unit, double scale, double offset, double lo, double hi) {
  const double v = std::clamp(std::round(offset + scale * unit), lo, hi);
  return static_cast<std::int16_t>(v);
}

std::uint16_t rc_pulse(double unit, const ArduSubMapping& mapping) {
  const double lo = mapping.rc_neutral_us - mapping.rc_span_us;
  const double hi = mapping.rc_neutral_us + mapping.rc_span_us;
  const double v = std::clamp(std::round(mapping.rc_neutral_us + mapping.rc_span_us * unit), lo, hi);
  return static_cast<std::uint16_t>(v);
}

double axis_unit(std::int16_t v, double offset, double scale) {
  if (v == ManualControl::kInvalidAxis) return 0.0;
  return clamp_unit((v - offset) / scale);
}

double rc_unit(std::uint16_t pulse, const ArduSubMapping& mapping) {
  if (pulse == 0 || pulse >= UINT16_MAX - 1 || mapping.rc_span_us <= 0) return 0.0;  // ignore / release
  return clamp_unit((static_cast<double>(pulse) - mapping.rc_neutral_us) / mapping.rc_span_us);
}

}  // namespace

double clamp_unit(double v) { return std::isfinite(v) ? std::clamp(v, -1.0, 1.0) : 0.0; }

ManualControl manual_control_from_setpoints(const Setpoints& u, const ArduSubMapping& mapping) {
  ManualControl m;
  m.target = mapping.target_system;
  m.x = scaled_axis(clamp_unit(u.surge), 1000.0, 0.0, -1000.0, 1000.0);
  m.y = 0;
  m.z = scaled_axis(clamp_unit(u.heave), 500.0, 500.0, 0.0, 1000.0);
  m.r = scaled_axis(clamp_unit(u.yaw), 1000.0, 0.0, -1000.0, 1000.0);
  return m;
}

ManualControl neutral_manual_control(const ArduSubMapping& mapping) {
  return manual_control_from_setpoints(Setpoints{}, mapping);
}

RcChannelsOverride rc_override_from_setpoints(const Setpoints& u, const ArduSubMapping& mapping) {
  RcChannelsOverride m;  // every channel "ignore" by default
  m.target_system = mapping.target_system;
  m.target_component = mapping.target_component;
  m.chan_raw[0] = rc_pulse(0.0, mapping);                 // 1 pitch
  m.chan_raw[1] = rc_pulse(0.0, mapping);                 // 2 roll
  m.chan_raw[2] = rc_pulse(clamp_unit(u.heave), mapping); // 3 throttle (vertical)
  m.chan_raw[3] = rc_pulse(clamp_unit(u.yaw), mapping);   // 4 yaw
  m.chan_raw[4] = rc_pulse(clamp_unit(u.surge), mapping); // 5 forward
  m.chan_raw[5] = rc_pulse(0.0, mapping);                 // 6 lateral
  return m;
}

RcChannelsOverride neutral_rc_override(const ArduSubMapping& mapping) {
  return rc_override_from_setpoints(Setpoints{}, mapping);
}

Setpoints setpoints_from_manual_control(const ManualControl& m) {
  Setpoints u;
  u.surge = axis_unit(m.x, 0.0, 1000.0);
  u.yaw = axis_unit(m.r, 0.0, 1000.0);
  u.heave = axis_unit(m.z, 500.0, 500.0);
  return u;
}

Setpoints setpoints_from_rc_override(const RcChannelsOverride& m, const ArduSubMapping& mapping) {
  Setpoints u;
  u.heave = rc_unit(m.chan_raw[2], mapping);
  u.yaw = rc_unit(m.chan_raw[3], mapping);
  u.surge = rc_unit(m.chan_raw[4], mapping);
  return u;
}

}  // namespace tidewatch::link
