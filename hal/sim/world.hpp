#pragma once
// The simulated workcell over time: robot joint state (from the scenario's trajectory, or set
// from outside: the HIL moves the robot as the robot-controller simulator says), object poses,
// the Scene the renderers draw, the camera models, and the ground truth distances.
//
// Ground truth is for tests and evaluation only; the surveillance pipeline never reads it.
// After construction, set_time() and set_joint_state() allocate nothing.
#include <array>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include "hal/sim/scenario.hpp"
#include "hal/sim/scene.hpp"
#include "shared/camera/camera_model.hpp"
#include "shared/geometry/types.hpp"
#include "shared/robot/kinematic_model.hpp"

namespace vigil::sim {

// True minimum distance between the robot's collision geometry (all primitives) and one object.
struct ObjectTruth {
  double distance_m = std::numeric_limits<double>::infinity();  // 0 when they touch or overlap
  geo::Vec3 robot_point = geo::Vec3::Zero();                    // witness on the robot
  geo::Vec3 object_point = geo::Vec3::Zero();                   // witness on the object
  int robot_primitive = -1;                                     // index into the robot geometry
  bool converged = true;  // false: GJK hit its cap; distance_m is then a lower bound
};

struct Truth {
  double t_s = 0.0;
  std::vector<ObjectTruth> objects;  // one per Scenario::objects entry
  double min_distance_m = std::numeric_limits<double>::infinity();  // +inf without objects
  int closest_object = -1;                                          // -1 without objects
};

// Camera model of a scenario camera: the sensor preset of its type, posed by look_at or rpy,
// with the intrinsics override applied and the scenario's frame rate.
cam::CameraModel make_camera_model(const CameraSpec& spec);

class World {
 public:
  // `scenario` as load_scenario() returns it (validated, robot model loaded). Starts at t = 0.
  explicit World(Scenario scenario);

  const Scenario& scenario() const { return scenario_; }
  const robot::KinematicModel& robot_model() const { return scenario_.robot.model; }
  std::span<const cam::CameraModel> cameras() const { return cameras_; }

  // Trajectory joint vector at time t (linear between waypoints, held before the first and after
  // the last). q.size() must be the robot's dof. O(log waypoints).
  void trajectory_joints(double t_s, std::span<double> q) const;
  // Reference point of object k at time t (bottom centre for box, cylinder and human; centre for
  // a sphere), interpolated like the trajectory.
  geo::Vec3 object_position(std::size_t k, double t_s) const;

  // Moves the world to time t: objects to their path positions, the robot to its trajectory
  // unless a joint state is set; recomputes scene and truth.
  void set_time(double t_s);
  double time() const { return t_s_; }

  // Overrides the trajectory with this joint vector from now on (recomputes scene and truth).
  // Throws std::invalid_argument for a wrong size, a non-finite value, or a value outside the
  // joint's limits (a real arm cannot be there).
  void set_joint_state(std::span<const double> q);
  // Back to following the scenario's trajectory (at the current time).
  void follow_trajectory();
  bool joint_state_overridden() const { return overridden_; }
  std::span<const double> joint_state() const {
    return std::span<const double>(q_.data(), static_cast<std::size_t>(robot_model().dof));
  }

  const robot::RobotGeometry& robot_geometry() const { return geometry_; }
  // Static background plus robot primitives (truth id kTruthRobot) and objects (kTruthFirstObject
  // + index), at the current time.
  const Scene& scene() const { return scene_; }
  const Truth& truth() const { return truth_; }

 private:
  void update();
  void update_robot();
  void update_objects();
  void update_truth();

  Scenario scenario_;
  std::vector<cam::CameraModel> cameras_;
  double t_s_ = 0.0;
  bool overridden_ = false;
  std::array<double, robot::kMaxJoints> q_{};
  robot::LinkPoses link_poses_;
  robot::RobotGeometry geometry_;
  Scene scene_;
  Truth truth_;
};

}  // namespace vigil::sim
