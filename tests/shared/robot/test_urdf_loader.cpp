// URDF loading: the shipped RX160 model, conversions (cylinder -> capsule, boxes, spheres,
// origins, trees) and every kind of bad input, whose error must say what and where.
#include <gtest/gtest.h>

#include <console_bridge/console.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <initializer_list>
#include <numbers>
#include <random>
#include <string>

#include "shared/config/error.hpp"
#include "shared/robot/urdf_loader.hpp"

namespace vigil::robot {
namespace {

using geo::Pose;
using geo::Vec3;

constexpr double kDeg = std::numbers::pi / 180.0;

const std::string kRx160 = std::string(VIGIL_SOURCE_DIR) + "/shared/robot/urdf/staubli_rx160.urdf";

// Joins lines with '\n' so that tests can name the 1-based line of an element.
std::string lines(std::initializer_list<const char*> ls) {
  std::string s;
  for (const char* l : ls)
    (s += l) += '\n';
  return s;
}

std::string name_of(const Name& n) {
  return std::string(n.data());
}

const Joint& joint_named(const KinematicModel& m, const char* name) {
  for (int i = 0; i < m.joint_count; ++i) {
    if (name_of(m.joints[i].name) == name) return m.joints[i];
  }
  ADD_FAILURE() << "no joint " << name;
  return m.joints[0];
}

// Parses and expects a config::Error; returns it for inspection.
config::Error parse_error(const std::string& xml) {
  try {
    parse_urdf(xml, "bad.urdf");
  } catch (const config::Error& e) {
    EXPECT_EQ(e.file(), "bad.urdf");
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << xml;
  return config::Error("", 0, "", "");
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// ---- the shipped model ----------------------------------------------------------------------

TEST(UrdfRx160, KinematicsAsPublished) {
  const KinematicModel m = load_urdf(kRx160);
  EXPECT_EQ(name_of(m.name), "staubli_rx160");
  EXPECT_EQ(m.dof, 6);
  EXPECT_EQ(m.link_count, 8);  // base_link, link_1..6, tool0
  EXPECT_EQ(m.joint_count, 7);
  EXPECT_EQ(name_of(m.links[0].name), "base_link");
  EXPECT_EQ(m.links[0].parent_joint, -1);
  struct Expected {
    const char* name;
    Vec3 origin, axis;
    double lower_deg, upper_deg, velocity_deg_s;
  };
  const Expected expected[] = {
      {"joint_1", {0, 0, 0.55}, Vec3::UnitZ(), -160, 160, 200},
      {"joint_2", {0.15, 0, 0}, Vec3::UnitY(), -137.5, 137.5, 200},
      {"joint_3", {0, 0, 0.825}, Vec3::UnitY(), -150, 150, 255},
      {"joint_4", {0, 0, 0}, Vec3::UnitZ(), -270, 270, 315},
      {"joint_5", {0, 0, 0.625}, Vec3::UnitY(), -105, 120, 360},
      {"joint_6", {0, 0, 0.11}, Vec3::UnitZ(), -270, 270, 870},
  };
  for (int i = 0; i < 6; ++i) {
    const Expected& e = expected[i];
    const Joint& j = joint_named(m, e.name);
    EXPECT_EQ(j.type, JointType::kRevolute) << e.name;
    EXPECT_EQ(j.q_index, i) << e.name;  // joint vector in chain order
    EXPECT_LT((j.origin.translation() - e.origin).norm(), 1e-15) << e.name;
    EXPECT_LT((j.origin.linear() - geo::Mat3::Identity()).norm(), 1e-15) << e.name;
    EXPECT_LT((j.axis - e.axis).norm(), 1e-15) << e.name;
    EXPECT_NEAR(j.lower, e.lower_deg * kDeg, 1e-12) << e.name;
    EXPECT_NEAR(j.upper, e.upper_deg * kDeg, 1e-12) << e.name;
    EXPECT_NEAR(j.velocity_limit, e.velocity_deg_s * kDeg, 1e-12) << e.name;
    // Parent before child, and the chain is base_link -> link_1 -> ... -> link_6.
    EXPECT_LT(j.parent_link, j.child_link);
    EXPECT_EQ(name_of(m.links[j.child_link].name), "link_" + std::to_string(i + 1));
    EXPECT_EQ(m.links[j.child_link].parent_joint, &j - m.joints.data());
  }
  const Joint& tool = joint_named(m, "joint_6-tool0");
  EXPECT_EQ(tool.type, JointType::kFixed);
  EXPECT_EQ(tool.q_index, -1);
  EXPECT_EQ(name_of(m.links[tool.child_link].name), "tool0");
}

TEST(UrdfRx160, PrimitiveCollisionGeometryOnly) {
  const KinematicModel m = load_urdf(kRx160);
  ASSERT_LE(m.primitive_count, kMaxPrimitives);
  EXPECT_EQ(m.primitive_count, 8);
  int per_link[kMaxLinks] = {};
  for (int i = 0; i < m.primitive_count; ++i)
    ++per_link[m.primitives[i].link];
  for (int l = 0; l < m.link_count; ++l) {
    // Every moving body has geometry; only the tool0 frame has none.
    if (name_of(m.links[l].name) == "tool0") {
      EXPECT_EQ(per_link[l], 0);
    } else {
      EXPECT_GE(per_link[l], 1) << name_of(m.links[l].name);
    }
  }
  // The upper arm cylinder (radius 0.22, length 0.825 at (0, 0.26, 0.4125)) becomes the capsule
  // from (0, 0.26, 0) to (0, 0.26, 0.825), radius 0.22.
  for (int i = 0; i < m.primitive_count; ++i) {
    const Primitive& p = m.primitives[i];
    if (name_of(m.links[p.link].name) != "link_2") continue;
    ASSERT_EQ(p.kind, PrimitiveKind::kCapsule);
    EXPECT_LT((p.a - Vec3(0, 0.26, 0)).norm(), 1e-15);
    EXPECT_LT((p.b - Vec3(0, 0.26, 0.825)).norm(), 1e-15);
    EXPECT_EQ(p.radius, 0.22);
  }
}

TEST(UrdfRx160, EnclosesTheArmsOuterSizes) {
  // The figures of the brief, as solids attached to the links at the zero pose (arm upright):
  // upper arm 0.3 m thick (beside the shoulder, centred at y = 0.26 m), forearm 0.25 m thick,
  // wrist 0.2 m; all must lie inside the primitives' union. Sampled on their surfaces.
  const KinematicModel m = load_urdf(kRx160);
  const auto inside_any = [&m](int link, const Vec3& p) {
    for (int i = 0; i < m.primitive_count; ++i) {
      const Primitive& q = m.primitives[i];
      if (q.link != link) continue;
      if (q.kind == PrimitiveKind::kSphere && (p - q.a).norm() <= q.radius) return true;
      if (q.kind == PrimitiveKind::kCapsule) {
        const Vec3 ab = q.b - q.a;
        const double t = std::clamp((p - q.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        if ((p - (q.a + t * ab)).norm() <= q.radius) return true;
      }
      if (q.kind == PrimitiveKind::kBox) {
        const Vec3 local = q.box_pose.inverse() * p;
        if ((local.cwiseAbs().array() <= q.half_extents.array()).all()) return true;
      }
    }
    return false;
  };
  const auto link = [&m](const char* n) {
    for (int i = 0; i < m.link_count; ++i) {
      if (name_of(m.links[i].name) == n) return i;
    }
    return -1;
  };
  // Rod of `radius` along z from z0 to z1 around (x, y), sampled on its surface.
  const auto rod_inside = [&](int l, double x, double y, double radius, double z0, double z1) {
    for (int a = 0; a < 36; ++a) {
      for (int s = 0; s <= 20; ++s) {
        const double phi = a * 10.0 * kDeg, z = z0 + (z1 - z0) * s / 20.0;
        const Vec3 p(x + radius * std::cos(phi), y + radius * std::sin(phi), z);
        if (!inside_any(l, p)) return false;
      }
    }
    return true;
  };
  EXPECT_TRUE(rod_inside(link("link_2"), 0, 0.26, 0.15, 0.0, 0.825));   // upper arm
  EXPECT_TRUE(rod_inside(link("link_4"), 0, 0.0, 0.125, 0.0, 0.625));   // forearm
  EXPECT_TRUE(rod_inside(link("link_5"), 0, 0.0, 0.10, -0.10, 0.10));   // wrist
  EXPECT_TRUE(rod_inside(link("link_1"), 0, 0.0, 0.30, -0.30, 0.0));    // turret column
  EXPECT_TRUE(rod_inside(link("base_link"), 0, 0.0, 0.30, 0.0, 0.45));  // base column
}

// ---- conversions ----------------------------------------------------------------------------

TEST(UrdfConversion, CylinderBecomesItsEnclosingCapsule) {
  // Cylinder of radius 0.1, length 0.4, rolled by 90 deg about x (local z -> -y) at (1, 2, 3):
  // the capsule runs from (1, 2.2, 3) to (1, 1.8, 3), radius 0.1.
  const KinematicModel m =
      parse_urdf(lines({
                     "<robot name='r'>",
                     " <link name='a'>",
                     "  <collision>",
                     "   <origin xyz='1 2 3' rpy='1.5707963267948966 0 0'/>",
                     "   <geometry><cylinder radius='0.1' length='0.4'/></geometry>",
                     "  </collision>",
                     " </link>",
                     "</robot>",
                 }),
                 "mem");
  ASSERT_EQ(m.primitive_count, 1);
  const Primitive& p = m.primitives[0];
  ASSERT_EQ(p.kind, PrimitiveKind::kCapsule);
  EXPECT_LT((p.a - Vec3(1, 2.2, 3)).norm(), 1e-12);
  EXPECT_LT((p.b - Vec3(1, 1.8, 3)).norm(), 1e-12);
  EXPECT_EQ(p.radius, 0.1);
  // Every point of the cylinder (sampled, cylinder frame -> link frame) is inside the capsule.
  Pose t = Pose::Identity();
  t.translation() = Vec3(1, 2, 3);
  t.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitX()).toRotationMatrix();
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 5000; ++i) {
    const double phi = std::numbers::pi * u(rng), r = 0.1 * std::sqrt(std::abs(u(rng)));
    const Vec3 local(r * std::cos(phi), r * std::sin(phi), 0.2 * u(rng));
    const Vec3 q = t * local;
    const Vec3 ab = p.b - p.a;
    const double s = std::clamp((q - p.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    ASSERT_LE((q - (p.a + s * ab)).norm(), p.radius + 1e-12);
  }
}

TEST(UrdfConversion, BoxesSpheresAndSeveralCollisionsPerLink) {
  const KinematicModel m = parse_urdf(
      lines({
          "<robot name='r'>",
          " <link name='a'>",
          "  <collision><origin xyz='0.5 0 0' rpy='0 0 1.5707963267948966'/>",
          "   <geometry><box size='0.2 0.4 0.6'/></geometry></collision>",
          "  <collision><origin xyz='0 0 1'/>",
          "   <geometry><sphere radius='0.25'/></geometry></collision>",
          "  <collision><geometry><cylinder radius='0.05' length='1'/></geometry></collision>",
          " </link>",
          "</robot>",
      }),
      "mem");
  ASSERT_EQ(m.primitive_count, 3);
  const Primitive& box = m.primitives[0];
  ASSERT_EQ(box.kind, PrimitiveKind::kBox);
  EXPECT_EQ(box.half_extents, Vec3(0.1, 0.2, 0.3));
  EXPECT_LT((box.box_pose.translation() - Vec3(0.5, 0, 0)).norm(), 1e-15);
  // yaw 90 deg: box x axis along link y.
  EXPECT_LT((box.box_pose.linear().col(0) - Vec3(0, 1, 0)).norm(), 1e-12);
  const Primitive& sphere = m.primitives[1];
  ASSERT_EQ(sphere.kind, PrimitiveKind::kSphere);
  EXPECT_EQ(sphere.a, Vec3(0, 0, 1));
  EXPECT_EQ(sphere.radius, 0.25);
  const Primitive& capsule = m.primitives[2];
  ASSERT_EQ(capsule.kind, PrimitiveKind::kCapsule);
  EXPECT_EQ(capsule.a, Vec3(0, 0, -0.5));
  EXPECT_EQ(capsule.b, Vec3(0, 0, 0.5));
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(m.primitives[i].link, 0);
}

TEST(UrdfConversion, JointTypesOriginsAndTrees) {
  // Root with a fixed branch (a sensor bracket), a continuous joint and a prismatic one in
  // a second branch: a tree, not a chain.
  const KinematicModel m =
      parse_urdf(lines({
                     "<robot name='tree'>",
                     " <link name='base'/>",
                     " <link name='bracket'/>",
                     " <link name='spin'/>",
                     " <link name='slide'/>",
                     " <joint name='a_fixed' type='fixed'>",
                     "  <parent link='base'/><child link='bracket'/>",
                     "  <origin xyz='0 1 0' rpy='0 0 3.141592653589793'/>",
                     " </joint>",
                     " <joint name='b_spin' type='continuous'>",
                     "  <parent link='base'/><child link='spin'/>",
                     "  <origin xyz='0 0 0.5'/><axis xyz='0 0 2'/>",
                     "  <limit effort='1' velocity='2.5'/>",
                     " </joint>",
                     " <joint name='c_slide' type='prismatic'>",
                     "  <parent link='spin'/><child link='slide'/>",
                     "  <axis xyz='1 0 0'/>",
                     "  <limit lower='-0.1' upper='0.4' effort='1' velocity='0.3'/>",
                     " </joint>",
                     "</robot>",
                 }),
                 "mem");
  EXPECT_EQ(m.link_count, 4);
  EXPECT_EQ(m.joint_count, 3);
  EXPECT_EQ(m.dof, 2);
  const Joint& fixed = joint_named(m, "a_fixed");
  EXPECT_EQ(fixed.type, JointType::kFixed);
  EXPECT_LT((fixed.origin.linear().col(0) - Vec3(-1, 0, 0)).norm(), 1e-12);  // yaw 180 deg
  const Joint& spin = joint_named(m, "b_spin");
  EXPECT_EQ(spin.type, JointType::kRevolute);
  EXPECT_EQ(spin.axis, Vec3(0, 0, 1));  // normalised
  EXPECT_TRUE(std::isinf(spin.lower) && spin.lower < 0);
  EXPECT_TRUE(std::isinf(spin.upper) && spin.upper > 0);
  EXPECT_EQ(spin.velocity_limit, 2.5);
  const Joint& slide = joint_named(m, "c_slide");
  EXPECT_EQ(slide.type, JointType::kPrismatic);
  EXPECT_EQ(slide.lower, -0.1);
  EXPECT_EQ(slide.upper, 0.4);
  EXPECT_EQ(slide.velocity_limit, 0.3);
  for (int i = 0; i < m.joint_count; ++i)
    EXPECT_LT(m.joints[i].parent_link, m.joints[i].child_link);
  // Forward kinematics through the tree: spin 90 deg then slide 0.4 m along the turned x = +y.
  LinkPoses p;
  std::array<double, 2> q{};
  q[spin.q_index] = 90 * kDeg;
  q[slide.q_index] = 0.4;
  ASSERT_TRUE(forward_kinematics(m, q, p));
  EXPECT_LT((p.link_to_world[slide.child_link].translation() - Vec3(0, 0.4, 0.5)).norm(), 1e-12);
  EXPECT_LT((p.link_to_world[fixed.child_link].translation() - Vec3(0, 1, 0)).norm(), 1e-12);
}

// ---- bad input ------------------------------------------------------------------------------

TEST(UrdfErrors, MissingFile) {
  const std::string path = std::string(VIGIL_SOURCE_DIR) + "/no/such/robot.urdf";
  try {
    load_urdf(path);
    FAIL() << "no error";
  } catch (const config::Error& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), 0);
    EXPECT_TRUE(contains(e.reason(), "not found")) << e.what();
    EXPECT_TRUE(contains(e.what(), path)) << e.what();
  }
  try {
    load_urdf(VIGIL_SOURCE_DIR);
    FAIL() << "no error";
  } catch (const config::Error& e) {
    EXPECT_TRUE(contains(e.reason(), "directory")) << e.what();
  }
}

TEST(UrdfErrors, XmlSyntaxErrorHasUnknownLine) {
  testing::internal::CaptureStderr();
  testing::internal::CaptureStdout();
  const config::Error e = parse_error("<robot name='r'>\n <link name='a'>\n</robot>\n");
  const std::string err = testing::internal::GetCapturedStderr();
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_EQ(e.line(), 0);
  EXPECT_EQ(e.key(), "");
  EXPECT_TRUE(contains(e.reason(), "not a valid URDF")) << e.what();
  EXPECT_TRUE(contains(e.reason(), "line unknown")) << e.what();
  // urdfdom's console output is captured into the message, not printed.
  EXPECT_EQ(err, "");
  EXPECT_EQ(out, "");
  EXPECT_EQ(parse_error("").line(), 0);
}

TEST(UrdfErrors, ConsoleHandlerIsRestored) {
  console_bridge::OutputHandler* const before = console_bridge::getOutputHandler();
  const console_bridge::LogLevel level = console_bridge::getLogLevel();
  parse_error("<robot");
  EXPECT_EQ(console_bridge::getOutputHandler(), before);
  EXPECT_EQ(console_bridge::getLogLevel(), level);
}

TEST(UrdfErrors, UnknownJointTypeNamesTheJointAndLine) {
  const config::Error e = parse_error(lines({
      "<robot name='r'>",
      " <link name='a'/>",
      " <link name='b'/>",
      " <joint name='j1' type='ball'>",
      "  <parent link='a'/><child link='b'/>",
      " </joint>",
      "</robot>",
  }));
  EXPECT_EQ(e.key(), "joint 'j1'");
  EXPECT_EQ(e.line(), 4);
  EXPECT_TRUE(contains(e.reason(), "ball")) << e.what();
}

TEST(UrdfErrors, FloatingAndPlanarJointsAreNotSupported) {
  for (const char* type : {"floating", "planar"}) {
    const std::string xml =
        std::string("<robot name='r'>\n <link name='a'/>\n <link name='b'/>\n") +
        " <!-- <joint name='j1' type='revolute'> (commented out) -->\n" +
        " <joint name='j1' type='" + type + "'>\n" +
        "  <parent link='a'/><child link='b'/><axis xyz='0 0 1'/>\n" + " </joint>\n</robot>\n";
    const config::Error e = parse_error(xml);
    EXPECT_EQ(e.key(), "joint 'j1'");
    EXPECT_EQ(e.line(), 5) << "the comment on line 4 is not the element";
    EXPECT_TRUE(contains(e.reason(), type)) << e.what();
    EXPECT_TRUE(contains(e.reason(), "not supported")) << e.what();
    EXPECT_TRUE(contains(e.what(), "bad.urdf:5: joint 'j1': ")) << e.what();
  }
}

TEST(UrdfErrors, MeshOnlyCollision) {
  const config::Error e = parse_error(lines({
      "<robot name='r'>",
      " <link name='base'/>",
      " <link name='link_2'>",
      "  <visual><geometry><box size='1 1 1'/></geometry></visual>",
      "  <collision><geometry><mesh filename='package://x/link_2.stl'/></geometry></collision>",
      " </link>",
      " <joint name='j' type='fixed'><parent link='base'/><child link='link_2'/></joint>",
      "</robot>",
  }));
  EXPECT_EQ(e.key(), "link 'link_2'");
  EXPECT_EQ(e.line(), 3);
  EXPECT_TRUE(contains(e.reason(), "mesh only")) << e.what();
  EXPECT_TRUE(contains(e.reason(), "link_2.stl")) << e.what();
}

TEST(UrdfErrors, MeshNextToPrimitivesIsRefusedToo) {
  const config::Error e = parse_error(lines({
      "<robot name='r'>",
      " <link name='a'>",
      "  <collision><geometry><sphere radius='0.1'/></geometry></collision>",
      "  <collision><geometry><mesh filename='part.stl'/></geometry></collision>",
      " </link>",
      "</robot>",
  }));
  EXPECT_EQ(e.key(), "link 'a'");
  EXPECT_EQ(e.line(), 2);
  EXPECT_TRUE(contains(e.reason(), "collision 2 of 2 is a mesh")) << e.what();
}

// A chain of n links l0..l(n-1) joined by joints j1..j(n-1) of the given type, each link with
// `prims` spheres.
std::string chain(int n, const char* type, int prims) {
  std::string s = "<robot name='chain'>\n";
  for (int i = 0; i < n; ++i) {
    s += " <link name='l" + std::to_string(i) + "'>";
    for (int k = 0; k < prims; ++k) {
      s += "<collision><geometry><sphere radius='0.1'/></geometry></collision>";
    }
    s += "</link>\n";
  }
  for (int i = 1; i < n; ++i) {
    s += " <joint name='j" + std::to_string(i) + "' type='" + type + "'><parent link='l" +
         std::to_string(i - 1) + "'/><child link='l" + std::to_string(i) +
         "'/><axis xyz='0 0 1'/><limit lower='-1' upper='1' effort='1' velocity='1'/></joint>\n";
  }
  return s + "</robot>\n";
}

TEST(UrdfErrors, MoreMovableJointsThanCapacity) {
  EXPECT_EQ(parse_urdf(chain(kMaxJoints + 1, "revolute", 0), "mem").dof, kMaxJoints);
  const config::Error e = parse_error(chain(kMaxJoints + 2, "revolute", 0));
  // Links l0..l9 on lines 2..11, joints j1..j9 on lines 12..20: j9 is the ninth movable joint.
  EXPECT_EQ(e.key(), "joint 'j9'");
  EXPECT_EQ(e.line(), 20);
  EXPECT_TRUE(contains(e.reason(), "capacity of 8 movable joints")) << e.what();
  EXPECT_TRUE(contains(e.reason(), "has 9")) << e.what();
}

TEST(UrdfErrors, MoreLinksThanCapacity) {
  EXPECT_EQ(parse_urdf(chain(kMaxLinks, "fixed", 0), "mem").link_count, kMaxLinks);
  const config::Error e = parse_error(chain(kMaxLinks + 1, "fixed", 0));
  EXPECT_EQ(e.key(), "link 'l16'");
  EXPECT_EQ(e.line(), 18);
  EXPECT_TRUE(contains(e.reason(), "capacity of 16 links")) << e.what();
}

TEST(UrdfErrors, MorePrimitivesThanCapacity) {
  EXPECT_EQ(parse_urdf(chain(8, "fixed", 2), "mem").primitive_count, kMaxPrimitives);
  const config::Error e = parse_error(chain(9, "fixed", 2));
  EXPECT_EQ(e.key(), "link 'l8'");
  EXPECT_EQ(e.line(), 10);
  EXPECT_TRUE(contains(e.reason(), "capacity of 16 primitives")) << e.what();
  EXPECT_TRUE(contains(e.reason(), "has 18")) << e.what();
}

TEST(UrdfErrors, JointProblemsNameTheJoint) {
  const auto joint_xml = [](const char* body) {
    return lines({"<robot name='r'>", " <link name='a'/>", " <link name='b'/>",
                  " <joint name='jx' type='revolute'>", "  <parent link='a'/><child link='b'/>",
                  body, " </joint>", "</robot>"});
  };
  struct Case {
    const char* body;
    const char* reason_part;
  };
  const Case cases[] = {
      {"  <axis xyz='0 0 1'/><limit lower='-1' upper='1' effort='1' velocity='0'/>",
       "velocity limit must be positive"},
      {"  <axis xyz='0 0 0'/><limit lower='-1' upper='1' effort='1' velocity='1'/>",
       "axis has zero length"},
      {"  <axis xyz='0 0 1'/><limit lower='1' upper='-1' effort='1' velocity='1'/>", "limits"},
      {"  <axis xyz='0 0 1'/>", "limit"},  // revolute without limits: urdfdom refuses
  };
  for (const Case& c : cases) {
    const config::Error e = parse_error(joint_xml(c.body));
    EXPECT_EQ(e.key(), "joint 'jx'") << e.what();
    EXPECT_EQ(e.line(), 4) << e.what();
    EXPECT_TRUE(contains(e.reason(), c.reason_part)) << e.what();
  }
}

TEST(UrdfErrors, MimicJointsAreRefused) {
  std::string xml = chain(3, "revolute", 0);
  xml.insert(xml.find("</joint>", xml.find("j2")), "<mimic joint='j1'/>");
  const config::Error e = parse_error(xml);
  EXPECT_EQ(e.key(), "joint 'j2'");
  EXPECT_TRUE(contains(e.reason(), "mimic")) << e.what();
}

TEST(UrdfErrors, LongNamesAreRefused) {
  const std::string long_name(kNameLength, 'n');
  const config::Error e =
      parse_error("<robot name='r'>\n <link name='" + long_name + "'/>\n</robot>\n");
  EXPECT_EQ(e.key(), "link '" + long_name + "'");
  EXPECT_EQ(e.line(), 2);
  EXPECT_TRUE(contains(e.reason(), "longer than 31")) << e.what();
}

TEST(UrdfErrors, NotATree) {
  // Two roots.
  const config::Error roots =
      parse_error("<robot name='r'>\n <link name='a'/>\n <link name='b'/>\n</robot>\n");
  EXPECT_TRUE(contains(roots.reason(), "root")) << roots.what();
  // A joint to a link that does not exist: urdfdom names the joint.
  const config::Error missing = parse_error(lines({
      "<robot name='r'>",
      " <link name='a'/>",
      " <joint name='j' type='fixed'><parent link='a'/><child link='ghost'/></joint>",
      "</robot>",
  }));
  EXPECT_EQ(missing.key(), "joint 'j'") << missing.what();
  EXPECT_EQ(missing.line(), 3);
  EXPECT_TRUE(contains(missing.reason(), "ghost")) << missing.what();
}

TEST(UrdfErrors, BadGeometryNamesTheLink) {
  const auto link_xml = [](const char* geometry) {
    return "<robot name='r'>\n <link name='a'>\n  <collision><geometry>" + std::string(geometry) +
           "</geometry></collision>\n </link>\n</robot>\n";
  };
  for (const char* g :
       {"<sphere radius='0'/>", "<cylinder radius='0.1' length='-1'/>", "<box size='0 0 0'/>"}) {
    const config::Error e = parse_error(link_xml(g));
    EXPECT_EQ(e.key(), "link 'a'") << e.what();
    EXPECT_EQ(e.line(), 2) << e.what();
  }
}

TEST(UrdfErrors, ElementsUrdfdomWouldDropAreErrors) {
  // urdfdom logs these and goes on without the <collision>: the link would have no geometry.
  const auto link_xml = [](const char* collision) {
    return "<robot name='r'>\n <link name='a'>\n  <collision>" + std::string(collision) +
           "</collision>\n </link>\n</robot>\n";
  };
  const config::Error bad_radius =
      parse_error(link_xml("<geometry><sphere radius='abc'/></geometry>"));
  EXPECT_EQ(bad_radius.key(), "link 'a'");
  EXPECT_EQ(bad_radius.line(), 2);
  EXPECT_TRUE(contains(bad_radius.reason(), "abc")) << bad_radius.what();
  const config::Error bad_origin =
      parse_error(link_xml("<origin xyz='1 2'/><geometry><sphere radius='1'/></geometry>"));
  EXPECT_EQ(bad_origin.key(), "link 'a'");
  EXPECT_TRUE(contains(bad_origin.reason(), "[1 2]")) << bad_origin.what();
  EXPECT_EQ(parse_error(link_xml("<geometry><sphere/></geometry>")).key(), "link 'a'");
}

TEST(UrdfErrors, ElementLineIgnoresNestedNamesakes) {
  // A <joint name='j1'> inside a <transmission> (before the real one) is not the element.
  const config::Error e = parse_error(lines({
      "<?xml version='1.0'?>",
      "<robot name='r'>",
      " <transmission name='t'><joint name='j1'/></transmission>",
      " <link name='a'/>",
      " <link name='b'/>",
      " <joint name='j1'",
      "        type='floating'>",
      "  <parent link='a'/><child link='b'/>",
      " </joint>",
      "</robot>",
  }));
  EXPECT_EQ(e.key(), "joint 'j1'");
  EXPECT_EQ(e.line(), 6);
}

}  // namespace
}  // namespace vigil::robot
