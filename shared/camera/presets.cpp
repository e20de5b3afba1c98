// Sensor presets of the paper (Fischer & Henrich, ICDSC 2009): PMD vision 19k depth camera and
// FireWire colour camera. Nominal optics, no distortion: a calibration overrides the intrinsics.
#include <cmath>
#include <numbers>

#include "shared/camera/camera_model.hpp"

namespace vigil::cam {
namespace {

// Square pixels; the horizontal aperture spans the sensor area (width pixels, whose outer edges
// are at -0.5 and width - 0.5), so fx = (width / 2) / tan(aperture / 2).
Intrinsics nominal(int width, int height, double horizontal_aperture_deg) {
  Intrinsics k;
  k.width = width;
  k.height = height;
  const double half = 0.5 * horizontal_aperture_deg * std::numbers::pi / 180.0;
  k.fx = 0.5 * width / std::tan(half);
  k.fy = k.fx;
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

}  // namespace

CameraModel pmd_vision_19k(const geo::Pose& camera_to_world) {
  CameraModel m;
  m.type = SensorType::kPmd;
  m.intrinsics = nominal(160, 120, 40.0);
  m.camera_to_world = camera_to_world;
  m.near_m = 0.1;
  m.far_m = 7.5;        // unambiguous range of the 20 MHz modulation: c / (2 f) = 7.5 m
  m.max_range_m = 7.5;  // beyond it the phase wraps: depth is not trustworthy
  m.fps = 10.0;
  return m;
}

CameraModel colour_firewire(const geo::Pose& camera_to_world) {
  CameraModel m;
  m.type = SensorType::kColour;
  m.intrinsics = nominal(640, 480, 90.0);
  m.camera_to_world = camera_to_world;
  m.near_m = 0.1;
  m.far_m = 10.0;  // covers any workcell of the paper's scale; no sensor range limit
  m.fps = 30.0;
  return m;
}

}  // namespace vigil::cam
