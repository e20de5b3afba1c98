#include "shared/camera/calibration_digest.hpp"

#include <array>

#include "shared/camera/digest_bytes.hpp"
#include "shared/wire/crc32c.hpp"

namespace vigil::cam {

std::vector<std::byte> calibration_digest_bytes(const CameraModel& m) {
  constexpr std::array<char, 4> kTag = {'V', 'C', 'C', '1'};
  std::vector<std::byte> out;
  out.reserve(4 + 27 * 8);
  for (char c : kTag)
    out.push_back(static_cast<std::byte>(c));
  const Intrinsics& k = m.intrinsics;
  // The type also fixes what a camera file cannot set (the preset's maximum range).
  digest::put_i64(out, m.type == SensorType::kPmd ? 0 : 1);
  digest::put_i64(out, k.width);
  digest::put_i64(out, k.height);
  for (double v : {k.fx, k.fy, k.cx, k.cy, k.k1, k.k2, k.p1, k.p2, k.k3})
    digest::put_q(out, v);
  const Eigen::Matrix4d t = m.camera_to_world.matrix();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c)
      digest::put_q(out, t(r, c));
  }
  digest::put_q(out, m.near_m);
  digest::put_q(out, m.far_m);
  digest::put_q(out, m.fps);
  return out;
}

std::uint32_t calibration_digest(const CameraModel& m) {
  const std::uint32_t crc = wire::crc32c(calibration_digest_bytes(m));
  return crc == 0 ? 1u : crc;
}

}  // namespace vigil::cam
