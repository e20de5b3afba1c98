#pragma once
// Fixed-size kinematic model of a robot (compiled from URDF on the host), used by firmware and
// gateway without allocation: forward kinematics and collision primitives in the world frame.
#include <array>
#include <cstdint>
#include <span>

#include "shared/geometry/types.hpp"

namespace vigil::robot {

inline constexpr int kMaxJoints = 8;       // movable joints
inline constexpr int kMaxLinks = 16;       // links (fixed joints fold into their parent's chain)
inline constexpr int kMaxPrimitives = 16;  // collision primitives
inline constexpr int kNameLength = 32;

using Name = std::array<char, kNameLength>;  // NUL-terminated

// URDF continuous joints are kRevolute with lower = -inf, upper = +inf.
enum class JointType : std::uint8_t { kRevolute, kPrismatic, kFixed };

struct Joint {
  Name name{};
  JointType type = JointType::kFixed;
  int parent_link = -1;  // index into links
  int child_link = -1;
  geo::Pose origin = geo::Pose::Identity();  // parent link frame -> joint frame at q = 0
  geo::Vec3 axis = geo::Vec3::UnitZ();       // in the joint frame, unit length
  double lower = 0, upper = 0;               // rad or m
  double velocity_limit = 0;                 // rad/s or m/s
  int q_index = -1;                          // index into the joint vector (movable joints)
};

struct Link {
  Name name{};
  int parent_joint = -1;  // -1 for the root link
};

enum class PrimitiveKind : std::uint8_t { kCapsule, kSphere, kBox };

// Collision primitive in its link's frame. Capsule: a, b, radius; sphere: a, radius;
// box: local pose and half extents.
struct Primitive {
  PrimitiveKind kind = PrimitiveKind::kSphere;
  int link = -1;
  geo::Vec3 a = geo::Vec3::Zero();
  geo::Vec3 b = geo::Vec3::Zero();
  double radius = 0;
  geo::Pose box_pose = geo::Pose::Identity();
  geo::Vec3 half_extents = geo::Vec3::Zero();
};

// Links are indexed in topological order: the root is link 0 and every joint's parent link comes
// before its child (so forward kinematics is one pass over the joints). Trees are supported.
struct KinematicModel {
  Name name{};
  int link_count = 0;
  int joint_count = 0;  // all joints, fixed included, in topological order (parents first)
  int dof = 0;          // movable joints = length of the joint vector
  int primitive_count = 0;
  std::array<Link, kMaxLinks> links{};
  std::array<Joint, kMaxLinks> joints{};
  std::array<Primitive, kMaxPrimitives> primitives{};
  geo::Pose base_to_world = geo::Pose::Identity();  // root link -> world
};

// Link poses in the world frame for joint vector q (size dof; values clamped to nothing: the
// caller checks limits). O(links). No allocation.
// Revolute: rotation by q about the axis; prismatic: translation by q along it; both after the
// joint origin: child = parent * origin * motion(q). The root link gets base_to_world.
// Returns false, and fills every pose with NaN (visibly unusable), when q.size() != dof, a value
// of q is not finite, or the model is malformed (indices out of range, children before parents).
struct LinkPoses {
  std::array<geo::Pose, kMaxLinks> link_to_world{};
};
bool forward_kinematics(const KinematicModel& model, std::span<const double> q, LinkPoses& out);

// World-frame collision geometry at a configuration.
struct WorldPrimitive {
  PrimitiveKind kind = PrimitiveKind::kSphere;
  int link = -1;
  geo::Capsule capsule;  // kCapsule
  geo::Sphere sphere;    // kSphere
  geo::Box box;          // kBox
};
struct RobotGeometry {
  int count = 0;
  std::array<WorldPrimitive, kMaxPrimitives> primitives{};
};
// out.count = model.primitive_count; primitive i of the model becomes out.primitives[i]. Returns
// false when a primitive names a link out of range (its world shape is then NaN). No allocation.
bool world_geometry(const KinematicModel& model, const LinkPoses& poses, RobotGeometry& out);

}  // namespace vigil::robot
