#include "shared/pipeline/mask_morphology.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <stdexcept>

namespace vigil::pipeline {
namespace {

constexpr std::uint64_t kOnes = ~std::uint64_t{0};
constexpr std::uint64_t kLow = 0x0101010101010101ull;

// Bit j of the result is 1 when byte j of the little-endian word v equals kForeground. Exact
// per-byte zero test (no carry crosses a byte), then the bytes' flags gathered by one multiply:
// flag j sits at bit 8j and the factor's bit 56 - 7j moves it to bit 56 + j; no two partial
// products share a bit, so nothing carries into the top byte.
std::uint64_t foreground_bits8(std::uint64_t v) {
  const std::uint64_t t = v ^ (kLow * kForeground);  // zero bytes where foreground
  const std::uint64_t nonzero = ((t & 0x7F7F7F7F7F7F7F7Full) + 0x7F7F7F7F7F7F7F7Full) | t;
  const std::uint64_t zero = (~nonzero >> 7) & kLow;
  return (zero * 0x0102040810204080ull) >> 56;
}

std::uint64_t load8(const std::uint8_t* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  if constexpr (std::endian::native == std::endian::big) v = __builtin_bswap64(v);
  return v;
}

}  // namespace

MaskMorphology::MaskMorphology(int width, int height) : width_(width), height_(height) {
  if (width <= 0 || height <= 0)
    throw std::invalid_argument("MaskMorphology: image size must be positive");
  words_ = (width + 63) / 64;
  const int tail = width % 64;
  last_valid_ = tail == 0 ? kOnes : (std::uint64_t{1} << tail) - 1;
  const std::size_t n = static_cast<std::size_t>(words_) * static_cast<std::size_t>(height);
  original_.assign(n, 0);
  a_.assign(n, 0);
  b_.assign(n, 0);
  horizontal_.assign(n, 0);
}

void MaskMorphology::pack(ImageView<const std::uint8_t> classes) {
  for (int y = 0; y < height_; ++y) {
    const std::uint8_t* row = classes.row(y).data();
    std::uint64_t* out = original_.data() + static_cast<std::size_t>(y) * words_;
    for (int w = 0; w < words_; ++w) {
      const int x0 = w * 64;
      const int n = std::min(64, width_ - x0);
      std::uint64_t bits = 0;
      int j = 0;
      for (; j + 8 <= n; j += 8) {
        const std::uint64_t v = load8(row + x0 + j);
        if (v != 0) bits |= foreground_bits8(v) << j;  // mostly background: skip cheaply
      }
      for (; j < n; ++j)
        bits |= std::uint64_t{row[x0 + j] == kForeground} << j;
      out[w] = bits;
    }
  }
}

void MaskMorphology::step(const std::vector<std::uint64_t>& src, std::vector<std::uint64_t>& dst,
                          bool erode) {
  // Bit x of a word is pixel x of its 64-pixel block (LSB = leftmost), so the left neighbour's
  // bit moves in with << 1 and the right neighbour's with >> 1. Outside the image: background
  // for dilation, foreground for erosion (pad bits of the last word too).
  const std::uint64_t outside = erode ? kOnes : 0;
  const std::uint64_t pad = erode ? ~last_valid_ : 0;
  for (int y = 0; y < height_; ++y) {
    const std::uint64_t* s = src.data() + static_cast<std::size_t>(y) * words_;
    std::uint64_t* h = horizontal_.data() + static_cast<std::size_t>(y) * words_;
    auto word = [&](int w) { return w == words_ - 1 ? (s[w] | pad) : s[w]; };
    for (int w = 0; w < words_; ++w) {
      const std::uint64_t cur = word(w);
      const std::uint64_t prev = w == 0 ? outside : s[w - 1];
      const std::uint64_t next = w == words_ - 1 ? outside : word(w + 1);
      const std::uint64_t left = (cur << 1) | (prev >> 63);
      const std::uint64_t right = (cur >> 1) | (next << 63);
      h[w] = erode ? (cur & left & right) : (cur | left | right);
    }
  }
  for (int y = 0; y < height_; ++y) {
    const std::uint64_t* h = horizontal_.data() + static_cast<std::size_t>(y) * words_;
    const std::uint64_t* up = y > 0 ? h - words_ : nullptr;
    const std::uint64_t* down = y + 1 < height_ ? h + words_ : nullptr;
    std::uint64_t* d = dst.data() + static_cast<std::size_t>(y) * words_;
    for (int w = 0; w < words_; ++w) {
      const std::uint64_t u = up ? up[w] : outside;
      const std::uint64_t v = down ? down[w] : outside;
      d[w] = erode ? (h[w] & u & v) : (h[w] | u | v);
    }
    d[words_ - 1] &= last_valid_;  // pad bits stay 0 in every stored plane
  }
}

MorphologyResult MaskMorphology::apply(ImageView<std::uint8_t> classes,
                                       const MorphologyOptions& options) {
  MorphologyResult result;
  if (!classes.same_shape(width_, height_) || options.dilate_px < 0 || options.dilate_px > 8)
    return result;
  if (!options.opening && !options.closing && options.dilate_px == 0) return result;

  pack(classes);
  const std::vector<std::uint64_t>* src = &original_;
  std::vector<std::uint64_t>* dst = &a_;
  auto run = [&](bool erode) {
    step(*src, *dst, erode);
    src = dst;
    dst = dst == &a_ ? &b_ : &a_;
  };
  if (options.opening) {
    run(true);
    run(false);
  }
  if (options.closing) {
    run(false);
    run(true);
  }
  for (int i = 0; i < options.dilate_px; ++i)
    run(false);

  // Write back only the pixels that changed (usually few): iterate the differing bits.
  const std::vector<std::uint64_t>& out = *src;
  for (int y = 0; y < height_; ++y) {
    const std::size_t base = static_cast<std::size_t>(y) * words_;
    std::uint8_t* row = classes.row(y).data();
    for (int w = 0; w < words_; ++w) {
      std::uint64_t diff = out[base + w] ^ original_[base + w];
      while (diff != 0) {
        const int bit = std::countr_zero(diff);
        diff &= diff - 1;
        std::uint8_t& c = row[w * 64 + bit];
        if (c == kBackground) {  // set in out: added
          c = kForeground;
          ++result.added;
        } else if (c == kForeground) {  // cleared in out: removed
          c = kBackground;
          ++result.removed;
        }
      }
    }
  }
  return result;
}

}  // namespace vigil::pipeline
