#pragma once
// Per-pixel unit world rays of a camera, precomputed once at start-up by the renderers.
#include <vector>

#include "shared/camera/camera_model.hpp"
#include "shared/geometry/types.hpp"

namespace vigil::sim {

// Unit world direction of each pixel centre's ray, row-major (width * height), for valid
// intrinsics. Throws std::invalid_argument("<who>: camera model gives no ray for pixel (x, y)")
// where the model gives a zero or non-finite ray. Allocates: start-up only.
std::vector<geo::Vec3> unit_pixel_rays(const cam::CameraModel& cam, const char* who);

}  // namespace vigil::sim
