#pragma once
// The simulated world at one instant, as the renderers see it: a flat list of solid primitives.
// Built from a Scenario at time t (scenario.hpp); rendered by render_depth / render_colour.
#include <array>
#include <cstdint>
#include <vector>

#include "shared/geometry/types.hpp"

namespace vigil::sim {

// Ground-truth ids in the per-pixel truth image: 0 = nothing hit (beyond all geometry),
// 1 = static background, 2 = robot, 3 + k = scenario object k (its index in Scenario::objects).
inline constexpr std::uint16_t kTruthNone = 0;
inline constexpr std::uint16_t kTruthBackground = 1;
inline constexpr std::uint16_t kTruthRobot = 2;
inline constexpr std::uint16_t kTruthFirstObject = 3;

enum class ShapeKind : std::uint8_t { kBox, kCylinder, kSphere, kCapsule };

struct ScenePrimitive {
  ShapeKind kind = ShapeKind::kBox;
  geo::Box box;
  geo::Cylinder cylinder;
  geo::Sphere sphere;
  geo::Capsule capsule;
  std::uint16_t truth_id = kTruthBackground;
  std::array<std::uint8_t, 3> albedo{128, 128, 128};  // linear RGB for the colour camera
  float reflectivity = 0.5f;                          // 0..1 near-infrared, for PMD amplitude
  bool textured = false;                              // checker texture (floor, walls)
};

struct Scene {
  std::vector<ScenePrimitive> static_primitives;   // background: floor, walls, tables
  std::vector<ScenePrimitive> dynamic_primitives;  // robot links and moving objects
};

}  // namespace vigil::sim
