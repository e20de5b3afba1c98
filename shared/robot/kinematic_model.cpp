#include "shared/robot/kinematic_model.hpp"

#include <cmath>
#include <limits>

namespace vigil::robot {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

geo::Pose nan_pose() {
  geo::Pose p;
  p.matrix().setConstant(kNaN);
  return p;
}

bool fail(LinkPoses& out) {
  for (geo::Pose& p : out.link_to_world)
    p = nan_pose();
  return false;
}

// Motion of a joint at value v, in the joint frame.
geo::Pose joint_motion(const Joint& j, double v) {
  geo::Pose m = geo::Pose::Identity();
  if (j.type == JointType::kRevolute) {
    m.linear() = Eigen::AngleAxisd(v, j.axis).toRotationMatrix();
  } else if (j.type == JointType::kPrismatic) {
    m.translation() = v * j.axis;
  }
  return m;
}

}  // namespace

bool forward_kinematics(const KinematicModel& model, std::span<const double> q, LinkPoses& out) {
  if (model.link_count < 1 || model.link_count > kMaxLinks || model.joint_count < 0 ||
      model.joint_count > kMaxLinks || model.dof < 0 || model.dof > kMaxJoints ||
      q.size() != static_cast<std::size_t>(model.dof)) {
    return fail(out);
  }
  for (const double v : q) {
    if (!std::isfinite(v)) return fail(out);
  }
  // Topological order: a link is written before any joint reads it; `known` checks that.
  std::array<bool, kMaxLinks> known{};
  out.link_to_world[0] = model.base_to_world;
  known[0] = true;
  for (int i = 0; i < model.joint_count; ++i) {
    const Joint& j = model.joints[i];
    if (j.parent_link < 0 || j.parent_link >= model.link_count || j.child_link < 1 ||
        j.child_link >= model.link_count || !known[j.parent_link] || known[j.child_link]) {
      return fail(out);
    }
    double v = 0.0;
    if (j.type != JointType::kFixed) {
      if (j.q_index < 0 || j.q_index >= model.dof) return fail(out);
      v = q[j.q_index];
    }
    out.link_to_world[j.child_link] =
        out.link_to_world[j.parent_link] * j.origin * joint_motion(j, v);
    known[j.child_link] = true;
  }
  for (int l = 0; l < model.link_count; ++l) {
    if (!known[l]) return fail(out);  // a link no joint reaches: the model is not a tree
  }
  return true;
}

bool world_geometry(const KinematicModel& model, const LinkPoses& poses, RobotGeometry& out) {
  bool ok = model.primitive_count >= 0 && model.primitive_count <= kMaxPrimitives;
  out.count = ok ? model.primitive_count : 0;
  for (int i = 0; i < out.count; ++i) {
    const Primitive& p = model.primitives[i];
    WorldPrimitive& w = out.primitives[i];
    w.kind = p.kind;
    w.link = p.link;
    const bool link_ok = p.link >= 0 && p.link < model.link_count;
    ok = ok && link_ok;
    const geo::Pose t = link_ok ? poses.link_to_world[p.link] : nan_pose();
    switch (p.kind) {
      case PrimitiveKind::kCapsule:
        w.capsule = {t * p.a, t * p.b, p.radius};
        break;
      case PrimitiveKind::kSphere:
        w.sphere = {t * p.a, p.radius};
        break;
      case PrimitiveKind::kBox:
        w.box = {t * p.box_pose, p.half_extents};
        break;
    }
  }
  return ok;
}

}  // namespace vigil::robot
