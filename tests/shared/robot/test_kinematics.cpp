// Forward kinematics and world-frame collision geometry against hand-computed poses.
#define VIGIL_DEFINE_ALLOC_COUNTER  // the only definition in robot_tests
#include "tests/support/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "shared/robot/kinematic_model.hpp"
#include "shared/robot/urdf_loader.hpp"

namespace vigil::robot {
namespace {

using geo::Mat3;
using geo::Pose;
using geo::Vec3;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kTol = 1e-12;

const KinematicModel& rx160() {
  static const KinematicModel m =
      load_urdf(std::string(VIGIL_SOURCE_DIR) + "/shared/robot/urdf/staubli_rx160.urdf");
  return m;
}

int link_index(const KinematicModel& m, const char* name) {
  for (int i = 0; i < m.link_count; ++i) {
    if (std::strcmp(m.links[i].name.data(), name) == 0) return i;
  }
  ADD_FAILURE() << "no link " << name;
  return 0;
}

LinkPoses fk(const KinematicModel& m, std::vector<double> q_deg) {
  for (double& v : q_deg)
    v *= kDeg;
  LinkPoses poses;
  EXPECT_TRUE(forward_kinematics(m, q_deg, poses));
  return poses;
}

void expect_position(const Pose& p, const Vec3& expected, double tol = kTol) {
  EXPECT_LT((p.translation() - expected).norm(), tol)
      << "got " << p.translation().transpose() << ", expected " << expected.transpose();
}

// Columns of the rotation: the link's x, y, z axes in the world frame.
void expect_axes(const Pose& p, const Vec3& x, const Vec3& y, const Vec3& z) {
  EXPECT_LT((p.linear().col(0) - x).norm(), kTol) << p.linear();
  EXPECT_LT((p.linear().col(1) - y).norm(), kTol) << p.linear();
  EXPECT_LT((p.linear().col(2) - z).norm(), kTol) << p.linear();
}

TEST(Rx160Kinematics, ZeroPoseIsTheUprightArm) {
  const KinematicModel& m = rx160();
  const LinkPoses p = fk(m, {0, 0, 0, 0, 0, 0});
  // All joint origins stack up along z, with the 0.15 m shoulder offset in x:
  // tool0 at (0.15, 0, 0.55 + 0.825 + 0.625 + 0.11) = (0.15, 0, 2.11), axes = world axes.
  expect_position(p.link_to_world[link_index(m, "base_link")], Vec3(0, 0, 0));
  expect_position(p.link_to_world[link_index(m, "link_1")], Vec3(0, 0, 0.55));
  expect_position(p.link_to_world[link_index(m, "link_2")], Vec3(0.15, 0, 0.55));
  expect_position(p.link_to_world[link_index(m, "link_3")], Vec3(0.15, 0, 1.375));
  expect_position(p.link_to_world[link_index(m, "link_4")], Vec3(0.15, 0, 1.375));
  expect_position(p.link_to_world[link_index(m, "link_5")], Vec3(0.15, 0, 2.0));
  expect_position(p.link_to_world[link_index(m, "link_6")], Vec3(0.15, 0, 2.11));
  const Pose& tool = p.link_to_world[link_index(m, "tool0")];
  expect_position(tool, Vec3(0.15, 0, 2.11));
  expect_axes(tool, Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ());
}

TEST(Rx160Kinematics, Joint2At90DegreesLaysTheArmForward) {
  const KinematicModel& m = rx160();
  const LinkPoses p = fk(m, {0, 90, 0, 0, 0, 0});
  // Ry(+90 deg) turns local z into world +x: everything above the shoulder (0.15, 0, 0.55)
  // points along +x: elbow at 0.15 + 0.825 = 0.975, wrist at 1.6, tool0 at 1.71, height 0.55.
  // Tool axes: x -> Ry(90) x = (0, 0, -1), y stays, z -> (1, 0, 0).
  expect_position(p.link_to_world[link_index(m, "link_3")], Vec3(0.975, 0, 0.55));
  expect_position(p.link_to_world[link_index(m, "link_5")], Vec3(1.6, 0, 0.55));
  const Pose& tool = p.link_to_world[link_index(m, "tool0")];
  expect_position(tool, Vec3(1.71, 0, 0.55));
  expect_axes(tool, Vec3(0, 0, -1), Vec3(0, 1, 0), Vec3(1, 0, 0));
}

TEST(Rx160Kinematics, Joint1At90DegreesTurnsTheArmToY) {
  const KinematicModel& m = rx160();
  const LinkPoses p = fk(m, {90, 0, 0, 0, 0, 0});
  // Rz(+90 deg): x -> y, so the shoulder offset points along +y: tool0 at (0, 0.15, 2.11),
  // tool axes x -> (0, 1, 0), y -> (-1, 0, 0), z stays.
  expect_position(p.link_to_world[link_index(m, "link_2")], Vec3(0, 0.15, 0.55));
  const Pose& tool = p.link_to_world[link_index(m, "tool0")];
  expect_position(tool, Vec3(0, 0.15, 2.11));
  expect_axes(tool, Vec3(0, 1, 0), Vec3(-1, 0, 0), Vec3(0, 0, 1));
}

TEST(Rx160Kinematics, CombinedShoulderElbowWrist) {
  const KinematicModel& m = rx160();
  // q = (90, 90, -90, 0, 90, 0) deg. In link_1's frame (origin at (0, 0, 0.55)):
  //   shoulder (0.15, 0, 0); joint_2 Ry(90): upper arm along +x -> elbow (0.975, 0, 0);
  //   joint_3 Ry(-90): cumulative Ry(0), forearm along +z -> wrist (0.975, 0, 0.625);
  //   joint_5 Ry(90): cumulative Ry(90), flange along +x -> tool0 (1.085, 0, 0.625).
  // joint_1 Rz(90) maps (x, y, z) -> (-y, x, z): wrist (0, 0.975, 1.175), tool0
  // (0, 1.085, 1.175). Tool axes Rz(90) Ry(90): x = Rz(90) (0, 0, -1) = (0, 0, -1),
  // y = Rz(90) (0, 1, 0) = (-1, 0, 0), z = Rz(90) (1, 0, 0) = (0, 1, 0).
  const LinkPoses p = fk(m, {90, 90, -90, 0, 90, 0});
  expect_position(p.link_to_world[link_index(m, "link_3")], Vec3(0, 0.975, 0.55));
  expect_position(p.link_to_world[link_index(m, "link_5")], Vec3(0, 0.975, 1.175));
  const Pose& tool = p.link_to_world[link_index(m, "tool0")];
  expect_position(tool, Vec3(0, 1.085, 1.175));
  expect_axes(tool, Vec3(0, 0, -1), Vec3(-1, 0, 0), Vec3(0, 1, 0));
}

TEST(Rx160Kinematics, CombinedWristRotations) {
  const KinematicModel& m = rx160();
  // q = (0, 0, 0, 90, 90, 90) deg: arm upright, wrist centre (0.15, 0, 2.0). Cumulative
  // rotation after joint_6: Rz(90) Ry(90) Rz(90). Flange direction R z = Rz(90) Ry(90) z =
  // Rz(90) x = (0, 1, 0): tool0 at (0.15, 0.11, 2.0). Tool x = Rz(90) Ry(90) Rz(90) x =
  // Rz(90) Ry(90) y = Rz(90) y = (-1, 0, 0); y = z cross x = (0, 0, 1).
  const LinkPoses p = fk(m, {0, 0, 0, 90, 90, 90});
  const Pose& tool = p.link_to_world[link_index(m, "tool0")];
  expect_position(tool, Vec3(0.15, 0.11, 2.0));
  expect_axes(tool, Vec3(-1, 0, 0), Vec3(0, 0, 1), Vec3(0, 1, 0));
}

TEST(Rx160Kinematics, NonRightAngles) {
  const KinematicModel& m = rx160();
  // q = (0, 30, 60, 0, 0, 0) deg: upper arm along Ry(30) z = (0.5, 0, 0.8660254):
  //   elbow = (0.15, 0, 0.55) + 0.825 (0.5, 0, 0.8660254) = (0.5625, 0, 1.2644710);
  //   forearm along Ry(90) z = +x: wrist (1.1875, 0, 1.2644710), tool0 (1.2975, 0, 1.2644710).
  const LinkPoses p = fk(m, {0, 30, 60, 0, 0, 0});
  const double z = 0.55 + 0.825 * std::sqrt(3.0) / 2.0;
  EXPECT_NEAR(z, 1.2644710, 1e-7);
  expect_position(p.link_to_world[link_index(m, "link_3")], Vec3(0.5625, 0, z));
  expect_position(p.link_to_world[link_index(m, "link_5")], Vec3(1.1875, 0, z));
  expect_position(p.link_to_world[link_index(m, "tool0")], Vec3(1.2975, 0, z));
}

TEST(Rx160Kinematics, BasePoseIsApplied) {
  KinematicModel m = rx160();
  // Base at (1, 2, 0) turned by 180 deg about z: the zero-pose tool0 (0.15, 0, 2.11) becomes
  // (1 - 0.15, 2, 2.11), its x axis -x.
  m.base_to_world = Pose::Identity();
  m.base_to_world.translate(Vec3(1, 2, 0));
  m.base_to_world.rotate(Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitZ()));
  const LinkPoses p = fk(m, {0, 0, 0, 0, 0, 0});
  const Pose& tool = p.link_to_world[link_index(m, "tool0")];
  expect_position(tool, Vec3(0.85, 2, 2.11));
  expect_axes(tool, Vec3(-1, 0, 0), Vec3(0, -1, 0), Vec3(0, 0, 1));
}

TEST(Rx160Kinematics, RotationsStayOrthonormal) {
  const KinematicModel& m = rx160();
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> angle(-270.0, 270.0);
  for (int i = 0; i < 1000; ++i) {
    const LinkPoses p =
        fk(m, {angle(rng), angle(rng), angle(rng), angle(rng), angle(rng), angle(rng)});
    for (int l = 0; l < m.link_count; ++l) {
      const Mat3 r = p.link_to_world[l].linear();
      ASSERT_LT((r.transpose() * r - Mat3::Identity()).norm(), 1e-12);
      ASSERT_NEAR(r.determinant(), 1.0, 1e-12);
    }
    // Joint origins keep their distances whatever the angles: shoulder-elbow 0.825, elbow-wrist
    // 0.625, wrist-flange 0.11.
    const auto pos = [&](const char* n) { return p.link_to_world[link_index(m, n)].translation(); };
    ASSERT_NEAR((pos("link_3") - pos("link_2")).norm(), 0.825, 1e-12);
    ASSERT_NEAR((pos("link_5") - pos("link_4")).norm(), 0.625, 1e-12);
    ASSERT_NEAR((pos("link_6") - pos("link_5")).norm(), 0.11, 1e-12);
    ASSERT_NEAR(pos("link_2").z(), 0.55, 1e-12);  // the shoulder only turns about axis 1
  }
}

TEST(Rx160Kinematics, BadJointVectorIsRefused) {
  const KinematicModel& m = rx160();
  LinkPoses p;
  const std::vector<double> short_q{0, 0, 0, 0, 0};
  EXPECT_FALSE(forward_kinematics(m, short_q, p));
  EXPECT_TRUE(std::isnan(p.link_to_world[0].translation().x()));
  const std::vector<double> long_q(7, 0.0);
  EXPECT_FALSE(forward_kinematics(m, long_q, p));
  const std::vector<double> nan_q{0, 0, std::nan(""), 0, 0, 0};
  EXPECT_FALSE(forward_kinematics(m, nan_q, p));
  EXPECT_TRUE(std::isnan(p.link_to_world[3].translation().z()));
  const std::vector<double> ok{0, 0, 0, 0, 0, 0};
  EXPECT_TRUE(forward_kinematics(m, ok, p));
}

// ---- a hand-built model: prismatic joint, fixed branch, every primitive kind ---------------

KinematicModel hand_model() {
  KinematicModel m;
  const auto name = [](const char* s) {
    Name n{};
    std::strncpy(n.data(), s, n.size() - 1);
    return n;
  };
  m.link_count = 4;
  m.links[0] = {name("root"), -1};
  m.links[1] = {name("slider"), 0};
  m.links[2] = {name("bracket"), 1};
  m.links[3] = {name("arm"), 2};
  m.joint_count = 3;
  m.dof = 2;
  Joint& slide = m.joints[0];  // along x, 1 m above the root
  slide.name = name("slide");
  slide.type = JointType::kPrismatic;
  slide.parent_link = 0;
  slide.child_link = 1;
  slide.origin = Pose(Eigen::Translation3d(0, 0, 1));
  slide.axis = Vec3::UnitX();
  slide.q_index = 0;
  Joint& fixed = m.joints[1];  // a fixed branch off the root
  fixed.name = name("bracket_mount");
  fixed.type = JointType::kFixed;
  fixed.parent_link = 0;
  fixed.child_link = 2;
  fixed.origin = Pose(Eigen::Translation3d(0, 1, 0));
  Joint& turn = m.joints[2];  // about z, 1 m along x of the slider
  turn.name = name("turn");
  turn.type = JointType::kRevolute;
  turn.parent_link = 1;
  turn.child_link = 3;
  turn.origin = Pose(Eigen::Translation3d(1, 0, 0));
  turn.axis = Vec3::UnitZ();
  turn.q_index = 1;
  m.links[3].parent_joint = 2;
  m.links[2].parent_joint = 1;
  m.primitive_count = 3;
  m.primitives[0] = {PrimitiveKind::kCapsule, 3,           Vec3(0, 0, 0), Vec3(0.5, 0, 0), 0.1,
                     Pose::Identity(),        Vec3::Zero()};
  m.primitives[1] = {PrimitiveKind::kSphere, 2,           Vec3(0, 0, 0.2), Vec3::Zero(), 0.3,
                     Pose::Identity(),       Vec3::Zero()};
  Pose box_pose(Eigen::Translation3d(0.2, 0, 0));
  m.primitives[2] = {PrimitiveKind::kBox, 1, Vec3::Zero(), Vec3::Zero(), 0, box_pose,
                     Vec3(0.1, 0.2, 0.3)};
  return m;
}

TEST(HandModelKinematics, PrismaticRevoluteAndFixedBranch) {
  const KinematicModel m = hand_model();
  LinkPoses p;
  const std::vector<double> q{0.5, 90 * kDeg};
  ASSERT_TRUE(forward_kinematics(m, q, p));
  // slider: (0, 0, 1) + 0.5 x = (0.5, 0, 1); arm: slider + (1, 0, 0), turned Rz(90);
  // bracket: fixed at (0, 1, 0).
  expect_position(p.link_to_world[1], Vec3(0.5, 0, 1));
  expect_position(p.link_to_world[2], Vec3(0, 1, 0));
  expect_position(p.link_to_world[3], Vec3(1.5, 0, 1));
  expect_axes(p.link_to_world[3], Vec3(0, 1, 0), Vec3(-1, 0, 0), Vec3(0, 0, 1));

  RobotGeometry g;
  ASSERT_TRUE(world_geometry(m, p, g));
  ASSERT_EQ(g.count, 3);
  // Capsule on the arm from its origin 0.5 m along its x = world +y.
  ASSERT_EQ(g.primitives[0].kind, PrimitiveKind::kCapsule);
  EXPECT_EQ(g.primitives[0].link, 3);
  EXPECT_LT((g.primitives[0].capsule.a - Vec3(1.5, 0, 1)).norm(), kTol);
  EXPECT_LT((g.primitives[0].capsule.b - Vec3(1.5, 0.5, 1)).norm(), kTol);
  EXPECT_EQ(g.primitives[0].capsule.radius, 0.1);
  // Sphere on the bracket: (0, 1, 0.2).
  ASSERT_EQ(g.primitives[1].kind, PrimitiveKind::kSphere);
  EXPECT_LT((g.primitives[1].sphere.center - Vec3(0, 1, 0.2)).norm(), kTol);
  EXPECT_EQ(g.primitives[1].sphere.radius, 0.3);
  // Box on the slider, 0.2 m along x: centre (0.7, 0, 1), axes = world axes.
  ASSERT_EQ(g.primitives[2].kind, PrimitiveKind::kBox);
  expect_position(g.primitives[2].box.pose, Vec3(0.7, 0, 1));
  EXPECT_EQ(g.primitives[2].box.half_extents, Vec3(0.1, 0.2, 0.3));
}

TEST(HandModelKinematics, MalformedModelIsRefused) {
  KinematicModel m = hand_model();
  LinkPoses p;
  const std::vector<double> q{0.0, 0.0};
  m.joints[2].parent_link = 3;  // its own child: not a tree in order
  EXPECT_FALSE(forward_kinematics(m, q, p));
  m = hand_model();
  m.joints[0].q_index = 5;
  EXPECT_FALSE(forward_kinematics(m, q, p));
  m = hand_model();
  m.primitives[1].link = 9;
  ASSERT_TRUE(forward_kinematics(hand_model(), q, p));
  RobotGeometry g;
  EXPECT_FALSE(world_geometry(m, p, g));
  EXPECT_TRUE(std::isnan(g.primitives[1].sphere.center.x()));
}

// ---- world geometry of the RX160 -----------------------------------------------------------

double segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

TEST(Rx160Geometry, FollowsTheLinks) {
  const KinematicModel& m = rx160();
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> angle(-150.0, 150.0);
  RobotGeometry g;
  for (int i = 0; i < 200; ++i) {
    const LinkPoses p =
        fk(m, {angle(rng), angle(rng), angle(rng), angle(rng), angle(rng), angle(rng)});
    ASSERT_TRUE(world_geometry(m, p, g));
    ASSERT_EQ(g.count, m.primitive_count);
    const auto pos = [&](const char* n) { return p.link_to_world[link_index(m, n)].translation(); };
    for (int k = 0; k < g.count; ++k) {
      const WorldPrimitive& w = g.primitives[k];
      if (w.link == link_index(m, "link_4")) {
        // The forearm capsule runs from the elbow (joint_4 origin) to the wrist (joint_5 origin).
        ASSERT_EQ(w.kind, PrimitiveKind::kCapsule);
        EXPECT_LT((w.capsule.a - pos("link_4")).norm(), 1e-12);
        EXPECT_LT((w.capsule.b - pos("link_5")).norm(), 1e-12);
      }
      if (w.link == link_index(m, "link_2")) {
        // The upper arm capsule is parallel to shoulder -> elbow, 0.26 m beside it, and as long.
        ASSERT_EQ(w.kind, PrimitiveKind::kCapsule);
        const Vec3 arm = pos("link_3") - pos("link_2");
        EXPECT_NEAR((w.capsule.b - w.capsule.a).norm(), 0.825, 1e-12);
        EXPECT_LT((w.capsule.b - w.capsule.a - arm).norm(), 1e-12);
        EXPECT_NEAR(segment_distance(w.capsule.a, pos("link_2"), pos("link_3")), 0.26, 1e-12);
      }
    }
    // The tool flange (tool0) is always inside the robot's geometry (wrist sphere / flange).
    const Vec3 tool = pos("tool0");
    bool covered = false;
    for (int k = 0; k < g.count; ++k) {
      const WorldPrimitive& w = g.primitives[k];
      if (w.kind == PrimitiveKind::kSphere) {
        covered |= (tool - w.sphere.center).norm() <= w.sphere.radius;
      } else if (w.kind == PrimitiveKind::kCapsule) {
        covered |= segment_distance(tool, w.capsule.a, w.capsule.b) <= w.capsule.radius;
      }
    }
    EXPECT_TRUE(covered);
  }
}

TEST(Rx160Geometry, ForwardKinematicsAndGeometryAllocateNothing) {
  const KinematicModel& m = rx160();
  LinkPoses p;
  RobotGeometry g;
  const std::array<double, 6> q{0.1, -0.4, 0.7, 1.0, -0.5, 2.0};
  test::AllocationScope scope;
  for (int i = 0; i < 100; ++i) {
    forward_kinematics(m, q, p);
    world_geometry(m, p, g);
  }
  EXPECT_EQ(scope.count(), 0);
  EXPECT_EQ(g.count, 8);
}

}  // namespace
}  // namespace vigil::robot
