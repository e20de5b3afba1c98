#pragma once
// A 32-bit digest of a camera's calibration (sensor type, image size, intrinsics, distortion,
// camera_to_world, view volume bounds, frame rate), as a camera sends it in its status
// (PROTOCOL.md 5.5.2). At levels 4 and 5 the board itself lifts its pixels, builds its cones
// and renders the robot with its own calibration; the gateway fuses those pieces as if they came
// from the calibration in its own copy of the camera file. A board flashed with another camera's
// file, or a stale calibration, would place its pieces wrongly without any other sign on the
// wire. CRC-32C finds such an accidental mismatch, not a forged one.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "shared/camera/camera_model.hpp"

namespace vigil::cam {

// The bytes the digest is the CRC of (PROTOCOL.md 5.5.2). O(1); allocates (start-up only).
std::vector<std::byte> calibration_digest_bytes(const CameraModel& m);

// CRC-32C of calibration_digest_bytes(m), never 0 (0 on the wire means "no digest").
std::uint32_t calibration_digest(const CameraModel& m);

}  // namespace vigil::cam
