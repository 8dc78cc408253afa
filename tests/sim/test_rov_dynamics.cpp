#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "tidewatch/link/ardusub.hpp"
#include "tidewatch/link/mavlink.hpp"
#include "tidewatch/link/udp.hpp"
#include "tidewatch/link/vehicle_link.hpp"
#include "tidewatch/sim/rov_dynamics.hpp"

namespace tidewatch::sim {
namespace {

const std::vector<double> kOpenRov = {1, 1, 0, 1, -1, 0, 0, 0, 1};  // left, right, vertical

// Closed forms of m dv/dt = F - d1 v - d2 v|v| (v >= 0, F >= 0).
double steady_speed(double force, double d1, double d2) {
  if (d2 == 0.0) return force / d1;
  return (-d1 + std::sqrt(d1 * d1 + 4.0 * d2 * force)) / (2.0 * d2);
}
// Coasting from v0 with F = 0: 1/v obeys a linear ODE, v(t) = 1 / ((1/v0 + d2/d1) e^{d1 t/m} - d2/d1).
double coast_speed(double v0, double mass, double d1, double d2, double t) {
  return 1.0 / ((1.0 / v0 + d2 / d1) * std::exp(d1 * t / mass) - d2 / d1);
}

struct SurgeCase {
  double d1, d2, max_thrust, command;
};
void PrintTo(const SurgeCase& c, std::ostream* os) {
  *os << "d1=" << c.d1 << " d2=" << c.d2 << " max_thrust=" << c.max_thrust << " command=" << c.command;
}

class SurgeSteadyState : public ::testing::TestWithParam<SurgeCase> {};

TEST_P(SurgeSteadyState, ThrustEqualsDrag) {
  const SurgeCase c = GetParam();
  RovParams p;
  p.linear_drag_surge_n_s_per_m = c.d1;
  p.quadratic_drag_surge_n_s2_per_m2 = c.d2;
  p.max_forward_thrust_n = c.max_thrust;
  RovDynamics rov(p, kOpenRov);
  rov.set_thrust({c.command, c.command, 0.0});
  const double force = 2.0 * c.command * c.max_thrust;
  const double v_ss = steady_speed(force, c.d1, c.d2);
  // Time constant of the linearised system at v_ss; run for 15 of them.
  const double tau = (p.mass_kg + p.added_mass_surge_kg) / (c.d1 + 2.0 * c.d2 * v_ss);
  rov.advance_to(15.0 * tau);
  EXPECT_NEAR(rov.state().surge_mps, v_ss, 1e-5 * v_ss) << "d1=" << c.d1 << " d2=" << c.d2 << " F=" << force;
  EXPECT_NEAR(rov.state().sway_mps, 0.0, 1e-12);
  EXPECT_NEAR(rov.state().yaw_rate_radps, 0.0, 1e-12);
  EXPECT_NEAR(rov.state().y_m, 0.0, 1e-12);
  EXPECT_GT(rov.state().x_m, 0.0);
  EXPECT_EQ(rov.state().z_m, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Grid, SurgeSteadyState,
                         ::testing::Values(SurgeCase{4.0, 12.0, 4.0, 1.0}, SurgeCase{4.0, 12.0, 4.0, 0.3},
                                           SurgeCase{0.5, 5.0, 2.0, 1.0}, SurgeCase{10.0, 0.0, 8.0, 0.7},
                                           SurgeCase{1.0, 0.0, 4.0, 1.0}, SurgeCase{0.2, 30.0, 8.0, 0.05}),
                         [](const ::testing::TestParamInfo<SurgeCase>& p) { return "case" + std::to_string(p.index); });

TEST(RovDynamics, LinearDragTimeConstant) {
  for (double d1 : {1.0, 4.0, 12.0}) {
    RovParams p;
    p.linear_drag_surge_n_s_per_m = d1;
    p.quadratic_drag_surge_n_s2_per_m2 = 0.0;
    p.linear_drag_heave_n_s_per_m = d1;
    p.quadratic_drag_heave_n_s2_per_m2 = 0.0;
    RovState start;
    start.z_m = -50.0;  // deep: the surface does not interfere
    RovDynamics rov(p, kOpenRov, start);
    rov.set_thrust({0.5, 0.5, 0.5});
    const double tau_u = (p.mass_kg + p.added_mass_surge_kg) / d1;
    const double tau_w = (p.mass_kg + p.added_mass_heave_kg) / d1;
    const double u_ss = 2.0 * 0.5 * p.max_forward_thrust_n / d1;
    const double w_ss = 0.5 * p.max_forward_thrust_n / d1;
    for (double k : {0.5, 1.0, 2.0, 3.0}) {
      rov.advance_to(k * tau_u);
      const double t = rov.time_s();
      EXPECT_NEAR(rov.state().surge_mps, u_ss * (1.0 - std::exp(-t / tau_u)), 1e-7 * u_ss) << "d1=" << d1 << " t=" << t;
      EXPECT_NEAR(rov.state().heave_mps, w_ss * (1.0 - std::exp(-t / tau_w)), 1e-7 * w_ss) << "d1=" << d1 << " t=" << t;
      // distance travelled: the integral of the speed
      const double x = u_ss * (t - tau_u * (1.0 - std::exp(-t / tau_u)));
      EXPECT_NEAR(rov.state().x_m, x, 1e-6 * std::max(x, 1e-3));
    }
    // One time constant: 1 - 1/e of the final speed.
    RovDynamics again(p, kOpenRov, start);
    again.set_thrust({0.5, 0.5, 0.0});
    again.advance_to(tau_u);
    EXPECT_NEAR(again.state().surge_mps / u_ss, 1.0 - std::exp(-again.time_s() / tau_u), 1e-7);
    EXPECT_NEAR(again.time_s(), tau_u, p.step_s);
  }
}

TEST(RovDynamics, YawRateSteadyStateWithSymmetricThrusters) {
  for (double d2 : {0.0, 0.3, 1.0}) {
    for (double t : {0.2, 0.8, 1.0}) {
      RovParams p;
      p.max_reverse_thrust_n = p.max_forward_thrust_n;  // equal and opposite: no net surge force
      p.quadratic_drag_yaw_n_m_s2 = d2;
      RovDynamics rov(p, kOpenRov);
      rov.set_thrust({t, -t, 0.0});  // u_y > 0: turn right
      const double torque = 2.0 * t * p.max_forward_thrust_n * p.yaw_arm_m;
      const double r_ss = -steady_speed(torque, p.linear_drag_yaw_n_m_s, d2);  // right = negative yaw rate
      const BodyForces f = rov.forces({t, -t, 0.0});
      EXPECT_NEAR(f.yaw_n_m, -torque, 1e-12);
      EXPECT_NEAR(f.surge_n, 0.0, 1e-12);
      const double i_r = p.yaw_inertia_kg_m2 + p.added_yaw_inertia_kg_m2;
      const double tau = i_r / (p.linear_drag_yaw_n_m_s + 2.0 * d2 * std::abs(r_ss));
      rov.advance_to(20.0 * tau);
      EXPECT_NEAR(rov.state().yaw_rate_radps, r_ss, 1e-6 * std::abs(r_ss)) << "d2=" << d2 << " t=" << t;
      EXPECT_NEAR(rov.state().surge_mps, 0.0, 1e-12);
      EXPECT_NEAR(rov.state().x_m, 0.0, 1e-12);
    }
  }
}

TEST(RovDynamics, ReverseThrustIsWeakerAndHeaveWithBuoyancy) {
  RovParams p;
  p.net_buoyancy_n = 0.5;
  RovState s;
  s.z_m = -100.0;
  RovDynamics rov(p, kOpenRov, s);
  const BodyForces back = rov.forces({-1.0, -1.0, -1.0});
  EXPECT_DOUBLE_EQ(back.surge_n, -2.0 * p.max_reverse_thrust_n);
  EXPECT_DOUBLE_EQ(back.heave_n, -p.max_reverse_thrust_n);
  rov.set_thrust({0.0, 0.0, -1.0});  // down, against the buoyancy
  rov.advance_to(30.0);
  const double w_ss = -steady_speed(p.max_reverse_thrust_n - p.net_buoyancy_n, p.linear_drag_heave_n_s_per_m,
                                    p.quadratic_drag_heave_n_s2_per_m2);
  EXPECT_NEAR(rov.state().heave_mps, w_ss, 1e-6 * std::abs(w_ss));
  // Commands beyond +-1 or non-finite are clamped / neutral.
  const BodyForces clamped = rov.forces({5.0, std::nan(""), 0.0});
  EXPECT_DOUBLE_EQ(clamped.surge_n, p.max_forward_thrust_n);
}

TEST(RovDynamics, CoastsToRestAsTheClosedForm) {
  RovParams p;
  RovState s;
  s.surge_mps = 0.6;
  RovDynamics rov(p, kOpenRov, s);
  const double m = p.mass_kg + p.added_mass_surge_kg;
  for (double t : {0.1, 0.5, 1.0, 2.0, 5.0}) {
    rov.advance_to(t);
    const double v = coast_speed(0.6, m, p.linear_drag_surge_n_s_per_m, p.quadratic_drag_surge_n_s2_per_m2, rov.time_s());
    EXPECT_NEAR(rov.state().surge_mps, v, 1e-7) << "t=" << t;
  }
}

TEST(RovDynamics, HeadingRotatesTheMotion) {
  RovParams p;
  RovState s;
  s.yaw_rad = M_PI / 2;  // facing +y (left)
  RovDynamics rov(p, kOpenRov, s);
  rov.set_thrust({1.0, 1.0, 0.0});
  rov.advance_to(3.0);
  EXPECT_GT(rov.state().y_m, 1.0);
  EXPECT_NEAR(rov.state().x_m, 0.0, 1e-9);
  EXPECT_NEAR(rov.state().yaw_rad, M_PI / 2, 1e-12);
  // A turn to the left makes yaw grow and wraps to (-pi, pi].
  RovParams q;
  q.max_reverse_thrust_n = q.max_forward_thrust_n;
  RovDynamics turn(q, kOpenRov);
  turn.set_thrust({-1.0, 1.0, 0.0});
  turn.advance_to(0.5);
  EXPECT_GT(turn.state().yaw_rad, 0.0);
  turn.advance_to(30.0);
  EXPECT_GT(turn.state().yaw_rad, -M_PI);
  EXPECT_LE(turn.state().yaw_rad, M_PI);
}

TEST(RovDynamics, TurningWhileMovingSideslipsOutwards) {
  // Coriolis coupling: surging while turning right (negative r) pushes the vehicle to the left
  // (positive sway) in the body frame: m_v dv/dt = -m_u u r.
  RovParams p;
  RovDynamics rov(p, kOpenRov);
  rov.set_thrust({1.0, 0.2, 0.0});
  rov.advance_to(5.0);
  EXPECT_LT(rov.state().yaw_rate_radps, 0.0);
  EXPECT_GT(rov.state().sway_mps, 0.0);
  EXPECT_LT(rov.state().y_m, 0.0);  // turning right, the path bends towards -y
}

TEST(RovDynamics, StaysInTheWater) {
  RovParams p;
  RovState s;
  s.z_m = -0.2;
  RovDynamics rov(p, kOpenRov, s);
  rov.set_thrust({0.0, 0.0, 1.0});
  rov.advance_to(5.0);
  EXPECT_EQ(rov.state().z_m, p.surface_z_m);
  EXPECT_LE(rov.state().heave_mps, 0.0);
}

TEST(RovDynamics, RejectsBadParameters) {
  RovParams p;
  p.mass_kg = 0.0;
  try {
    RovDynamics rov(p, kOpenRov);
    ADD_FAILURE() << "accepted zero mass";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("dynamics.mass_kg"), std::string::npos);
  }
  EXPECT_THROW(RovDynamics(RovParams{}, {1, 1}), ConfigError);
  RovDynamics rov(RovParams{}, kOpenRov);
  EXPECT_THROW(rov.set_thrust({1.0}), std::invalid_argument);
  SimulatedRovConfig c;
  ParamList list;
  c.describe(list);
  EXPECT_NE(list.find("dynamics.mass_kg"), nullptr);
  EXPECT_NE(list.find("thrusters.allocation"), nullptr);
  EXPECT_NE(list.find("failsafe_timeout_s"), nullptr);
  list.set_assignment("failsafe_timeout_s=0.5");
  EXPECT_EQ(c.failsafe_timeout_s, 0.5);
}

// ---- pilot input and failsafe -----------------------------------------------------------------

TEST(SimulatedRov, ManualControlThroughTheSameMixing) {
  SimulatedRovConfig c;
  SimulatedRov rov(c);
  EXPECT_TRUE(rov.failsafe_active());  // nothing received yet
  rov.step();
  EXPECT_EQ(rov.thrusters().thrust, (std::vector<double>{0, 0, 0}));
  const Setpoints u{0.6, 0.3, -0.5};
  rov.on_manual_control(link::manual_control_from_setpoints(u));
  rov.step();
  const ThrusterCommand expected = ThrusterMixer(c.thrusters).mix(u);
  ASSERT_EQ(rov.thrusters().thrust.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(rov.thrusters().thrust[i], expected.thrust[i], 1e-3);
  EXPECT_EQ(rov.thrusters().pwm_us, expected.pwm_us);
  // Addressed to another vehicle: ignored.
  link::ManualControl other = link::manual_control_from_setpoints({1, 0, 0});
  other.target = 9;
  rov.on_manual_control(other);
  EXPECT_NEAR(rov.setpoints().surge, 0.6, 1e-3);
  // RC override is pilot input too.
  EXPECT_TRUE(rov.on_frame(link::Frame{0, 0, 0, 255, 190, 70, [] {
    std::vector<std::uint8_t> p(link::RcChannelsOverride::kMaxLength);
    link::rc_override_from_setpoints({-1.0, 0.0, 0.0}).pack(p.data());
    return p;
  }()}));
  EXPECT_NEAR(rov.setpoints().surge, -1.0, 1e-12);
}

TEST(SimulatedRov, FullForwardReachesTheClosedFormSpeed) {
  SimulatedRovConfig c;
  SimulatedRov rov(c);
  link::ManualControl m = link::manual_control_from_setpoints({1.0, 0.0, 0.0});
  for (int k = 1; k <= 20 * 20; ++k) {  // 20 Hz for 20 s
    rov.on_manual_control(m);
    rov.advance_to(k / 20.0);
  }
  const RovParams& p = c.dynamics;
  EXPECT_NEAR(rov.state().surge_mps,
              steady_speed(2.0 * p.max_forward_thrust_n, p.linear_drag_surge_n_s_per_m, p.quadratic_drag_surge_n_s2_per_m2),
              1e-6);
}

TEST(SimulatedRov, FailsafeOnAStoppedLinkStopsTheVehicle) {
  for (double timeout : {0.5, 1.0, 3.0}) {
    SimulatedRovConfig c;
    c.failsafe_timeout_s = timeout;
    SimulatedRov rov(c);
    const link::ManualControl forward = link::manual_control_from_setpoints({1.0, 0.0, 0.0});
    double last_input = 0.0;
    for (int k = 0; k < 100; ++k) {  // 20 Hz for 5 s, then the link stops
      rov.advance_to(k / 20.0);
      rov.on_manual_control(forward);
      last_input = rov.time_s();
    }
    EXPECT_EQ(rov.failsafe_trips(), 0u);
    // Thrust continues up to the timeout ...
    while (!rov.failsafe_active()) {
      rov.step();
      ASSERT_EQ(rov.thrusters().thrust[0], 1.0) << "t=" << rov.time_s();
      ASSERT_LE(rov.time_s(), last_input + timeout + c.dynamics.step_s + 1e-9) << "failsafe late";
    }
    EXPECT_GT(rov.time_s(), last_input + timeout);
    // ... and the next step after it is neutral.
    rov.step();
    EXPECT_TRUE(rov.failsafe_active());
    EXPECT_EQ(rov.thrusters().thrust, (std::vector<double>{0, 0, 0}));
    EXPECT_EQ(rov.thrusters().pwm_us, (std::vector<int>{1500, 1500, 1500}));
    EXPECT_EQ(rov.failsafe_trips(), 1u);
    // The vehicle coasts to rest as the closed form says (drag only).
    const double t_fs = rov.time_s();
    const double v_fs = rov.state().surge_mps;
    ASSERT_GT(v_fs, 0.3);
    const RovParams& p = c.dynamics;
    const double m = p.mass_kg + p.added_mass_surge_kg;
    rov.advance_to(t_fs + 10.0);
    const double v = coast_speed(v_fs, m, p.linear_drag_surge_n_s_per_m, p.quadratic_drag_surge_n_s2_per_m2, rov.time_s() - t_fs);
    EXPECT_NEAR(rov.state().surge_mps, v, 1e-7);
    EXPECT_LT(rov.state().surge_mps, 1e-3);  // at rest (speed < 1 mm/s)
    // Pilot input returning ends the failsafe.
    rov.on_manual_control(forward);
    rov.step();
    EXPECT_FALSE(rov.failsafe_active());
    EXPECT_EQ(rov.thrusters().thrust[0], 1.0);
  }
}

/// Delivers the link's datagrams straight into a parser (an in-process loopback).
class IntoParser : public link::DatagramTransport {
 public:
  explicit IntoParser(std::vector<link::Frame>* inbox) : inbox_(inbox) {}
  link::SendStatus send(const std::vector<std::uint8_t>& d) override {
    const auto frames = parser_.push(d);
    inbox_->insert(inbox_->end(), frames.begin(), frames.end());
    return link::SendStatus::kSent;
  }

 private:
  link::FrameParser parser_;
  std::vector<link::Frame>* inbox_;
};

TEST(SimulatedRov, FailsafeOverTheMavlinkByteStream) {
  std::vector<link::Frame> inbox;
  link::VehicleLink ground(link::VehicleLinkOptions{}, std::make_unique<IntoParser>(&inbox));
  SimulatedRovConfig c;
  c.failsafe_timeout_s = 0.5;
  SimulatedRov rov(c);
  const double fps = 30.0;
  for (int k = 0; k < 300; ++k) {  // 10 s at 30 Hz; the controller stops sending after 4 s
    const double now = k / fps;
    if (now < 4.0) ground.send_setpoints(now, {0.8, 0.0, 0.0});
    for (const link::Frame& f : inbox) rov.on_frame(f);
    inbox.clear();
    rov.advance_to(now + 1.0 / fps);
    if (now < 4.0) {
      ASSERT_FALSE(rov.failsafe_active()) << now;
    } else if (now > 4.0 + 0.5 + 2.0 / fps) {
      ASSERT_TRUE(rov.failsafe_active()) << now;
    }
  }
  EXPECT_EQ(rov.failsafe_trips(), 1u);
  EXPECT_EQ(rov.pilot_inputs(), 120u);
  EXPECT_LT(rov.state().surge_mps, 0.01);  // nearly at rest 5.5 s after the failsafe
}

TEST(SimulatedRov, FailsafeOverUdpLoopback) {
  link::UdpSocket vehicle_socket(link::SocketAddress{0x7F000001u, 0});
  link::VehicleLink ground = link::VehicleLink::open_udp(
      "udp:127.0.0.1:" + std::to_string(vehicle_socket.local_address().port));
  SimulatedRovConfig c;
  c.failsafe_timeout_s = 0.3;
  SimulatedRov rov(c);
  link::FrameParser parser;
  const double fps = 20.0;
  for (int k = 0; k < 40; ++k) {  // 2 s of vehicle time, commands for the first second
    const double now = k / fps;
    if (now < 1.0) {
      ground.send_setpoints(now, {0.5, 0.0, 0.0});
      // Wait (bounded) for this tick's MANUAL_CONTROL so the test does not depend on scheduling.
      bool got = false;
      for (int datagrams = 0; datagrams < 8 && !got; ++datagrams) {
        const auto d = vehicle_socket.receive(1.0);
        if (!d) break;
        for (const link::Frame& f : parser.push(d->bytes)) got = rov.on_frame(f) || got;
      }
      ASSERT_TRUE(got) << "no MANUAL_CONTROL arrived at tick " << k;
    }
    rov.advance_to(now + 1.0 / fps);
  }
  EXPECT_TRUE(rov.failsafe_active());
  EXPECT_EQ(rov.failsafe_trips(), 1u);
  EXPECT_EQ(rov.pilot_inputs(), 20u);
  EXPECT_EQ(rov.thrusters().thrust, (std::vector<double>{0, 0, 0}));
  EXPECT_EQ(parser.stats().frames_dropped(), 0u);
}

}  // namespace
}  // namespace tidewatch::sim
