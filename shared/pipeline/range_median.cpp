#include "shared/pipeline/range_median.hpp"

#include <array>

namespace vigil::pipeline {

bool median3x3_usable(ImageView<const float> range_m, ImageView<const std::uint8_t> valid,
                      ImageView<float> out) {
  const int w = range_m.width;
  const int h = range_m.height;
  if (!range_m.well_formed() || !valid.same_shape(w, h) || !out.same_shape(w, h)) return false;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!usable_range(range_m.at(x, y), valid.at(x, y))) {
        out.at(x, y) = 0.0f;
        continue;
      }
      // Insertion into a sorted array of at most 9 votes.
      std::array<float, 9> v{};
      int n = 0;
      for (int yy = y > 0 ? y - 1 : 0; yy <= y + 1 && yy < h; ++yy) {
        for (int xx = x > 0 ? x - 1 : 0; xx <= x + 1 && xx < w; ++xx) {
          const float r = range_m.at(xx, yy);
          if (!usable_range(r, valid.at(xx, yy))) continue;
          int k = n++;
          for (; k > 0 && v[k - 1] > r; --k)
            v[k] = v[k - 1];
          v[k] = r;
        }
      }
      out.at(x, y) = v[(n - 1) / 2];
    }
  }
  return true;
}

}  // namespace vigil::pipeline
