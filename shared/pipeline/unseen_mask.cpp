// Invalid rays grown by one pixel, not into the robot's pixels (see unseen_mask.hpp for why).
#include "shared/pipeline/unseen_mask.hpp"

#include <algorithm>

namespace vigil::pipeline {

std::uint32_t unseen_mask(ImageView<const std::uint8_t> classes, ImageView<std::uint8_t> mask) {
  if (!classes.well_formed() || !mask.same_shape(classes.width, classes.height)) return 0;
  const int w = classes.width, h = classes.height;
  std::fill(mask.pixels.begin(), mask.pixels.end(), kBackground);
  for (int y = 0; y < h; ++y) {
    const auto row = classes.row(y);
    for (int x = 0; x < w; ++x) {
      if (row[static_cast<std::size_t>(x)] != kInvalid) continue;
      const int x0 = std::max(x - 1, 0), x1 = std::min(x + 1, w - 1);
      for (int yy = std::max(y - 1, 0); yy <= std::min(y + 1, h - 1); ++yy) {
        const auto near = classes.row(yy);
        for (int xx = x0; xx <= x1; ++xx) {
          if (near[static_cast<std::size_t>(xx)] != kRobot) mask.at(xx, yy) = kForeground;
        }
      }
    }
  }
  std::uint32_t n = 0;
  for (const std::uint8_t v : mask.pixels)
    n += v == kForeground ? 1u : 0u;
  return n;
}

}  // namespace vigil::pipeline
