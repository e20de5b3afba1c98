#pragma once
// URDF -> KinematicModel, on the host (liburdfdom). Errors name file, element and reason.
#include <string>

#include "shared/config/error.hpp"
#include "shared/robot/kinematic_model.hpp"

namespace vigil::robot {

// Loads a URDF file. A cylinder becomes its enclosing capsule (conservative); spheres and boxes
// stay what they are; collision origins apply; several collision elements per link are fine.
// Joint origins (xyz + rpy), axes (normalised), limits and velocity limits are kept; continuous
// joints become revolute with infinite limits. Any tree is supported (links in depth-first order
// from the root, siblings by joint name; joint vector in the same order). Throws config::Error
// (file, line of the element where it can be found, key `joint 'name'` / `link 'name'`, reason)
// for: missing/unreadable file, XML/URDF parse errors (urdfdom's message, captured instead of
// printed; line 0 when unknown, e.g. for XML syntax errors; also any error urdfdom reports while
// still returning a model, since it then silently dropped the element it could not parse),
// unsupported joint types (floating, planar; unknown types), mimic joints, zero axes, missing or
// non-positive velocity limits, a link whose collision geometry is a mesh only or contains a mesh
// (an ignored mesh would leave part of the link unguarded), more movable joints than kMaxJoints,
// more links than kMaxLinks, more primitives than kMaxPrimitives, names longer than kNameLength
// - 1. What urdfdom rejects as "not a tree" (several roots, missing links) is a parse error.
KinematicModel load_urdf(const std::string& path);
KinematicModel parse_urdf(const std::string& xml, const std::string& source_name);

}  // namespace vigil::robot
