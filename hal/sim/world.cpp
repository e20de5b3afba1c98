#include "hal/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "hal/sim/raycast.hpp"
#include "shared/geometry/distance.hpp"

namespace vigil::sim {
namespace {

static_assert(kMaxObjects + robot::kMaxPrimitives <= kMaxDynamicPrimitives,
              "every scenario's dynamic primitives must fit the renderers");
static_assert(kTruthFirstObject + kMaxObjects <= 0xFFFF, "truth ids are 16 bit");

// Index i of the segment [w[i], w[i+1]] containing t and the blend factor; holds the end values
// outside the waypoints' time span.
template <class Waypoint>
std::pair<std::size_t, double> locate(const std::vector<Waypoint>& w, double t) {
  if (w.size() == 1 || !(t > w.front().t)) return {0, 0.0};  // !(>) also holds on NaN
  if (t >= w.back().t) return {w.size() - 1, 0.0};
  const auto it =
      std::upper_bound(w.begin(), w.end(), t, [](double v, const Waypoint& p) { return v < p.t; });
  const std::size_t i = static_cast<std::size_t>(it - w.begin()) - 1;
  return {i, (t - w[i].t) / (w[i + 1].t - w[i].t)};
}

ScenePrimitive with_material(const Material& m, std::uint16_t truth_id) {
  ScenePrimitive p;
  p.truth_id = truth_id;
  p.albedo = m.albedo;
  p.reflectivity = m.reflectivity;
  p.textured = m.textured;
  return p;
}

geo::ShapeRef robot_shape(const robot::WorldPrimitive& p) {
  switch (p.kind) {
    case robot::PrimitiveKind::kCapsule:
      return &p.capsule;
    case robot::PrimitiveKind::kSphere:
      return &p.sphere;
    case robot::PrimitiveKind::kBox:
      return &p.box;
  }
  return &p.sphere;
}

geo::ShapeRef scene_shape(const ScenePrimitive& p) {
  switch (p.kind) {
    case ShapeKind::kBox:
      return &p.box;
    case ShapeKind::kCylinder:
      return &p.cylinder;
    case ShapeKind::kSphere:
      return &p.sphere;
    case ShapeKind::kCapsule:
      return &p.capsule;
  }
  return &p.box;
}

}  // namespace

cam::CameraModel make_camera_model(const CameraSpec& spec) {
  const geo::Pose pose =
      spec.look_at ? cam::look_at(spec.position, *spec.look_at)
                   : pose_from_xyz_rpy(spec.position, spec.rpy.value_or(geo::Vec3::Zero()));
  cam::CameraModel m =
      spec.type == cam::SensorType::kPmd ? cam::pmd_vision_19k(pose) : cam::colour_firewire(pose);
  spec.intrinsics.apply(m.intrinsics);
  m.fps = spec.fps;
  return m;
}

World::World(Scenario scenario) : scenario_(std::move(scenario)) {
  cameras_.reserve(scenario_.cameras.size());
  for (const CameraSpec& c : scenario_.cameras)
    cameras_.push_back(make_camera_model(c));

  scene_.static_primitives.reserve(scenario_.background.size());
  for (const BackgroundBox& b : scenario_.background) {
    ScenePrimitive p = with_material(b.material, kTruthBackground);
    p.kind = ShapeKind::kBox;
    p.box.pose = geo::Pose::Identity();
    p.box.pose.translation() = b.box.center();
    p.box.half_extents = 0.5 * b.box.size();
    scene_.static_primitives.push_back(p);
  }

  // Dynamic primitives: robot first (its primitive count is fixed by the model), then objects,
  // so the per-step update writes in place and never allocates.
  scene_.dynamic_primitives.resize(static_cast<std::size_t>(scenario_.robot.model.primitive_count) +
                                   scenario_.objects.size());
  for (std::size_t k = 0; k < scenario_.objects.size(); ++k) {
    const ObjectSpec& o = scenario_.objects[k];
    ScenePrimitive& p =
        scene_.dynamic_primitives[static_cast<std::size_t>(scenario_.robot.model.primitive_count) +
                                  k];
    p = with_material(o.material, static_cast<std::uint16_t>(kTruthFirstObject + k));
    switch (o.shape) {
      case ObjectShape::kBox:
        p.kind = ShapeKind::kBox;
        p.box.half_extents = 0.5 * o.size;
        break;
      case ObjectShape::kCylinder:
      case ObjectShape::kHuman:
        p.kind = ShapeKind::kCylinder;
        p.cylinder.radius = o.radius;
        p.cylinder.half_height = 0.5 * o.height;
        break;
      case ObjectShape::kSphere:
        p.kind = ShapeKind::kSphere;
        p.sphere.radius = o.radius;
        break;
    }
  }
  truth_.objects.resize(scenario_.objects.size());
  update();
}

void World::trajectory_joints(double t_s, std::span<double> q) const {
  const auto& w = scenario_.robot.trajectory;
  const int dof = robot_model().dof;
  if (q.size() != static_cast<std::size_t>(dof)) {
    throw std::invalid_argument("trajectory_joints: expected " + std::to_string(dof) +
                                " joint values, got " + std::to_string(q.size()));
  }
  const auto [i, f] = locate(w, t_s);
  for (int j = 0; j < dof; ++j) {
    const double a = w[i].q[j];
    q[static_cast<std::size_t>(j)] = f > 0.0 ? a + f * (w[i + 1].q[j] - a) : a;
  }
}

geo::Vec3 World::object_position(std::size_t k, double t_s) const {
  const auto& w = scenario_.objects.at(k).path;
  const auto [i, f] = locate(w, t_s);
  return f > 0.0 ? geo::Vec3(w[i].xyz + f * (w[i + 1].xyz - w[i].xyz)) : w[i].xyz;
}

void World::set_time(double t_s) {
  t_s_ = t_s;
  update();
}

void World::set_joint_state(std::span<const double> q) {
  const robot::KinematicModel& m = robot_model();
  if (q.size() != static_cast<std::size_t>(m.dof)) {
    throw std::invalid_argument("set_joint_state: expected " + std::to_string(m.dof) +
                                " joint values, got " + std::to_string(q.size()));
  }
  for (int j = 0; j < m.joint_count; ++j) {
    const robot::Joint& joint = m.joints[j];
    if (joint.q_index < 0 || joint.type == robot::JointType::kFixed) continue;
    const double v = q[static_cast<std::size_t>(joint.q_index)];
    const bool limited = joint.lower < joint.upper;
    if (!std::isfinite(v) || (limited && (v < joint.lower || v > joint.upper))) {
      throw std::invalid_argument("set_joint_state: joint '" + std::string(joint.name.data()) +
                                  "' = " + std::to_string(v) + " is not finite or outside [" +
                                  std::to_string(joint.lower) + ", " + std::to_string(joint.upper) +
                                  "]");
    }
  }
  std::copy(q.begin(), q.end(), q_.begin());
  overridden_ = true;
  update();
}

void World::follow_trajectory() {
  overridden_ = false;
  update();
}

void World::update() {
  update_robot();
  update_objects();
  update_truth();
}

void World::update_robot() {
  const robot::KinematicModel& m = robot_model();
  const std::span<double> q(q_.data(), static_cast<std::size_t>(m.dof));
  if (!overridden_) trajectory_joints(t_s_, q);
  robot::forward_kinematics(m, q, link_poses_);
  robot::world_geometry(m, link_poses_, geometry_);
  if (geometry_.count != m.primitive_count) {
    throw std::logic_error("world_geometry returned " + std::to_string(geometry_.count) +
                           " primitives for a model with " + std::to_string(m.primitive_count));
  }
  for (int i = 0; i < geometry_.count; ++i) {
    const robot::WorldPrimitive& g = geometry_.primitives[i];
    ScenePrimitive& p = scene_.dynamic_primitives[static_cast<std::size_t>(i)];
    p = with_material(scenario_.robot.material, kTruthRobot);
    switch (g.kind) {
      case robot::PrimitiveKind::kCapsule:
        p.kind = ShapeKind::kCapsule;
        p.capsule = g.capsule;
        break;
      case robot::PrimitiveKind::kSphere:
        p.kind = ShapeKind::kSphere;
        p.sphere = g.sphere;
        break;
      case robot::PrimitiveKind::kBox:
        p.kind = ShapeKind::kBox;
        p.box = g.box;
        break;
    }
  }
}

void World::update_objects() {
  const std::size_t first = static_cast<std::size_t>(robot_model().primitive_count);
  for (std::size_t k = 0; k < scenario_.objects.size(); ++k) {
    const ObjectSpec& o = scenario_.objects[k];
    ScenePrimitive& p = scene_.dynamic_primitives[first + k];
    const geo::Vec3 ref = object_position(k, t_s_);
    switch (o.shape) {
      case ObjectShape::kBox:
        p.box.pose = geo::Pose::Identity();
        p.box.pose.translation() = ref + geo::Vec3(0, 0, 0.5 * o.size.z());
        break;
      case ObjectShape::kCylinder:
      case ObjectShape::kHuman:
        p.cylinder.pose = geo::Pose::Identity();
        p.cylinder.pose.translation() = ref + geo::Vec3(0, 0, 0.5 * o.height);
        break;
      case ObjectShape::kSphere:
        p.sphere.center = ref;
        break;
    }
  }
}

void World::update_truth() {
  truth_.t_s = t_s_;
  truth_.min_distance_m = std::numeric_limits<double>::infinity();
  truth_.closest_object = -1;
  const std::size_t first = static_cast<std::size_t>(robot_model().primitive_count);
  for (std::size_t k = 0; k < scenario_.objects.size(); ++k) {
    const geo::ShapeRef object = scene_shape(scene_.dynamic_primitives[first + k]);
    ObjectTruth best;
    for (int i = 0; i < geometry_.count; ++i) {
      const geo::DistanceResult r = geo::distance(robot_shape(geometry_.primitives[i]), object);
      if (r.distance < best.distance_m) {
        best.distance_m = r.distance;
        best.robot_point = r.point_a;
        best.object_point = r.point_b;
        best.robot_primitive = i;
        best.converged = r.converged;
      }
    }
    truth_.objects[k] = best;
    if (best.distance_m < truth_.min_distance_m) {
      truth_.min_distance_m = best.distance_m;
      truth_.closest_object = static_cast<int>(k);
    }
  }
}

}  // namespace vigil::sim
