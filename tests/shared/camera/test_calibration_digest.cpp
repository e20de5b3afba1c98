// The calibration digest a camera sends in its status (PROTOCOL.md 5.5.2): the byte layout and
// the digest of the page's example, which an independent implementation
// (calibration_digest_vector.py: struct.pack and the textbook CRC-32C) computes too; every part
// of the calibration changes it.
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "shared/camera/calibration_digest.hpp"
#include "tests/shared/camera/digest_test_util.hpp"

namespace vigil::cam {
namespace {

// PROTOCOL.md 5.5.2's example.
CameraModel example() {
  CameraModel m;
  m.type = SensorType::kPmd;
  m.intrinsics = {160, 120, 219.8, 219.5, 79.5, 59.5, -0.1, 0.01, 0.001, -0.002, 0.0};
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  m.camera_to_world = geo::Pose::Identity();
  m.camera_to_world.linear() = r;
  m.camera_to_world.translation() = Eigen::Vector3d(1.85, -0.5, 2.85);
  m.near_m = 0.1;
  m.far_m = 7.5;
  m.fps = 10.0;
  return m;
}

using test::i64_at;

TEST(CalibrationDigest, TheProtocolPagesExample) {
  const std::vector<std::byte> b = calibration_digest_bytes(example());
  ASSERT_EQ(b.size(), 220u);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(b.data()), 4), "VCC1");
  EXPECT_EQ(i64_at(b, 4), 0);                             // PMD
  EXPECT_EQ(i64_at(b, 12), 160);                          // width
  EXPECT_EQ(i64_at(b, 28), 219'800'000);                  // fx in µpx
  EXPECT_EQ(i64_at(b, 60), -100'000);                     // k1
  EXPECT_EQ(i64_at(b, 100 + 3 * 8), 1'850'000);           // camera_to_world row 0, translation
  EXPECT_EQ(i64_at(b, 100 + 10 * 8), -1'000'000);         // row 2, z axis
  EXPECT_EQ(i64_at(b, 212), 10'000'000);                  // fps last
  EXPECT_EQ(calibration_digest(example()), 0x1CCFF4B5u);  // calibration_digest_vector.py
}

TEST(CalibrationDigest, EveryPartOfTheCalibrationCounts) {
  const std::uint32_t base = calibration_digest(example());
  const std::vector<std::function<void(CameraModel&)>> changes = {
      [](CameraModel& m) { m.type = SensorType::kColour; },
      [](CameraModel& m) { m.intrinsics.width = 176; },
      [](CameraModel& m) { m.intrinsics.height = 144; },
      [](CameraModel& m) { m.intrinsics.fx += 1e-6; },
      [](CameraModel& m) { m.intrinsics.fy -= 0.5; },
      [](CameraModel& m) { m.intrinsics.cx += 1.0; },
      [](CameraModel& m) { m.intrinsics.cy += 1.0; },
      [](CameraModel& m) { m.intrinsics.k1 = 0.0; },
      [](CameraModel& m) { m.intrinsics.k2 += 1e-3; },
      [](CameraModel& m) { m.intrinsics.p1 = 0.0; },
      [](CameraModel& m) { m.intrinsics.p2 = 0.0; },
      [](CameraModel& m) { m.intrinsics.k3 = 1e-4; },
      [](CameraModel& m) { m.camera_to_world.translation().x() += 0.001; },
      [](CameraModel& m) { m.camera_to_world.translation().z() -= 1e-6; },
      [](CameraModel& m) {  // the same position, turned by 0.1 degree
        m.camera_to_world.linear() =
            m.camera_to_world.linear() *
            Eigen::AngleAxisd(0.1 * 3.14159265358979 / 180, Eigen::Vector3d::UnitY()).matrix();
      },
      [](CameraModel& m) { m.near_m = 0.2; },
      [](CameraModel& m) { m.far_m = 6.0; },
      [](CameraModel& m) { m.fps = 5.0; },
  };
  for (std::size_t i = 0; i < changes.size(); ++i) {
    CameraModel m = example();
    changes[i](m);
    EXPECT_NE(calibration_digest(m), base) << "change " << i;
  }
  // Below the quantum (1e-6) and what is not calibration (the preset's maximum range follows
  // from the type): the same digest.
  CameraModel m = example();
  m.intrinsics.fx += 1e-8;
  m.max_range_m = 5.0;
  EXPECT_EQ(calibration_digest(m), base);
}

TEST(CalibrationDigest, ThePresetsDifferAndNeverDigestToZero) {
  const geo::Pose pose = geo::Pose::Identity();
  EXPECT_NE(calibration_digest(pmd_vision_19k(pose)), calibration_digest(colour_firewire(pose)));
  EXPECT_NE(calibration_digest(pmd_vision_19k(pose)), 0u);
}

}  // namespace
}  // namespace vigil::cam
