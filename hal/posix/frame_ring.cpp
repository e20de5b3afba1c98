#include "hal/posix/frame_ring.hpp"

#include <stdexcept>
#include <string>

namespace vigil::posix {

FrameRing::FrameRing(hal::FrameKind kind, int width, int height, int size, bool with_amplitude) {
  if (size < 1 || size > kMaxRingSize) {
    throw std::invalid_argument("FrameRing: ring size must be in 1.." +
                                std::to_string(kMaxRingSize) + ", got " + std::to_string(size));
  }
  if (width < 1 || width > 65535 || height < 1 || height > 65535) {
    throw std::invalid_argument("FrameRing: image size must be in 1..65535, got " +
                                std::to_string(width) + "x" + std::to_string(height));
  }
  kind_ = kind;
  width_ = width;
  height_ = height;
  with_amplitude_ = with_amplitude;
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  const std::size_t slots = static_cast<std::size_t>(size);
  bytes_.assign(n * slots, 0);
  if (kind == hal::FrameKind::kDepth) {
    range_.assign(n * slots, 0.0f);
    if (with_amplitude) amplitude_.assign(n * slots, 0.0f);
  }
  frames_.resize(slots);
  lent_.assign(slots, false);
  for (int s = 0; s < size; ++s)
    restore(s);
}

void FrameRing::restore(int i) {
  const auto s = static_cast<std::size_t>(i);
  const std::size_t n = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
  hal::Frame& f = frames_[s];
  f.kind = kind_;
  f.width = width_;
  f.height = height_;
  f.slot = i;
  const std::span<std::uint8_t> plane(bytes_.data() + s * n, n);
  if (kind_ == hal::FrameKind::kDepth) {
    f.range_m = std::span<float>(range_.data() + s * n, n);
    f.amplitude =
        with_amplitude_ ? std::span<float>(amplitude_.data() + s * n, n) : std::span<float>();
    f.confidence = plane;
    f.bayer = {};
  } else {
    f.range_m = {};
    f.amplitude = {};
    f.confidence = {};
    f.bayer = plane;
  }
}

hal::Frame* FrameRing::acquire() {
  const int n = size();
  for (int i = 0; i < n; ++i) {
    const int s = (next_ + i) % n;
    if (lent_[static_cast<std::size_t>(s)]) continue;
    lent_[static_cast<std::size_t>(s)] = true;
    ++lent_count_;
    next_ = (s + 1) % n;
    restore(s);
    return &frames_[static_cast<std::size_t>(s)];
  }
  return nullptr;
}

int FrameRing::index_of(const hal::Frame& frame) const {
  for (std::size_t s = 0; s < frames_.size(); ++s) {
    if (&frames_[s] == &frame) return static_cast<int>(s);
  }
  return -1;
}

int FrameRing::lent_index(const hal::Frame& frame) const {
  const int s = index_of(frame);
  return s >= 0 && lent_[static_cast<std::size_t>(s)] ? s : -1;
}

bool FrameRing::release(hal::Frame& frame) {
  const int s = index_of(frame);
  if (s < 0 || !lent_[static_cast<std::size_t>(s)]) {
    ++usage_errors_;
    return false;
  }
  lent_[static_cast<std::size_t>(s)] = false;
  --lent_count_;
  frame.slot = s;  // the application may have scribbled on it
  return true;
}

}  // namespace vigil::posix
