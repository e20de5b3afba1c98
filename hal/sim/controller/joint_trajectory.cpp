// Piecewise-linear joint trajectory, repeated (see joint_trajectory.hpp).
#include "hal/sim/controller/joint_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vigil::sim {

JointTrajectory::JointTrajectory(const std::vector<JointWaypoint>& waypoints) : points_(waypoints) {
  if (points_.empty()) throw std::invalid_argument("trajectory: no waypoints");
  for (std::size_t i = 1; i < points_.size(); ++i) {
    if (!(points_[i].t > points_[i - 1].t)) {
      throw std::invalid_argument("trajectory: waypoint times must increase strictly");
    }
  }
  period_ = points_.back().t - points_.front().t;
}

std::array<double, ctl::kJoints> JointTrajectory::at(double tau) const {
  std::array<double, ctl::kJoints> q{};
  const auto copy = [&](const JointWaypoint& w) {
    for (std::size_t j = 0; j < ctl::kJoints; ++j)
      q[j] = w.q[j];
  };
  if (points_.size() == 1 || !(period_ > 0.0)) {
    copy(points_.front());
    return q;
  }
  const double t = points_.front().t + std::fmod(std::max(tau, 0.0), period_);
  const auto next = std::upper_bound(points_.begin(), points_.end(), t,
                                     [](double x, const JointWaypoint& w) { return x < w.t; });
  if (next == points_.begin()) {
    copy(points_.front());
    return q;
  }
  if (next == points_.end()) {
    copy(points_.back());
    return q;
  }
  const JointWaypoint& a = *(next - 1);
  const JointWaypoint& b = *next;
  const double s = (t - a.t) / (b.t - a.t);
  for (std::size_t j = 0; j < ctl::kJoints; ++j)
    q[j] = a.q[j] + s * (b.q[j] - a.q[j]);
  return q;
}

}  // namespace vigil::sim
