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
struct LinkPoses {
  std::array<geo::Pose, kMaxLinks> link_to_world{};
};
void forward_kinematics(const KinematicModel& model, std::span<const double> q, LinkPoses& out);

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
void world_geometry(const KinematicModel& model, const LinkPoses& poses, RobotGeometry& out);

}  // namespace vigil::robot
