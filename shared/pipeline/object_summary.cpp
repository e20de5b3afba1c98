// Per-object summaries and level-2 pixel lists from A.b's runs (see object_summary.hpp).
#include "shared/pipeline/object_summary.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vigil::pipeline {
namespace {

bool run_inside(const Run& r, ImageView<const float> range) {
  return r.y < range.height && r.x1 < range.width && r.x0 <= r.x1;
}

}  // namespace

ObjectSummary summarize(const Component& c, ImageView<const float> range,
                        ImageView<const float> amplitude, const SurfaceMargin& margin) {
  ObjectSummary s;
  s.pixel_count = c.pixel_count;
  s.pixels_truncated = c.pixels_truncated;
  if (c.merged > 1 || c.overflow || c.pixels_truncated || c.silhouette_is_box)
    s.flags |= wire::object_flag::kMerged;
  if (range.pixels.empty()) {
    s.min_range_m = std::numeric_limits<float>::infinity();
    s.min_start_m = std::numeric_limits<double>::infinity();
    s.reduced_range_m = std::numeric_limits<float>::infinity();
    return s;
  }
  const bool shaped = range.well_formed();
  // The amplitude is read only where it has the range's shape; otherwise the widest margin.
  const bool with_amplitude =
      !amplitude.pixels.empty() || amplitude.width != 0 || amplitude.height != 0;
  const bool amplitude_ok =
      with_amplitude && amplitude.well_formed() && amplitude.same_shape(range.width, range.height);
  const double uniform = with_amplitude ? margin.at(0.0f) : margin.fixed();
  float m = std::numeric_limits<float>::infinity();
  double start = std::numeric_limits<double>::infinity();
  for (const Run& r : c.runs) {
    if (!shaped || !run_inside(r, range)) return s;  // min_range 0: unknown
    const std::size_t n = static_cast<std::size_t>(r.x1 - r.x0) + 1;
    const std::span<const float> row = range.row(r.y).subspan(r.x0, n);
    const std::span<const float> amp =
        amplitude_ok ? amplitude.row(r.y).subspan(r.x0, n) : std::span<const float>{};
    for (std::size_t i = 0; i < n; ++i) {
      const float v = row[i];
      if (!(v > 0.0f) || !std::isfinite(v)) return s;  // unknown depth: the whole ray
      m = std::min(m, v);
      const double margin_i = amplitude_ok ? static_cast<double>(margin.at(amp[i])) : uniform;
      start = std::min(start, pixel_start_range(v, margin_i));
    }
  }
  if (c.runs.empty()) return s;
  s.min_range_m = m;
  s.min_start_m = start;
  // The corners' range: R - fixed <= start, R as large as that allows (rounded down to float).
  const double f = margin.fixed();
  if (start > 0.0 && std::isfinite(f)) {
    float reduced = static_cast<float>(start + f);
    while (reduced > 0.0f && static_cast<double>(reduced) - f > start)
      reduced = std::nextafter(reduced, 0.0f);
    s.reduced_range_m = reduced;
  }
  return s;
}

std::size_t reduce_to_silhouette(const Component& c, float min_range_m,
                                 std::span<wire::PixelSample> out) {
  if (c.silhouette.empty() || out.size() < c.silhouette.size()) return 0;
  const float range = std::isfinite(min_range_m) ? min_range_m : 0.0f;
  std::size_t n = 0;
  for (const geo::Pixel& p : c.silhouette)
    out[n++] = {static_cast<std::uint16_t>(p.x), static_cast<std::uint16_t>(p.y), range};
  return n;
}

PixelListResult object_pixel_samples(const Component& c, const ObjectSummary& summary,
                                     ImageView<const float> range,
                                     std::span<wire::PixelSample> out) {
  PixelListResult res;
  if (c.pixel_count > out.size()) {
    res.reduced = true;
    res.count = reduce_to_silhouette(c, range.pixels.empty() ? 0.0f : summary.reduced_range_m, out);
    return res;
  }
  const bool ranged = !range.pixels.empty() && range.well_formed();
  std::size_t n = 0;
  for (const Run& r : c.runs) {
    for (int x = r.x0; x <= r.x1 && n < out.size(); ++x) {
      // Outside a (malformed) range image, or no usable range: 0, unknown depth, the whole ray
      // (PROTOCOL.md 5.3: ranges on the wire are finite and >= 0).
      float v = ranged && run_inside(r, range) ? range.at(x, r.y) : 0.0f;
      if (!(v > 0.0f) || !std::isfinite(v)) v = 0.0f;
      out[n++] = {static_cast<std::uint16_t>(x), r.y, v};
    }
  }
  res.count = n;
  return res;
}

}  // namespace vigil::pipeline
