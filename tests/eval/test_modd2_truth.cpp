// MODD2 annotations as the evaluation's ground truth.
#include <gtest/gtest.h>

#include "tidewatch/eval/modd2_truth.hpp"

namespace tidewatch::eval {
namespace {

TEST(Modd2Truth, BoxesBecomeGroundTruthWithoutDistanceOrIdentity) {
  io::Modd2Annotation a;
  a.obstacles_px = {{10, 20, 30, 40}, {100, 5, 8, 9}, {0, 0, 1, 1}};
  a.sea_edge_px = {{0, 300}, {200, 310}, {400, 305}, {640, 320}};
  const EvalFrame f = eval_frame_from_modd2(a);
  ASSERT_EQ(f.ground_truth.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(f.ground_truth[i].box_px, a.obstacles_px[i]) << i;
    EXPECT_FALSE(f.ground_truth[i].distance_m.has_value()) << i;
    EXPECT_EQ(f.ground_truth[i].id, -1) << i;
    EXPECT_FALSE(f.ground_truth[i].ignore) << i;
  }
  EXPECT_EQ(f.sea_edge_px, a.sea_edge_px);
  EXPECT_TRUE(f.reported.empty());
}

}  // namespace
}  // namespace tidewatch::eval
