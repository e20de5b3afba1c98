#pragma once
// URDF -> KinematicModel, on the host (liburdfdom). Errors name file, element and reason.
#include <string>

#include "shared/config/error.hpp"
#include "shared/robot/kinematic_model.hpp"

namespace vigil::robot {

// Loads a URDF file. A cylinder becomes its enclosing capsule (conservative). Throws
// config::Error for: missing/unreadable file, XML/URDF parse errors, unknown joint type
// (floating, planar), a link whose collision geometry is a mesh only, more movable joints than
// kMaxJoints, more links than kMaxLinks, more primitives than kMaxPrimitives, a non-chain tree
// that is not supported.
KinematicModel load_urdf(const std::string& path);
KinematicModel parse_urdf(const std::string& xml, const std::string& source_name);

}  // namespace vigil::robot
