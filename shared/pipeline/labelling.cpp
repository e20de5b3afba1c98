#include "shared/pipeline/labelling.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace vigil::pipeline {
namespace {

constexpr std::uint32_t kNoSlot = std::numeric_limits<std::uint32_t>::max();
constexpr std::uint32_t kKeep = kNoSlot - 1;  // selection marks, replaced by slots
constexpr std::uint32_t kOverflow = kNoSlot - 2;
constexpr std::uint64_t kLow = 0x0101010101010101ull;
constexpr std::uint64_t kHigh = 0x8080808080808080ull;

std::uint64_t load8(const std::uint8_t* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  return v;  // byte order does not matter: only "any byte" / "all bytes" tests
}

// True when some byte of v is zero (exact as a whole, though not per byte).
bool has_zero_byte(std::uint64_t v) {
  return ((v - kLow) & ~v & kHigh) != 0;
}

std::int64_t cross(const geo::Pixel& o, const geo::Pixel& a, std::int64_t px, std::int64_t py) {
  return (std::int64_t{a.x} - o.x) * (py - o.y) - (std::int64_t{a.y} - o.y) * (px - o.x);
}

}  // namespace

Labeller::Labeller(const LabellingCapacity& capacity) : cap_(capacity) {
  if (cap_.width < 1 || cap_.width > 65535 || cap_.height < 1 || cap_.height > 65535)
    throw std::invalid_argument("Labeller: image size must be in 1..65535, got " +
                                std::to_string(cap_.width) + "x" + std::to_string(cap_.height));
  if (cap_.max_objects < 1 || cap_.max_pixels_per_object < 1 || cap_.max_hull_vertices < 4)
    throw std::invalid_argument(
        "Labeller: max_objects >= 1, max_pixels_per_object >= 1 and max_hull_vertices >= 4 "
        "required");
  const std::size_t w = static_cast<std::size_t>(cap_.width);
  const std::size_t h = static_cast<std::size_t>(cap_.height);
  // Worst cases: a checkerboard has ceil(w / 2) runs per row; 8-connected components need a
  // gap row and column between them, so at most ceil(w / 2) x ceil(h / 2).
  const std::size_t max_runs = h * ((w + 1) / 2);
  const std::size_t max_components = ((w + 1) / 2) * ((h + 1) / 2);
  const std::size_t objects = static_cast<std::size_t>(cap_.max_objects);
  runs_.resize(max_runs);
  parent_.resize(max_runs);
  label_.resize(max_runs);
  count_.resize(max_components);
  box_.resize(max_components);
  slot_.resize(max_components);
  order_.resize(max_components);
  components_.resize(objects);
  slot_runs_.resize(objects + 1);
  out_runs_.resize(max_runs);
  pixels_.resize(std::min(w * h, objects * static_cast<std::size_t>(cap_.max_pixels_per_object)));
  hulls_.resize(objects * static_cast<std::size_t>(cap_.max_hull_vertices));
  hull_points_.resize(2 * h);
  hull_out_.resize(2 * h + 1);
}

std::uint32_t Labeller::find(std::uint32_t i) {
  while (parent_[i] != i) {
    parent_[i] = parent_[parent_[i]];
    i = parent_[i];
  }
  return i;
}

void Labeller::unite(std::uint32_t a, std::uint32_t b) {
  a = find(a);
  b = find(b);
  if (a < b)
    parent_[b] = a;
  else if (b < a)
    parent_[a] = b;
}

void Labeller::extract_runs(ImageView<const std::uint8_t> mask, std::uint8_t fg) {
  const int w = mask.width;
  const std::uint64_t all_fg = kLow * fg;
  run_count_ = 0;
  std::size_t prev_begin = 0, prev_end = 0;
  for (int y = 0; y < mask.height; ++y) {
    const std::uint8_t* row = mask.row(y).data();
    const std::size_t begin = run_count_;
    int x = 0;
    while (x < w) {
      while (x + 8 <= w && !has_zero_byte(load8(row + x) ^ all_fg))
        x += 8;  // no foreground byte in these 8
      while (x < w && row[x] != fg)
        ++x;
      if (x >= w) break;
      const int x0 = x;
      while (x + 8 <= w && load8(row + x) == all_fg)
        x += 8;
      while (x < w && row[x] == fg)
        ++x;
      const auto r = static_cast<std::uint32_t>(run_count_++);
      runs_[r] = {static_cast<std::uint16_t>(y), static_cast<std::uint16_t>(x0),
                  static_cast<std::uint16_t>(x - 1)};
      parent_[r] = r;
    }
    // 8-connectivity with the row above: columns overlapping or diagonally adjacent.
    std::size_t j = prev_begin;
    for (std::size_t r = begin; r < run_count_; ++r) {
      const int x0 = runs_[r].x0, x1 = runs_[r].x1;
      while (j < prev_end && runs_[j].x1 + 1 < x0)
        ++j;
      for (std::size_t k = j; k < prev_end && runs_[k].x0 <= x1 + 1; ++k)
        unite(static_cast<std::uint32_t>(r), static_cast<std::uint32_t>(k));
    }
    prev_begin = begin;
    prev_end = run_count_;
  }
}

const LabellingResult& Labeller::label(ImageView<const std::uint8_t> mask,
                                       const LabellingParams& params) {
  ++counters_.frames;
  result_ = LabellingResult{};
  if (!mask.same_shape(cap_.width, cap_.height) || params.min_pixels < 1) {
    ++counters_.rejected_frames;
    return result_;
  }
  extract_runs(mask, params.foreground);

  // Pass 2: roots in raster order (a root is the first run of its set) become raw components.
  std::uint32_t raw = 0;
  std::uint32_t fg_pixels = 0;
  for (std::size_t r = 0; r < run_count_; ++r) {
    const std::uint32_t root = find(static_cast<std::uint32_t>(r));
    const Run& run = runs_[r];
    std::uint32_t c;
    if (root == r) {
      c = raw++;
      count_[c] = 0;
      box_[c] = {run.x0, run.y, run.x1, run.y};
    } else {
      c = label_[root];
    }
    label_[r] = c;
    const std::uint32_t len = std::uint32_t{run.x1} - run.x0 + 1;
    count_[c] += len;
    fg_pixels += len;
    PixelBox& b = box_[c];
    b.x0 = std::min<int>(b.x0, run.x0);
    b.x1 = std::max<int>(b.x1, run.x1);
    b.y1 = run.y;  // rows come in order
  }
  result_.foreground_pixels = fg_pixels;
  result_.raw_components = raw;

  // Noise removal, then the overflow selection: keep the max_objects - 1 largest (ties: first
  // in raster order), merge the rest into the last slot.
  std::uint32_t survivors = 0;
  for (std::uint32_t c = 0; c < raw; ++c) {
    if (count_[c] < static_cast<std::uint32_t>(params.min_pixels)) {
      slot_[c] = kNoSlot;
      ++result_.noise_components;
      result_.noise_pixels += count_[c];
    } else {
      slot_[c] = kKeep;
      order_[survivors++] = c;
    }
  }
  const auto max_objects = static_cast<std::uint32_t>(cap_.max_objects);
  std::uint32_t slots = survivors;
  if (survivors > max_objects) {
    const std::uint32_t keep = max_objects - 1;
    auto larger = [this](std::uint32_t a, std::uint32_t b) {
      return count_[a] != count_[b] ? count_[a] > count_[b] : a < b;
    };
    if (keep > 0)
      std::nth_element(order_.begin(), order_.begin() + (keep - 1), order_.begin() + survivors,
                       larger);
    for (std::uint32_t k = keep; k < survivors; ++k)
      slot_[order_[k]] = kOverflow;
    result_.object_overflow = true;
    result_.merged_components = survivors - keep;
    slots = max_objects;
  }
  std::uint32_t next = 0;
  for (std::uint32_t c = 0; c < raw; ++c) {
    if (slot_[c] == kKeep)
      slot_[c] = next++;
    else if (slot_[c] == kOverflow)
      slot_[c] = slots - 1;
  }

  // Per slot: statistics, then runs grouped by slot (counting sort keeps raster order).
  for (std::uint32_t s = 0; s < slots; ++s) {
    components_[s] = Component{};
    components_[s].merged = 0;
    components_[s].box = {cap_.width, cap_.height, -1, -1};
    slot_runs_[s] = 0;
  }
  for (std::uint32_t c = 0; c < raw; ++c) {
    if (slot_[c] == kNoSlot) continue;
    Component& k = components_[slot_[c]];
    k.pixel_count += count_[c];
    ++k.merged;
    k.box.x0 = std::min(k.box.x0, box_[c].x0);
    k.box.y0 = std::min(k.box.y0, box_[c].y0);
    k.box.x1 = std::max(k.box.x1, box_[c].x1);
    k.box.y1 = std::max(k.box.y1, box_[c].y1);
  }
  if (result_.object_overflow) components_[slots - 1].overflow = true;
  for (std::size_t r = 0; r < run_count_; ++r) {
    const std::uint32_t s = slot_[label_[r]];
    if (s != kNoSlot) ++slot_runs_[s];
  }
  std::uint32_t offset = 0;
  for (std::uint32_t s = 0; s < slots; ++s) {
    const std::uint32_t n = slot_runs_[s];
    slot_runs_[s] = offset;
    components_[s].runs = std::span<const Run>(out_runs_.data() + offset, n);
    offset += n;
  }
  for (std::size_t r = 0; r < run_count_; ++r) {
    const std::uint32_t s = slot_[label_[r]];
    if (s != kNoSlot) out_runs_[slot_runs_[s]++] = runs_[r];
  }

  std::size_t pixel_offset = 0;
  for (std::uint32_t s = 0; s < slots; ++s) {
    Component& k = components_[s];
    // Pixel list, up to the capacity.
    const std::size_t cap = static_cast<std::size_t>(cap_.max_pixels_per_object);
    geo::Pixel* out = pixels_.data() + pixel_offset;
    std::size_t n = 0;
    for (const Run& run : k.runs) {
      for (int x = run.x0; x <= run.x1 && n < cap; ++x)
        out[n++] = {x, run.y};
      if (n == cap) break;
    }
    k.pixels = std::span<const geo::Pixel>(out, n);
    k.pixels_truncated = n < k.pixel_count;
    pixel_offset += n;
    finish_component(s);
    if (k.pixels_truncated) result_.pixel_overflow = true;
    if (k.silhouette_is_box) result_.hull_overflow = true;
    counters_.truncated_pixel_lists += k.pixels_truncated;
    counters_.box_silhouettes += k.silhouette_is_box;
  }
  result_.components = std::span<const Component>(components_.data(), slots);
  result_.ok = true;
  counters_.object_overflow_frames += result_.object_overflow;
  counters_.merged_components += result_.merged_components;
  counters_.noise_components += result_.noise_components;
  counters_.noise_pixels += result_.noise_pixels;
  return result_;
}

void Labeller::finish_component(std::size_t slot) {
  // The hull of the pixel centres is the hull of each row's leftmost and rightmost pixel.
  Component& k = components_[slot];
  std::size_t n = 0;
  for (std::size_t i = 0; i < k.runs.size();) {
    const int y = k.runs[i].y;
    const int left = k.runs[i].x0;
    while (i + 1 < k.runs.size() && k.runs[i + 1].y == y)
      ++i;
    hull_points_[n++] = {left, y};
    hull_points_[n++] = {k.runs[i].x1, y};
    ++i;
  }
  const std::size_t corners = geo::hull2d(std::span<geo::Pixel>(hull_points_.data(), n),
                                          std::span<geo::Pixel>(hull_out_.data(), n + 1));
  const std::size_t cap = static_cast<std::size_t>(cap_.max_hull_vertices);
  geo::Pixel* out = hulls_.data() + slot * cap;
  if (corners <= cap) {
    std::copy(hull_out_.begin(), hull_out_.begin() + static_cast<std::ptrdiff_t>(corners), out);
    k.silhouette = std::span<const geo::Pixel>(out, corners);
  } else {  // counter-clockwise in hull2d's sense (y up)
    out[0] = {k.box.x0, k.box.y0};
    out[1] = {k.box.x1, k.box.y0};
    out[2] = {k.box.x1, k.box.y1};
    out[3] = {k.box.x0, k.box.y1};
    k.silhouette = std::span<const geo::Pixel>(out, 4);
    k.silhouette_is_box = true;
  }
}

bool paint_labels(const LabellingResult& result, ImageView<std::int32_t> labels) {
  if (!result.ok || !labels.well_formed()) return false;
  for (const Component& k : result.components)
    for (const Run& r : k.runs)
      if (r.y >= labels.height || r.x1 >= labels.width) return false;
  std::fill(labels.pixels.begin(), labels.pixels.end(), 0);
  std::int32_t id = 0;
  for (const Component& k : result.components) {
    ++id;
    for (const Run& r : k.runs)
      for (int x = r.x0; x <= r.x1; ++x)
        labels.at(x, r.y) = id;
  }
  return true;
}

bool inside_silhouette(std::span<const geo::Pixel> corners, int x, int y) {
  const std::size_t n = corners.size();
  if (n == 0) return false;
  if (n == 1) return corners[0].x == x && corners[0].y == y;
  if (n == 2) {
    const geo::Pixel& a = corners[0];
    const geo::Pixel& b = corners[1];
    return cross(a, b, x, y) == 0 && x >= std::min(a.x, b.x) && x <= std::max(a.x, b.x) &&
           y >= std::min(a.y, b.y) && y <= std::max(a.y, b.y);
  }
  for (std::size_t i = 0; i < n; ++i)
    if (cross(corners[i], corners[(i + 1) % n], x, y) < 0) return false;
  return true;
}

}  // namespace vigil::pipeline
