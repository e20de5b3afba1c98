#pragma once
// The arm's extension for the stopping data of ISO 10218-1 Annex B: how far the robot reaches
// out horizontally from its base axis, as a fraction of its reach. Taken over every collision
// primitive (capsule ends plus radius), so a folded wrist holding a long tool counts as extended.
#include "shared/robot/kinematic_model.hpp"

namespace vigil::ssm {

// Horizontal (world xy) distance of the farthest point of g from the vertical axis through the
// robot base origin, in metres. O(primitives). NaN geometry gives NaN (callers treat as invalid).
double arm_reach_m(const robot::KinematicModel& model, const robot::RobotGeometry& g);

// arm_reach_m / reach_m, clamped to [0, 1]; NaN passes through.
double arm_extension(const robot::KinematicModel& model, const robot::RobotGeometry& g,
                     double reach_m);

}  // namespace vigil::ssm
