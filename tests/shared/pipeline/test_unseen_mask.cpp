// unseen_mask: the invalid pixels grown by one pixel but not into the robot's (kRobot) pixels,
// against a brute-force Chebyshev-distance oracle on random class images (borders included), and
// its shape checks.
#include <gtest/gtest.h>

#include <cstdlib>
#include <random>
#include <vector>

#include "shared/pipeline/unseen_mask.hpp"

namespace vigil::pipeline {
namespace {

TEST(UnseenMask, IsTheInvalidPixelsGrownByOnePixelOutsideTheRobot) {
  const int w = 37, h = 23;
  std::mt19937 rng(5);
  std::vector<std::uint8_t> classes(static_cast<std::size_t>(w) * h), mask(classes.size());
  for (const double p_invalid : {0.0, 0.02, 0.2, 1.0}) {
    std::bernoulli_distribution inv(p_invalid);
    for (std::uint8_t& c : classes)
      // background, foreground, robot
      c = inv(rng) ? kInvalid : rng() % 4 == 0 ? kRobot : static_cast<std::uint8_t>(rng() % 2);
    classes[0] = kInvalid;  // a corner
    const std::uint32_t n = unseen_mask(ImageView<const std::uint8_t>(w, h, classes), {w, h, mask});
    std::uint32_t want = 0;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        bool near = false;
        for (int yy = 0; yy < h; ++yy)
          for (int xx = 0; xx < w; ++xx)
            near = near || (classes[static_cast<std::size_t>(yy) * w + xx] == kInvalid &&
                            std::abs(xx - x) <= 1 && std::abs(yy - y) <= 1);
        const std::uint8_t own = classes[static_cast<std::size_t>(y) * w + x];
        near = own == kInvalid || (near && own != kRobot);
        EXPECT_EQ(mask[static_cast<std::size_t>(y) * w + x], near ? kForeground : kBackground)
            << x << "," << y;
        want += near ? 1u : 0u;
      }
    }
    EXPECT_EQ(n, want);
  }
}

TEST(UnseenMask, ShapeMismatchChangesNothing) {
  std::vector<std::uint8_t> classes(12, kInvalid), mask(12, 7), small(11, 7);
  EXPECT_EQ(unseen_mask(ImageView<const std::uint8_t>(4, 3, classes), {3, 4, mask}), 0u);
  EXPECT_EQ(unseen_mask(ImageView<const std::uint8_t>(4, 3, classes), {4, 3, small}), 0u);
  for (const std::uint8_t v : mask)
    EXPECT_EQ(v, 7);
  EXPECT_EQ(unseen_mask(ImageView<const std::uint8_t>(4, 3, classes), {4, 3, mask}), 12u);
}

}  // namespace
}  // namespace vigil::pipeline
