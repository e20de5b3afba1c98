// Level 4: the camera runs B.a when it holds a fresh robot state, so the robot's pixels become
// robot parts (kind 2) and stay out of the objects' hulls. Without it, an object that touches
// the robot in the image (the demo's box behind the arm, seen by col1) was one hull with the
// robot's pixels: a cone through the robot, unknown as a whole, distance 0.
// Oracle: level 3 on the same frame and robot state, where the gateway itself runs B.a on the
// camera's object points. The closest unknown piece must be as far from the safety zone at
// level 4 as at level 3 (within 1 mm: the vertices travel as f32) in every frame. The old level
// 4 (the camera without a robot state) is run too, to show the check can fail.
#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "shared/pipeline/safety_distance.hpp"
#include "tests/gateway/completion/completion_rig.hpp"

namespace vigil::completion::test {
namespace {

// Distance from the zone to the closest unknown piece (+inf: none).
double unknown_distance(const fusion::CameraOccupancy& occ, const pipeline::SafetyZone& zone) {
  std::vector<const geo::Polytope*> hulls;
  for (const fusion::Piece& p : occ.pieces) {
    if (p.kind == fusion::PieceKind::kUnknown) hulls.push_back(p.hull);
  }
  return pipeline::minimum_distance(zone, hulls).distance;
}

// The camera at its level without a robot state (level 4 before the camera ran B.a), the
// gateway with it.
const fusion::CameraOccupancy& camera_without_robot(Rig& rig, std::uint64_t k) {
  const pipeline::EncodedPayload e = rig.encode(rig.process_with(k, nullptr));
  return rig.completer->complete(e.type, std::span<const std::byte>(rig.payload.data(), e.size),
                                 rig.joints.measured_ns, &rig.joints);
}

struct Figures {
  int frames = 0;
  int worse_than_level3 = 0;      // level 4 closer than level 3 by more than 1 mm
  int old_worse_than_level3 = 0;  // the same for the old level 4
  double level3_sum = 0.0, level4_sum = 0.0, old_sum = 0.0;
};

Figures run(std::size_t camera, int frames) {
  Rig rig(camera, 3);
  robot::RobotGeometry geometry;
  pipeline::SafetyZone zone;
  Figures f;
  for (int i = 0; i < frames; ++i) {
    const std::uint64_t k = rig.render_spread(i, frames, 1.0, 1.0);
    if (!rig.robot_geometry(geometry) || !pipeline::build_safety_zone(geometry, 0.0, zone)) {
      ADD_FAILURE() << "robot geometry";
      break;
    }
    rig.set_level(3);
    const fusion::CameraOccupancy& o3 = rig.camera_then_gateway(k, &rig.joints);
    EXPECT_TRUE(o3.valid) << to_string(rig.completer->last_error());
    const double d3 = unknown_distance(o3, zone);
    rig.set_level(4);
    const fusion::CameraOccupancy& o4 = rig.camera_then_gateway(k, &rig.joints);
    EXPECT_TRUE(o4.valid) << to_string(rig.completer->last_error());
    const double d4 = unknown_distance(o4, zone);
    const fusion::CameraOccupancy& old = camera_without_robot(rig, k);
    EXPECT_TRUE(old.valid) << to_string(rig.completer->last_error());
    const double d_old = unknown_distance(old, zone);
    ++f.frames;
    f.worse_than_level3 += d4 < d3 - 1e-3;
    f.old_worse_than_level3 += d_old < d3 - 1e-3;
    f.level3_sum += std::isfinite(d3) ? d3 : 0.0;
    f.level4_sum += std::isfinite(d4) ? d4 : 0.0;
    f.old_sum += std::isfinite(d_old) ? d_old : 0.0;
    EXPECT_GE(d4, d3 - 1e-3) << "camera " << camera << " frame " << k;
  }
  std::printf(
      "camera %zu, %d frames: closest unknown piece, mean over frames: level 3 %.3f m, level 4 "
      "%.3f m, old level 4 %.3f m; frames closer than level 3: level 4 %d, old level 4 %d\n",
      camera, f.frames, f.level3_sum / std::max(1, f.frames), f.level4_sum / std::max(1, f.frames),
      f.old_sum / std::max(1, f.frames), f.worse_than_level3, f.old_worse_than_level3);
  return f;
}

constexpr int kFrames = kFastBuild ? 12 : 3;

TEST(Level4RobotParts, NoCloserThanLevel3AndTheOldLevel4Was) {
  const Figures pmd = run(0, kFrames);
  const Figures col = run(2, kFrames);
  EXPECT_EQ(pmd.worse_than_level3 + col.worse_than_level3, 0);
  // Not vacuous: without B.a on the camera, level 4 was closer than level 3 on the demo.
  EXPECT_GT(pmd.old_worse_than_level3 + col.old_worse_than_level3, 0);
}

}  // namespace
}  // namespace vigil::completion::test
