#pragma once
// Frames as the simulated sensors deliver them. Renderers write into caller-owned buffers (the
// HAL's capture ring, allocated at start-up), so rendering a frame allocates nothing.
#include <cstddef>
#include <cstdint>
#include <span>

namespace vigil::sim {

// PMD time-of-flight frame, row-major width x height. Range is radial (metres from the focal
// point along the pixel's ray), as the sensor measures it. Invalid pixels (beyond range, grazing
// angle, low amplitude) have valid = 0 and range = 0.
struct DepthFrameView {
  int width = 0;
  int height = 0;
  std::span<float> range_m;
  std::span<float> amplitude;      // 0..1 (normalised modulation amplitude)
  std::span<std::uint8_t> valid;   // 1 = valid measurement (the sensor's confidence flag)
  std::span<std::uint16_t> truth;  // ground truth id per pixel (scene.hpp); tests only
};

// Colour frame: raw 8-bit Bayer mosaic, RGGB (row 0: R G R G..., row 1: G B G B...).
struct BayerFrameView {
  int width = 0;
  int height = 0;
  std::span<std::uint8_t> raw;
  std::span<std::uint16_t> truth;  // ground truth id per pixel; tests only
};

// Checks of a caller's frame against the camera a renderer was built for; `who` prefixes the
// message ("DepthRenderer::render"). Throw std::invalid_argument on a mismatch.
void check_frame_size(const char* who, int width, int height, int cam_width, int cam_height);
void check_frame_span(const char* who, std::size_t got, std::size_t want, const char* name);

}  // namespace vigil::sim
