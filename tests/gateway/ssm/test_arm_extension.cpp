// Arm extension from collision geometry, with hand-computed reaches.
#include "gateway/ssm/arm_extension.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace vigil::ssm {
namespace {

TEST(ArmExtension, CapsuleSphereAndBox) {
  robot::KinematicModel model;
  model.base_to_world = geo::Pose::Identity();
  model.base_to_world.translation() = geo::Vec3(1.0, 0.0, 0.5);  // the base axis is x=1, y=0
  robot::RobotGeometry g;
  g.count = 1;
  g.primitives[0].kind = robot::PrimitiveKind::kCapsule;
  g.primitives[0].capsule = {geo::Vec3(1.0, 0.0, 0.5), geo::Vec3(2.5, 0.0, 1.0), 0.1};
  EXPECT_NEAR(arm_reach_m(model, g), 1.6, 1e-12);  // 1.5 + 0.1
  EXPECT_NEAR(arm_extension(model, g, 2.0), 0.8, 1e-12);
  g.count = 2;
  g.primitives[1].kind = robot::PrimitiveKind::kBox;
  g.primitives[1].box.pose = geo::Pose::Identity();
  g.primitives[1].box.pose.translation() = geo::Vec3(2.0, 1.0, 0.0);
  g.primitives[1].box.half_extents = geo::Vec3(0.5, 0.5, 0.5);
  EXPECT_NEAR(arm_reach_m(model, g), std::hypot(1.5, 1.5), 1e-12);  // corner (2.5, 1.5)
  EXPECT_DOUBLE_EQ(arm_extension(model, g, 1.0), 1.0);              // clamped
  g.count = 3;
  g.primitives[2].kind = robot::PrimitiveKind::kSphere;
  g.primitives[2].sphere = {geo::Vec3(1.0, -3.0, 0.0), 0.5};
  EXPECT_NEAR(arm_reach_m(model, g), 3.5, 1e-12);
  g.primitives[2].sphere.center.x() = std::nan("");
  EXPECT_TRUE(std::isnan(arm_extension(model, g, 2.0)));
}

}  // namespace
}  // namespace vigil::ssm
