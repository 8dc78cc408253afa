// udcp.global_light_hold_frames (option, docs/courses.md): A is the per-channel median of the last N
// frames' estimates; 0 (default) is the paper's per-frame A.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "tidewatch/underwater/pipeline.hpp"
#include "underwater/scene_helpers.hpp"

namespace tidewatch::underwater {
namespace {

TEST(GlobalLightHold, MedianOfTheLastNFramesAgainstPerFrameEstimates) {
  UnderwaterConfig plain;
  plain.frame.width_px = 160;
  plain.frame.height_px = 90;
  UnderwaterConfig held = plain;
  held.udcp.global_light_hold_frames = 3;
  UnderwaterPipeline per_frame(plain), hold(held);
  // Frames of different brightness (the illumination scales the whole frame).
  const double scales[] = {1.0, 0.7, 0.9, 0.5, 0.8, 1.0};
  std::vector<cv::Vec3f> a;
  for (int i = 0; i < 6; ++i) {
    cv::Mat f = testing::hazy_scene({160, 90}, 11u + static_cast<unsigned>(i), 3);
    f.convertTo(f, -1, scales[i]);
    const auto r1 = per_frame.process(f, i);
    const auto r2 = hold.process(f, i);
    ASSERT_TRUE(r1.processed && r2.processed);
    a.push_back(r1.global_light.A);
    // Reference: the median (upper median for an even count) of the last min(i + 1, 3) per-frame A.
    const std::size_t n = std::min<std::size_t>(a.size(), 3);
    for (int c = 0; c < 3; ++c) {
      std::vector<float> v;
      for (std::size_t k = a.size() - n; k < a.size(); ++k) v.push_back(a[k][c]);
      std::sort(v.begin(), v.end());
      EXPECT_FLOAT_EQ(r2.global_light.A[c], v[v.size() / 2]) << "frame " << i << " channel " << c;
    }
  }
  // reset() forgets the history: the next A is that frame's own.
  hold.reset();
  const cv::Mat f = testing::hazy_scene({160, 90}, 99u, 3);
  EXPECT_EQ(hold.process(f).global_light.A, per_frame.process(f).global_light.A);
}

}  // namespace
}  // namespace tidewatch::underwater
