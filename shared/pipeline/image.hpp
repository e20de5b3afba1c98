#pragma once
// Tiny fixed image views over caller-owned memory (row-major, stride = width), and the pixel
// classes of a segmentation image. Views never own or allocate: the pipeline's buffers are sized
// once at start-up and lent to the per-frame functions.
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

namespace vigil::pipeline {

template <class T>
struct ImageView {
  int width = 0;
  int height = 0;
  std::span<T> pixels;  // width * height elements, row-major

  ImageView() = default;
  ImageView(int w, int h, std::span<T> p) : width(w), height(h), pixels(p) {}
  // A view of mutable pixels is also a view of const pixels.
  template <class U>
  requires(std::is_same_v<const U, T> && !std::is_same_v<U, T>) ImageView(const ImageView<U>& o)
      : width(o.width), height(o.height), pixels(o.pixels) {}

  std::size_t size() const { return static_cast<std::size_t>(width) * height; }
  // Positive dimensions and exactly width * height pixels.
  bool well_formed() const { return width > 0 && height > 0 && pixels.size() == size(); }
  bool same_shape(int w, int h) const { return width == w && height == h && well_formed(); }
  T& at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }
  std::span<T> row(int y) const {
    return pixels.subspan(static_cast<std::size_t>(y) * width, static_cast<std::size_t>(width));
  }
};

// Classes of a segmentation image (one byte per pixel). kInvalid: the sensor gave no usable
// measurement (depth: invalid flag, non-finite or non-positive range; any camera: a rejected
// frame). Downstream treats an invalid ray as possibly occupied over its whole length (principle
// 1 of ARCHITECTURE.md), so invalid is never folded into background.
inline constexpr std::uint8_t kBackground = 0;
inline constexpr std::uint8_t kForeground = 1;
inline constexpr std::uint8_t kInvalid = 2;
// kRobot (B.a, robot_render.hpp): a foreground or invalid pixel explained by the robot's
// virtual detection (its surface, or its own shadow: whatever lies behind it along the ray). Not
// an unknown object; the robot's shadow is handed on as the robot's virtual detection instead
// (principle 2 of ARCHITECTURE.md).
inline constexpr std::uint8_t kRobot = 3;

}  // namespace vigil::pipeline
