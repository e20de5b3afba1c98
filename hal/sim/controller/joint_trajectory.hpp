#pragma once
// JointTrajectory: the robot program of the simulated controller, a scenario's joint waypoints
// (hal/sim/scenario.hpp: times strictly increasing) interpolated linearly and repeated after the
// last one (a cyclic pick-and-place program). Evaluated at program time tau, which the
// controller advances by override * dt per cycle. Copies the waypoints at construction; no heap
// afterwards.
#include <array>
#include <cstddef>
#include <vector>

#include "hal/sim/scenario.hpp"
#include "shared/controller/messages.hpp"

namespace vigil::sim {

class JointTrajectory {
 public:
  // waypoints: >= 1 (as load_scenario guarantees); their first ctl::kJoints entries are used.
  // Throws std::invalid_argument on an empty list or times not strictly increasing.
  explicit JointTrajectory(const std::vector<JointWaypoint>& waypoints);

  // Joint positions at program time tau >= 0 (wrapped into [t_first, t_last) when the program
  // repeats; a single waypoint holds still). O(log waypoints), no heap.
  std::array<double, ctl::kJoints> at(double tau) const;
  // Program period t_last - t_first (0 for a single waypoint).
  double period() const { return period_; }

 private:
  std::vector<JointWaypoint> points_;
  double period_ = 0.0;
};

}  // namespace vigil::sim
