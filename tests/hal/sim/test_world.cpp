// World: interpolation of the trajectory and object paths, the scene it builds (content, truth
// ids), camera models, and ground-truth distances against hand-computed values for a one-link
// robot whose single capsule is known exactly.
#define VIGIL_DEFINE_ALLOC_COUNTER  // the only definition in sim_tests
#include "tests/support/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "hal/sim/scenario.hpp"
#include "hal/sim/world.hpp"
#include "tests/hal/sim/sim_test_util.hpp"

namespace vigil::sim {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;
constexpr double kTol = 1e-6;  // GJK distance accuracy (m)

// One revolute joint about world z; the link's collision is a cylinder of radius 0.1 and length
// 1 along the link's x axis from 0 to 1, i.e. the capsule a = (0,0,0), b = (1,0,0), r = 0.1.
constexpr const char* kOneLinkUrdf = R"(<?xml version="1.0"?>
<robot name="one_link">
  <link name="base"/>
  <link name="arm">
    <collision>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.1" length="1.0"/></geometry>
    </collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/><origin xyz="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="2" effort="10"/>
  </joint>
</robot>
)";

// Robot: q(0) = 0, q(2) = pi/2. Objects k = 0..4: ball (moving), crate, person, drum, ball2.
constexpr const char* kScenario = R"(duration_s: 4
seed: 1
monitored_volume: {min: [-3, -3, -1], max: [3, 3, 3]}
background:
  - {id: floor, min: [-3, -3, -1.05], max: [3, 3, -1], textured: true, albedo: [0.2, 0.4, 0.6], reflectivity: 0.7}
  - {id: wall, center: [0, 2.9, 1], size: [6, 0.1, 4]}
robot:
  urdf: one_link.urdf
  albedo: [1, 0.5, 0]
  trajectory:
    - {t: 0, q: [0]}
    - {t: 2, q: [1.5707963267948966]}
cameras:
  - {id: pmd1, type: pmd, position: [2, 2, 2.5], look_at: [0, 0, 0.5], fps: 10, level: 3}
  - {id: col1, type: colour, position: [-2, 2, 2.5], rpy: [3.141592653589793, 0, 0], intrinsics: {fx: 300, k1: 0.01}, fps: 15, level: 5}
objects:
  - {id: ball, shape: sphere, radius: 0.2, path: [{t: 0, xyz: [0.5, 2, 0]}, {t: 2, xyz: [0.5, 2.5, 0]}, {t: 3, xyz: [0.5, 2.5, 0.5]}]}
  - {id: crate, shape: box, size: [0.4, 0.4, 0.4], path: [{t: 0, xyz: [2, 0, -0.2]}]}
  - {id: person, shape: human, path: [{t: 0, xyz: [-1.5, 0, -0.9]}]}
  - {id: drum, shape: cylinder, radius: 0.3, height: 0.6, path: [{t: 0, xyz: [0, -1.5, 0.5]}]}
  - {id: ball2, shape: sphere, radius: 0.2, albedo: [0, 1, 0], path: [{t: 1, xyz: [0.5, 2, 0]}]}
)";

// Hand-computed distance from point p to the segment a-b.
double point_segment(const geo::Vec3& p, const geo::Vec3& a, const geo::Vec3& b) {
  const geo::Vec3 ab = b - a;
  const double s = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + s * ab)).norm();
}

class WorldTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_.write("one_link.urdf", kOneLinkUrdf); }
  World make(const std::string& text = kScenario) const {
    return World(parse_scenario(text, "world.yaml", dir_.path()));
  }
  // The capsule segment end b at joint angle q (a is the origin).
  static geo::Vec3 tip(double q) { return {std::cos(q), std::sin(q), 0.0}; }

  test_util::TempDir dir_{"vigil_test_world_"};
};

TEST_F(WorldTest, TrajectoryIsLinearAndHeldOutsideItsTimeSpan) {
  const World w = make();
  double q = 0;
  std::span<double> qs(&q, 1);
  w.trajectory_joints(-1.0, qs);
  EXPECT_DOUBLE_EQ(q, 0.0);
  w.trajectory_joints(0.5, qs);
  EXPECT_NEAR(q, kPi / 8, 1e-15);
  w.trajectory_joints(1.0, qs);
  EXPECT_NEAR(q, kPi / 4, 1e-15);
  w.trajectory_joints(2.0, qs);
  EXPECT_DOUBLE_EQ(q, kPi / 2);
  w.trajectory_joints(10.0, qs);
  EXPECT_DOUBLE_EQ(q, kPi / 2);
  std::vector<double> wrong(2);
  EXPECT_THROW(w.trajectory_joints(0.0, wrong), std::invalid_argument);
}

TEST_F(WorldTest, ObjectPathsAreLinearAndHeldOutsideTheirTimeSpan) {
  const World w = make();
  EXPECT_EQ(w.object_position(0, -5.0), geo::Vec3(0.5, 2, 0));
  EXPECT_EQ(w.object_position(0, 0.0), geo::Vec3(0.5, 2, 0));
  EXPECT_TRUE(w.object_position(0, 1.0).isApprox(geo::Vec3(0.5, 2.25, 0), 1e-15));
  EXPECT_TRUE(w.object_position(0, 2.5).isApprox(geo::Vec3(0.5, 2.5, 0.25), 1e-15));
  EXPECT_EQ(w.object_position(0, 3.0), geo::Vec3(0.5, 2.5, 0.5));
  EXPECT_EQ(w.object_position(0, 99.0), geo::Vec3(0.5, 2.5, 0.5));
  // A single waypoint at t = 1 holds before and after.
  EXPECT_EQ(w.object_position(4, 0.0), geo::Vec3(0.5, 2, 0));
  EXPECT_EQ(w.object_position(4, 3.0), geo::Vec3(0.5, 2, 0));
  EXPECT_THROW(w.object_position(5, 0.0), std::out_of_range);
}

TEST_F(WorldTest, SceneContentAndTruthIds) {
  World w = make();
  w.set_time(1.0);
  const Scene& s = w.scene();
  ASSERT_EQ(s.static_primitives.size(), 2u);
  const ScenePrimitive& floor = s.static_primitives[0];
  EXPECT_EQ(floor.kind, ShapeKind::kBox);
  EXPECT_EQ(floor.truth_id, kTruthBackground);
  EXPECT_TRUE(floor.box.pose.translation().isApprox(geo::Vec3(0, 0, -1.025)));
  EXPECT_TRUE(floor.box.half_extents.isApprox(geo::Vec3(3, 3, 0.025)));
  EXPECT_TRUE(floor.box.pose.linear().isIdentity());
  EXPECT_TRUE(floor.textured);
  EXPECT_EQ(floor.albedo, (std::array<std::uint8_t, 3>{51, 102, 153}));
  EXPECT_FLOAT_EQ(floor.reflectivity, 0.7f);
  EXPECT_FALSE(s.static_primitives[1].textured);
  EXPECT_TRUE(s.static_primitives[1].box.half_extents.isApprox(geo::Vec3(3, 0.05, 2)));

  ASSERT_EQ(s.dynamic_primitives.size(), 1u + 5u);  // one robot capsule, five objects
  const ScenePrimitive& robot = s.dynamic_primitives[0];
  EXPECT_EQ(robot.kind, ShapeKind::kCapsule);
  EXPECT_EQ(robot.truth_id, kTruthRobot);
  EXPECT_EQ(robot.albedo, (std::array<std::uint8_t, 3>{255, 128, 0}));
  EXPECT_NEAR(robot.capsule.radius, 0.1, 1e-12);
  // The capsule at q = pi/4 (either end order).
  const geo::Vec3 a = robot.capsule.a;
  const geo::Vec3 b = robot.capsule.b;
  const bool forward = a.norm() < b.norm();
  EXPECT_LT((forward ? a : b).norm(), 1e-9);
  EXPECT_LT(((forward ? b : a) - tip(kPi / 4)).norm(), 1e-9);

  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(s.dynamic_primitives[1 + k].truth_id, kTruthFirstObject + k);
  }
  const ScenePrimitive& ball = s.dynamic_primitives[1];
  EXPECT_EQ(ball.kind, ShapeKind::kSphere);
  EXPECT_TRUE(ball.sphere.center.isApprox(geo::Vec3(0.5, 2.25, 0)));  // centre = path point
  EXPECT_DOUBLE_EQ(ball.sphere.radius, 0.2);
  const ScenePrimitive& crate = s.dynamic_primitives[2];
  EXPECT_EQ(crate.kind, ShapeKind::kBox);
  EXPECT_TRUE(crate.box.pose.translation().isApprox(geo::Vec3(2, 0, 0)));  // bottom + h/2
  EXPECT_TRUE(crate.box.half_extents.isApprox(geo::Vec3(0.2, 0.2, 0.2)));
  const ScenePrimitive& person = s.dynamic_primitives[3];
  EXPECT_EQ(person.kind, ShapeKind::kCylinder);
  EXPECT_DOUBLE_EQ(person.cylinder.radius, 0.25);
  EXPECT_DOUBLE_EQ(person.cylinder.half_height, 0.9);
  EXPECT_TRUE(person.cylinder.pose.translation().isApprox(geo::Vec3(-1.5, 0, 0)));
  const ScenePrimitive& drum = s.dynamic_primitives[4];
  EXPECT_EQ(drum.kind, ShapeKind::kCylinder);
  EXPECT_DOUBLE_EQ(drum.cylinder.radius, 0.3);
  EXPECT_DOUBLE_EQ(drum.cylinder.half_height, 0.3);
  EXPECT_TRUE(drum.cylinder.pose.translation().isApprox(geo::Vec3(0, -1.5, 0.8)));
  EXPECT_EQ(s.dynamic_primitives[5].albedo, (std::array<std::uint8_t, 3>{0, 255, 0}));
}

TEST_F(WorldTest, TruthDistancesMatchHandComputedValues) {
  World w = make();
  const geo::Vec3 o = geo::Vec3::Zero();
  for (const double t : {0.0, 0.5, 1.0, 1.5, 2.0, 3.0}) {
    w.set_time(t);
    const double q = (kPi / 2) * std::min(t, 2.0) / 2.0;
    const Truth& truth = w.truth();
    ASSERT_EQ(truth.objects.size(), 5u);
    EXPECT_DOUBLE_EQ(truth.t_s, t);
    // Sphere: centre-to-segment distance minus both radii.
    const geo::Vec3 ball = w.object_position(0, t);
    EXPECT_NEAR(truth.objects[0].distance_m, point_segment(ball, o, tip(q)) - 0.3, kTol) << t;
    EXPECT_NEAR(truth.objects[4].distance_m, point_segment({0.5, 2, 0}, o, tip(q)) - 0.3, kTol);
    for (const ObjectTruth& ot : truth.objects) {
      EXPECT_TRUE(ot.converged);
      EXPECT_EQ(ot.robot_primitive, 0);
      EXPECT_NEAR((ot.robot_point - ot.object_point).norm(), ot.distance_m, 1e-6);
    }
  }
  // t = 0: the arm lies along +x.
  w.set_time(0.0);
  const Truth& t0 = w.truth();
  EXPECT_NEAR(t0.objects[0].distance_m, 1.7, kTol);   // ball at (0.5, 2, 0)
  EXPECT_NEAR(t0.objects[1].distance_m, 0.7, kTol);   // crate face x = 1.8, tip at x = 1 (+0.1)
  EXPECT_NEAR(t0.objects[2].distance_m, 1.15, kTol);  // person axis x = -1.5, r 0.25
  // Drum: vertical cylinder r 0.3 over z 0.5..1.1 at (0, -1.5): its bottom rim (0, -1.2, 0.5) is
  // closest to the capsule's end at the origin: sqrt(1.2^2 + 0.5^2) - 0.1 = 1.2. (A capsule of
  // the drum's size would give a different value: the truth uses the true shape.)
  EXPECT_NEAR(t0.objects[3].distance_m, 1.2, kTol);
  EXPECT_EQ(t0.closest_object, 1);
  EXPECT_NEAR(t0.min_distance_m, 0.7, kTol);
  EXPECT_TRUE(t0.objects[1].object_point.isApprox(geo::Vec3(1.8, 0, 0), 1e-5));

  // t = 2: arm along +y; the ball at (0.5, 2.5, 0) is now closest.
  w.set_time(2.0);
  const Truth& t2 = w.truth();
  EXPECT_NEAR(t2.objects[0].distance_m, std::sqrt(0.25 + 1.5 * 1.5) - 0.3, kTol);
  EXPECT_NEAR(t2.objects[1].distance_m, 1.8 - 0.1, kTol);  // crate face x = 1.8 vs the y axis
  EXPECT_EQ(t2.closest_object, 4);  // ball2 at (0.5, 2, 0): sqrt(0.25 + 1) - 0.3 = 0.818
  EXPECT_NEAR(t2.min_distance_m, std::sqrt(1.25) - 0.3, kTol);
}

TEST_F(WorldTest, OverlapGivesZeroDistance) {
  std::string text = kScenario;
  const std::string from = "{t: 0, xyz: [2, 0, -0.2]}";
  text.replace(text.find(from), from.size(), "{t: 0, xyz: [0.95, 0, -0.2]}");
  World w = make(text);
  EXPECT_EQ(w.truth().objects[1].distance_m, 0.0);
  EXPECT_EQ(w.truth().closest_object, 1);
}

TEST_F(WorldTest, JointStateOverrideMovesTheRobot) {
  World w = make();
  w.set_time(0.0);
  EXPECT_FALSE(w.joint_state_overridden());
  const double q = kPi / 2;
  w.set_joint_state(std::span<const double>(&q, 1));
  EXPECT_TRUE(w.joint_state_overridden());
  EXPECT_DOUBLE_EQ(w.joint_state()[0], q);
  EXPECT_NEAR(w.truth().objects[4].distance_m, std::sqrt(1.25) - 0.3, kTol);
  w.set_time(1.0);  // time moves objects, not the overridden robot
  EXPECT_DOUBLE_EQ(w.joint_state()[0], q);
  EXPECT_NEAR(w.truth().objects[0].distance_m,
              point_segment({0.5, 2.25, 0}, {0, 0, 0}, tip(q)) - 0.3, kTol);
  w.follow_trajectory();
  EXPECT_FALSE(w.joint_state_overridden());
  EXPECT_NEAR(w.joint_state()[0], kPi / 4, 1e-15);

  const double bad[] = {3.5};
  EXPECT_THROW(w.set_joint_state(bad), std::invalid_argument);
  const double nan[] = {std::numeric_limits<double>::quiet_NaN()};
  EXPECT_THROW(w.set_joint_state(nan), std::invalid_argument);
  const double two[] = {0.0, 0.0};
  EXPECT_THROW(w.set_joint_state(two), std::invalid_argument);
  EXPECT_FALSE(w.joint_state_overridden());  // a rejected state changes nothing
}

TEST_F(WorldTest, BasePoseIsApplied) {
  std::string text = kScenario;
  const std::string from = "  albedo: [1, 0.5, 0]\n";
  text.replace(text.find(from), from.size(),
               from + "  base: {position: [0.5, 0, 1], rpy: [0, 0, 1.5707963267948966]}\n");
  World w = make(text);
  w.set_time(0.0);
  const geo::Capsule& c = w.scene().dynamic_primitives[0].capsule;
  // Base yawed by 90 degrees: the arm points along +y from (0.5, 0, 1).
  const geo::Vec3 lo = c.a.y() < c.b.y() ? c.a : c.b;
  const geo::Vec3 hi = c.a.y() < c.b.y() ? c.b : c.a;
  EXPECT_LT((lo - geo::Vec3(0.5, 0, 1)).norm(), 1e-9);
  EXPECT_LT((hi - geo::Vec3(0.5, 1, 1)).norm(), 1e-9);
}

TEST_F(WorldTest, CameraModels) {
  const World w = make();
  ASSERT_EQ(w.cameras().size(), 2u);
  const cam::CameraModel& pmd = w.cameras()[0];
  EXPECT_EQ(pmd.type, cam::SensorType::kPmd);
  EXPECT_EQ(pmd.intrinsics.width, 160);
  EXPECT_EQ(pmd.intrinsics.height, 120);
  EXPECT_DOUBLE_EQ(pmd.fps, 10.0);
  EXPECT_TRUE(pmd.camera_to_world.translation().isApprox(geo::Vec3(2, 2, 2.5)));
  const geo::Vec3 forward = pmd.camera_to_world.linear().col(2);
  EXPECT_TRUE(forward.isApprox((geo::Vec3(0, 0, 0.5) - geo::Vec3(2, 2, 2.5)).normalized(), 1e-12));
  // The target projects to the principal point.
  const auto px = pmd.project(geo::Vec3(0, 0, 0.5));
  ASSERT_TRUE(px.has_value());
  EXPECT_NEAR(px->x(), pmd.intrinsics.cx, 1e-9);
  EXPECT_NEAR(px->y(), pmd.intrinsics.cy, 1e-9);

  const cam::CameraModel& col = w.cameras()[1];
  EXPECT_EQ(col.type, cam::SensorType::kColour);
  EXPECT_EQ(col.intrinsics.width, 640);
  EXPECT_DOUBLE_EQ(col.intrinsics.fx, 300.0);  // overridden
  EXPECT_DOUBLE_EQ(col.intrinsics.k1, 0.01);
  const cam::CameraModel preset = cam::colour_firewire(geo::Pose::Identity());
  EXPECT_DOUBLE_EQ(col.intrinsics.fy, preset.intrinsics.fy);  // kept
  EXPECT_DOUBLE_EQ(col.fps, 15.0);
  // rpy = (pi, 0, 0): camera z (optical axis) along world -z, camera y along world -y.
  EXPECT_TRUE(col.camera_to_world.linear().col(2).isApprox(geo::Vec3(0, 0, -1), 1e-12));
  EXPECT_TRUE(col.camera_to_world.linear().col(1).isApprox(geo::Vec3(0, -1, 0), 1e-12));
  EXPECT_TRUE(col.camera_to_world.translation().isApprox(geo::Vec3(-2, 2, 2.5)));
}

// The demo's story (issue 2): the person walks up from a corner to about 0.8 m from the working
// robot, stands, and walks away; the box stays clear. Guards the demo against URDF changes.
TEST(DemoWorld, PersonApproachesToAboutEightyCentimetres) {
  World w(load_scenario(fs::path(VIGIL_SOURCE_DIR) / "hal/sim/scenarios/demo.yaml"));
  const auto& objects = w.scenario().objects;
  ASSERT_EQ(objects.size(), 2u);
  ASSERT_EQ(objects[0].id, "person");
  double closest = std::numeric_limits<double>::infinity();
  double box_closest = closest;
  for (int k = 0; k < 200; ++k) {
    w.set_time(0.1 * k);
    closest = std::min(closest, w.truth().objects[0].distance_m);
    box_closest = std::min(box_closest, w.truth().objects[1].distance_m);
  }
  w.set_time(0.0);
  EXPECT_GT(w.truth().objects[0].distance_m, 1.4);  // starts in the corner
  w.set_time(19.9);
  EXPECT_GT(w.truth().objects[0].distance_m, 1.0);  // has walked away
  EXPECT_GT(closest, 0.6);
  EXPECT_LT(closest, 1.0);
  EXPECT_GT(box_closest, 0.8);
}

TEST_F(WorldTest, SteppingAllocatesNothing) {
  World w = make();
  w.set_time(0.1);  // warm up
  const double q = 0.3;
  test::AllocationScope scope;
  for (int i = 0; i < 100; ++i)
    w.set_time(0.04 * i);
  w.set_joint_state(std::span<const double>(&q, 1));
  w.follow_trajectory();
  EXPECT_EQ(scope.count(), 0);
}

}  // namespace
}  // namespace vigil::sim
