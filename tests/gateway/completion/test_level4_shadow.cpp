// Level 4 at the gateway: B.a runs here too (the camera runs it only to keep the robot's pixels
// out of the objects' hulls: test_level4_robot_parts.cpp), and a hull counts as the robot's
// shadow only when it lies inside a shadow cone the gateway rendered (camera_completer.hpp,
// level 4 robot rule).
//  - Hand-made level-4 payloads around a rendered shadow cone (from the level-5 virtual part at
//    the same robot state), from a camera that ran no B.a (its frame names no robot state): for a
//    colour camera the cone itself, a box inside it and a box between it and the camera are robot
//    shadow (no range), for a depth camera unknown (the gateway cannot tell the robot from a hand
//    in front of it); the same hull moved sideways or toward the camera (its corners at the
//    camera then pass behind it), or a box outside the cone, is unknown; an unseen-kind hull stays
//    unseen; without a robot state at the gateway everything detected is unknown.
//  - The same from a camera that ran B.a: its robot-kind hulls inside a cone are robot shadow,
//    its detected hulls are unknown wherever they lie (a hand in front of the arm, which B.a left
//    as foreground, must not become shadow because it lies within the arm's outline).
//  - On the demo: hulls on the robot do become robot shadow (not vacuous), and every level-4
//    piece the gateway calls robot shadow lies inside a cone of the level-5 virtual part computed
//    independently at the same state (within the documented tolerance).
#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "shared/wire/payload_objects.hpp"
#include "shared/wire/payload_status.hpp"
#include "tests/gateway/completion/completion_rig.hpp"

namespace vigil::completion::test {
namespace {

constexpr std::size_t kPmd1 = 0;
constexpr std::size_t kCol1 = 2;

wire::CameraKind kind_of(const Rig& rig) {
  return rig.cam.depth() ? wire::CameraKind::kDepth : wire::CameraKind::kColour;
}

std::vector<std::byte> distance_payload(const Rig& rig) {
  wire::MinimumDistance d;
  d.frame.camera = kind_of(rig);
  d.frame.robot_state_sequence = rig.joints.sequence;
  d.distance = 1.0f;
  d.detected_distance = 1.0f;
  std::vector<std::byte> out(wire::kMinimumDistanceSize);
  EXPECT_TRUE(wire::encode_minimum_distance(d, out).ok());
  return out;
}

// The virtual part (level 5) at the rig's robot state: copies of its robot shadow cones.
std::vector<std::vector<Vec3>> shadow_cones(Rig& rig) {
  const std::vector<std::byte> p = distance_payload(rig);
  const fusion::CameraOccupancy& occ = rig.completer->complete(
      wire::PayloadType::kMinimumDistance, p, rig.joints.measured_ns, &rig.joints);
  EXPECT_TRUE(occ.valid) << to_string(rig.completer->last_error());
  std::vector<std::vector<Vec3>> cones;
  for (const fusion::Piece& piece : occ.pieces) {
    if (piece.kind == fusion::PieceKind::kRobotShadow)
      cones.emplace_back(piece.hull->vertices().begin(), piece.hull->vertices().end());
  }
  return cones;
}

struct HandObject {
  wire::ObjectKind kind = wire::ObjectKind::kDetected;
  std::vector<Vec3> vertices;
};

// Who made the payload: a camera without a robot state (no B.a) or one that ran B.a.
enum class CameraRan : std::uint8_t { kNoRobotState, kBa };

// Completes a level-4 payload of these objects; returns the kinds of the pieces after the
// virtual part (the payload's hulls, in order).
std::vector<fusion::PieceKind> complete_level4(Rig& rig, const std::vector<HandObject>& objs,
                                               const pipeline::RobotJoints* robot,
                                               std::size_t virtual_pieces,
                                               CameraRan ran = CameraRan::kNoRobotState) {
  std::vector<wire::ObjectEntry> entries;
  std::vector<wire::Point3f> points;
  for (const HandObject& o : objs) {
    entries.push_back({static_cast<std::uint32_t>(o.vertices.size()), o.kind, 0});
    for (const Vec3& v : o.vertices)
      points.push_back(
          {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())});
  }
  wire::FrameInfo f;
  f.camera = kind_of(rig);
  if (ran == CameraRan::kBa) f.robot_state_sequence = rig.joints.sequence;
  if (rig.cam.depth()) f.thresholds = rig.pipe->thresholds_generation();
  std::vector<std::byte> out(wire::object_points_size(entries.size(), points.size()));
  const auto enc = wire::encode_hull_vertices(f, entries, points, out);
  EXPECT_TRUE(enc.ok());
  const fusion::CameraOccupancy& occ = rig.completer->complete(
      wire::PayloadType::kHullVertices, std::span<const std::byte>(out.data(), enc.value),
      rig.joints.measured_ns, robot);
  EXPECT_TRUE(occ.valid) << to_string(rig.completer->last_error());
  std::vector<fusion::PieceKind> kinds;
  EXPECT_EQ(occ.pieces.size(), virtual_pieces + objs.size());
  for (std::size_t i = virtual_pieces; i < occ.pieces.size(); ++i)
    kinds.push_back(occ.pieces[i].kind);
  return kinds;
}

std::vector<Vec3> box_around(const Vec3& c, double h) {
  std::vector<Vec3> v;
  for (int i = 0; i < 8; ++i)
    v.push_back(c + Vec3((i & 1) ? h : -h, (i & 2) ? h : -h, (i & 4) ? h : -h));
  return v;
}

void expect_rule(std::size_t camera) {
  Rig rig(camera, 4);
  rig.render(static_cast<std::uint64_t>(8 * rig.cam.fps()));
  const std::vector<std::vector<Vec3>> cones = shadow_cones(rig);
  ASSERT_FALSE(cones.empty()) << "the robot is in view";
  const std::size_t virtual_pieces = rig.completer->occupancy().pieces.size();
  // The largest cone: a robot part.
  const auto& cone = *std::max_element(
      cones.begin(), cones.end(), [](const auto& a, const auto& b) { return a.size() < b.size(); });
  const Vec3 f = rig.model.focal_point();
  Vec3 centroid = Vec3::Zero();
  for (const Vec3& v : cone)
    centroid += v;
  centroid /= static_cast<double>(cone.size());
  // Toward the camera by 5 cm; sideways by 5 cm (perpendicular to the ray to the centroid).
  std::vector<Vec3> nearer, sideways;
  const Vec3 side = (centroid - f).cross(Vec3::UnitZ()).normalized();
  for (const Vec3& v : cone) {
    nearer.push_back(v + 0.05 * (f - v).normalized());
    sideways.push_back(v + 0.05 * side);
  }
  const std::vector<HandObject> objs = {
      {wire::ObjectKind::kDetected, cone},
      {wire::ObjectKind::kDetected, nearer},
      {wire::ObjectKind::kDetected, sideways},
      {wire::ObjectKind::kDetected, box_around(centroid, 0.01)},
      {wire::ObjectKind::kDetected, box_around(f + 0.3 * (centroid - f).normalized(), 0.01)},
      {wire::ObjectKind::kUnseen, cone},
      {wire::ObjectKind::kDetected, box_around(centroid + 1.0 * side, 0.01)},
  };
  const std::vector<fusion::PieceKind> k = complete_level4(rig, objs, &rig.joints, virtual_pieces);
  ASSERT_EQ(k.size(), objs.size());
  // A colour camera's detected hulls inside a cone are its robot's shadow (no range: in front of
  // the robot cannot be told from behind it, robot_render.hpp (c)); a depth camera's stay unknown
  // (from a whole cone the gateway cannot tell the robot from a hand in front of it).
  const fusion::PieceKind colour_shadow =
      rig.cam.depth() ? fusion::PieceKind::kUnknown : fusion::PieceKind::kRobotShadow;
  EXPECT_EQ(k[0], colour_shadow) << "the rendered cone itself";
  EXPECT_EQ(k[3], colour_shadow) << "a small box inside the shadow";
  EXPECT_EQ(k[4], colour_shadow) << "a small box 0.3 m from the camera, in line with the robot";
  // Moved 5 cm toward the camera, the cone's corners at the camera pass behind it: outside.
  EXPECT_EQ(k[1], fusion::PieceKind::kUnknown) << "moved toward the camera";
  EXPECT_EQ(k[2], fusion::PieceKind::kUnknown) << "5 cm beside it";
  EXPECT_EQ(k[5], fusion::PieceKind::kUnseen) << "unseen stays unseen";
  EXPECT_EQ(k[6], fusion::PieceKind::kUnknown) << "a small box 1 m beside the robot";
  // A camera that ran B.a: its robot parts inside a cone are the robot's shadow, wherever along
  // the ray (its cones start where its measurements say); its detected objects are unknown.
  std::vector<HandObject> claims = objs;
  for (HandObject& o : claims) {
    if (o.kind == wire::ObjectKind::kDetected) o.kind = wire::ObjectKind::kRobot;
  }
  const std::vector<fusion::PieceKind> kr =
      complete_level4(rig, claims, &rig.joints, virtual_pieces, CameraRan::kBa);
  ASSERT_EQ(kr.size(), objs.size());
  EXPECT_EQ(kr[0], fusion::PieceKind::kRobotShadow) << "robot part: the cone itself";
  EXPECT_EQ(kr[1], fusion::PieceKind::kUnknown) << "robot part: moved behind the camera";
  EXPECT_EQ(kr[2], fusion::PieceKind::kUnknown) << "robot part: 5 cm beside the cone";
  EXPECT_EQ(kr[3], fusion::PieceKind::kRobotShadow) << "robot part: a box inside";
  EXPECT_EQ(kr[4], fusion::PieceKind::kRobotShadow) << "robot part: between camera and robot";
  EXPECT_EQ(kr[6], fusion::PieceKind::kUnknown) << "robot part: 1 m beside the robot";
  const std::vector<fusion::PieceKind> kd =
      complete_level4(rig, objs, &rig.joints, virtual_pieces, CameraRan::kBa);
  ASSERT_EQ(kd.size(), objs.size());
  for (std::size_t i = 0; i < kd.size(); ++i)
    EXPECT_EQ(kd[i], i == 5 ? fusion::PieceKind::kUnseen : fusion::PieceKind::kUnknown)
        << "detected by a camera that ran B.a, object " << i;
  // Without a robot state: no shadow, nothing detected is the robot's (only outside pieces).
  std::size_t outside = 0;
  {
    const std::vector<std::byte> p = distance_payload(rig);
    // Level 5 without a robot state is the safe state; count the outside pieces another way:
    // the virtual part minus its robot cones.
    outside = virtual_pieces - cones.size();
    const fusion::CameraOccupancy& occ = rig.completer->complete(
        wire::PayloadType::kMinimumDistance, p, rig.joints.measured_ns, nullptr);
    EXPECT_FALSE(occ.valid);
    EXPECT_EQ(rig.completer->last_error(), CompletionError::kNoRobotState);
  }
  const std::vector<fusion::PieceKind> none = complete_level4(rig, objs, nullptr, outside);
  ASSERT_EQ(none.size(), objs.size());
  for (std::size_t i = 0; i < none.size(); ++i)
    EXPECT_EQ(none[i], i == 5 ? fusion::PieceKind::kUnseen : fusion::PieceKind::kUnknown) << i;
  EXPECT_EQ(rig.completer->occupancy().robot_sequence, wire::kNoRobotState);
}

TEST(Level4Shadow, Pmd1RuleOnHandMadeHulls) {
  expect_rule(kPmd1);
}
TEST(Level4Shadow, Col1RuleOnHandMadeHulls) {
  expect_rule(kCol1);
}

void expect_demo(std::size_t camera, int frames) {
  Rig rig(camera, 4);
  // A second completer for the level-5 virtual part at the same robot state.
  CameraCompleter virt(99, rig.model, rig.world.robot_model(),
                       rig.world.scenario().monitored_volume, completer_capacity(rig.cam.depth()),
                       CompleterSettings{});
  const double tol = CompleterSettings{}.shadow_tolerance_m;
  long shadow = 0, unknown = 0, violations = 0;
  for (int i = 0; i < frames; ++i) {
    const auto k =
        static_cast<std::uint64_t>((1.0 + 18.0 * i / std::max(1, frames - 1)) * rig.cam.fps());
    rig.render(k);
    const std::vector<std::byte> p = distance_payload(rig);
    const fusion::CameraOccupancy& v =
        virt.complete(wire::PayloadType::kMinimumDistance, p, rig.joints.measured_ns, &rig.joints);
    ASSERT_TRUE(v.valid);
    const fusion::CameraOccupancy& occ = rig.camera_then_gateway(k, &rig.joints);
    ASSERT_TRUE(occ.valid) << to_string(rig.completer->last_error());
    for (const fusion::Piece& piece : occ.pieces) {
      if (piece.kind == fusion::PieceKind::kUnknown) ++unknown;
      if (piece.kind != fusion::PieceKind::kRobotShadow) continue;
      ++shadow;
      bool inside = false;
      for (const fusion::Piece& cone : v.pieces) {
        if (cone.kind != fusion::PieceKind::kRobotShadow) continue;
        inside = std::all_of(piece.hull->vertices().begin(), piece.hull->vertices().end(),
                             [&](const Vec3& x) { return cone.hull->contains(x, tol + 1e-9); });
        if (inside) break;
      }
      violations += !inside;
    }
  }
  const CompleterCounters& c = rig.completer->counters();
  std::printf(
      "camera %zu: level-4 hulls counted robot shadow %llu, left unknown %llu; "
      "robot-shadow pieces %ld (with the rendered cones), unknown %ld\n",
      camera, static_cast<unsigned long long>(c.shadow_hulls),
      static_cast<unsigned long long>(c.unknown_hulls), shadow, unknown);
  EXPECT_EQ(violations, 0);
  EXPECT_GT(c.shadow_hulls, 0u) << "hulls on the robot become robot shadow";
  EXPECT_GT(c.unknown_hulls, 0u) << "the person and the box stay unknown";
}

constexpr int kDemoFrames = kFastBuild ? 10 : 2;

TEST(Level4Shadow, Pmd1DemoShadowHullsLieInRenderedCones) {
  expect_demo(kPmd1, kDemoFrames);
}
TEST(Level4Shadow, Col1DemoShadowHullsLieInRenderedCones) {
  expect_demo(kCol1, kDemoFrames / 2);
}

}  // namespace
}  // namespace vigil::completion::test
