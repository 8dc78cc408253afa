// The combined config of `tidewatch track` / `tidewatch eval`.
#include <gtest/gtest.h>

#include "tidewatch/eval/surface_tracking_config.hpp"

namespace tidewatch::eval {
namespace {

TEST(SurfaceTrackingConfig, CombinedConfigKeys) {
  SurfaceTrackingConfig c;
  ParamList list = describe(c);
  list.set("tracking.association.alpha", "1");
  list.set("eval.min_iou", "0.15");
  EXPECT_DOUBLE_EQ(c.tracking.association.alpha, 1.0);
  EXPECT_DOUBLE_EQ(c.eval.min_iou, 0.15);
  EXPECT_NE(list.find("surface.above.epsilon_m"), nullptr);
  c.eval.matcher = "nope";
  EXPECT_THROW(c.validate(), ConfigError);
}

}  // namespace
}  // namespace tidewatch::eval
