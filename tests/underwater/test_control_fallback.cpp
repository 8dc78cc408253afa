// The fallback option of EscapeController (control.fallback): "up" is the paper's upward escape,
// "turn" turns in place towards the side of the last valid escape point (docs/courses.md).
#include <gtest/gtest.h>

#include "tidewatch/underwater/control.hpp"

namespace tidewatch::underwater {
namespace {

TEST(EscapeFallback, UpIsThePapersUpwardEscape) {
  ControlOptions o;  // defaults: fallback = up
  ASSERT_EQ(o.fallback, "up");
  EscapeController c(o, ThrusterOptions{});
  const auto out = c.update_no_roi({640, 360});
  EXPECT_EQ(out.source, EscapeSource::kUpwardFallback);
  EXPECT_DOUBLE_EQ(out.setpoints.surge, 0.0);
  EXPECT_DOUBLE_EQ(out.setpoints.yaw, 0.0);
  EXPECT_DOUBLE_EQ(out.setpoints.heave, o.kp_heave * 1.0);  // e_z = 1 at the top edge
}

TEST(EscapeFallback, TurnGoesTowardsTheLastEscapeSideWithoutHeave) {
  ControlOptions o;
  o.fallback = "turn";
  o.fallback_yaw = 0.4;
  EscapeController c(o, ThrusterOptions{});
  const cv::Size s(640, 360);
  auto out = c.update_no_roi(s);  // no valid escape yet: turn right
  EXPECT_EQ(out.source, EscapeSource::kUpwardFallback);
  EXPECT_DOUBLE_EQ(out.setpoints.surge, 0.0);
  EXPECT_DOUBLE_EQ(out.setpoints.yaw, 0.4);
  EXPECT_DOUBLE_EQ(out.setpoints.heave, 0.0);
  c.update_roi({100, 180}, 2.0, s);  // escape on the left
  out = c.update_no_roi(s);
  EXPECT_DOUBLE_EQ(out.setpoints.yaw, -0.4);
  EXPECT_DOUBLE_EQ(out.setpoints.heave, 0.0);
  // Mixed like any setpoints: left thruster = s + y, right = s - y.
  EXPECT_NEAR(out.thrusters.thrust[0], -0.4, 1e-12);
  EXPECT_NEAR(out.thrusters.thrust[1], 0.4, 1e-12);
  EXPECT_NEAR(out.thrusters.thrust[2], 0.0, 1e-12);
  c.update_roi({600, 180}, 2.0, s);  // and on the right again
  EXPECT_DOUBLE_EQ(c.update_no_roi(s).setpoints.yaw, 0.4);
}

}  // namespace
}  // namespace tidewatch::underwater
