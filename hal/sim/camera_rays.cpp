#include "hal/sim/camera_rays.hpp"

#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>

namespace vigil::sim {

std::vector<geo::Vec3> unit_pixel_rays(const cam::CameraModel& cam, const char* who) {
  const int width = cam.intrinsics.width;
  const int height = cam.intrinsics.height;
  std::vector<geo::Vec3> rays(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const geo::Vec3 d = cam.ray_world(geo::Vec2(x, y));
      const double len = d.norm();
      if (!std::isfinite(len) || len == 0.0)
        throw std::invalid_argument(std::string(who) + ": camera model gives no ray for pixel (" +
                                    std::to_string(x) + ", " + std::to_string(y) + ")");
      rays[static_cast<std::size_t>(y) * width + x] = d / len;
    }
  }
  return rays;
}

}  // namespace vigil::sim
