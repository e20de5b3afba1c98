// Bad input never crashes the gateway's completion and never looks safe: a payload of the other
// camera kind, of another image size, with counts beyond the completer's capacity, truncated or
// garbage bytes, a type that is no level, level 0 before the background is learned, level 5
// without a robot state: each gives the safe state (valid false, the whole monitored volume as
// one unseen piece) and names the reason.
#include <gtest/gtest.h>

#include <vector>

#include "shared/wire/payload_image.hpp"
#include "shared/wire/payload_objects.hpp"
#include "shared/wire/payload_status.hpp"
#include "tests/gateway/completion/completion_rig.hpp"

namespace vigil::completion::test {
namespace {

void expect_safe(const CameraCompleter& c, const fusion::CameraOccupancy& occ, const geo::Aabb& v,
                 CompletionError why) {
  EXPECT_FALSE(occ.valid);
  EXPECT_EQ(c.last_error(), why) << to_string(c.last_error());
  ASSERT_EQ(occ.pieces.size(), 1u);
  EXPECT_EQ(occ.pieces[0].kind, fusion::PieceKind::kUnseen);
  for (const Vec3& corner : {v.min, v.max, Vec3(0.5 * (v.min + v.max))})
    EXPECT_TRUE(occ.pieces[0].hull->contains(corner, 1e-9));
}

// Hand-made depth frames name thresholds generation 1 (PROTOCOL.md 5.1)...
const wire::FrameInfo kGen1{.thresholds = 1};

// ... which the completer keeps: every pixel's threshold 6.5 m (beyond the cell: no blind layer
// to speak of, so the frames' own content decides).
void give_thresholds(CameraCompleter& c, const cam::CameraModel& m) {
  const auto w = static_cast<std::uint16_t>(m.intrinsics.width);
  const auto h = static_cast<std::uint16_t>(m.intrinsics.height);
  const std::vector<float> t(std::size_t{w} * h, 6.5f);
  std::vector<std::byte> p(wire::thresholds_size(w, h));
  ASSERT_TRUE(wire::encode_thresholds({1, w, h}, t, p).ok());
  ASSERT_TRUE(c.set_thresholds(p));
}

struct Small {
  Small()
      : world(sim::load_scenario(pipeline::test::demo_scenario())),
        volume(world.scenario().monitored_volume) {}
  CameraCompleter make(std::size_t camera, CompleterCapacity cap) {
    return CameraCompleter(7, world.cameras()[camera], world.robot_model(), volume, cap,
                           CompleterSettings{});
  }
  sim::World world;
  geo::Aabb volume;
};

TEST(CompletionBadInput, WrongKindShapeCapacityGarbage) {
  Small s;
  const cam::CameraModel& pmd = s.world.cameras()[0];
  CameraCompleter c(7, pmd, s.world.robot_model(), s.volume, completer_capacity(true),
                    CompleterSettings{});
  const int w = pmd.intrinsics.width, h = pmd.intrinsics.height;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  pipeline::RobotJoints none;
  give_thresholds(c, pmd);

  // Segmentation of a colour camera to a depth completer.
  {
    std::vector<std::uint8_t> fg(n, 0);
    wire::SegmentationInfo info{{}, static_cast<std::uint16_t>(w), static_cast<std::uint16_t>(h)};
    info.frame.camera = wire::CameraKind::kColour;
    std::vector<std::byte> out(
        wire::segmentation_size(wire::CameraKind::kColour, info.width, info.height));
    ASSERT_TRUE(wire::encode_segmentation(info, fg, {}, {}, out).ok());
    expect_safe(c, c.complete(wire::PayloadType::kSegmentationImage, out, 1, &none), s.volume,
                CompletionError::kWrongCameraKind);
  }
  // A depth segmentation of half the size.
  {
    const auto hw = static_cast<std::uint16_t>(w / 2), hh = static_cast<std::uint16_t>(h / 2);
    const std::size_t m = std::size_t{hw} * hh;
    std::vector<std::uint8_t> fg(m, 0), valid(m, 1);
    std::vector<float> range(m, 2.0f);
    wire::SegmentationInfo info{kGen1, hw, hh};
    std::vector<std::byte> out(wire::segmentation_size(wire::CameraKind::kDepth, hw, hh));
    ASSERT_TRUE(wire::encode_segmentation(info, fg, range, valid, out).ok());
    expect_safe(c, c.complete(wire::PayloadType::kSegmentationImage, out, 1, &none), s.volume,
                CompletionError::kShapeMismatch);
  }
  // Object pixels of a larger image (a pixel outside this camera): shape mismatch.
  {
    std::vector<wire::ObjectEntry> e = {{1, wire::ObjectKind::kDetected, 0}};
    std::vector<wire::PixelSample> px = {{static_cast<std::uint16_t>(w + 5), 3, 2.0f}};
    std::vector<std::byte> out(wire::object_pixels_size(wire::CameraKind::kDepth, 1, 1));
    const auto r = wire::encode_object_pixels(kGen1, static_cast<std::uint16_t>(w + 10),
                                              static_cast<std::uint16_t>(h), e, px, out);
    ASSERT_TRUE(r.ok());
    const fusion::CameraOccupancy& occ =
        c.complete(wire::PayloadType::kObjectPixels, out, 1, &none);
    EXPECT_FALSE(occ.valid);
    // Wider than this camera: the decoder's limits (kCapacity) or the shape check.
    EXPECT_TRUE(c.last_error() == CompletionError::kCapacity ||
                c.last_error() == CompletionError::kShapeMismatch);
  }
  // More objects than the completer holds.
  {
    CompleterCapacity cap = completer_capacity(true);
    cap.max_objects = 4;
    CameraCompleter small = s.make(0, cap);
    std::vector<wire::ObjectEntry> e(5, {1, wire::ObjectKind::kDetected, 0});
    std::vector<wire::PixelSample> px;
    for (std::uint16_t i = 0; i < 5; ++i)
      px.push_back({static_cast<std::uint16_t>(10 * i), 5, 2.0f});
    std::vector<std::byte> out(wire::object_pixels_size(wire::CameraKind::kDepth, 5, 5));
    ASSERT_TRUE(wire::encode_object_pixels(kGen1, static_cast<std::uint16_t>(w),
                                           static_cast<std::uint16_t>(h), e, px, out)
                    .ok());
    expect_safe(small, small.complete(wire::PayloadType::kObjectPixels, out, 1, &none), s.volume,
                CompletionError::kCapacity);
    EXPECT_EQ(small.counters().capacity, 1u);
    // A hull of more vertices than max_hull_vertices.
    std::vector<wire::ObjectEntry> he = {{200, wire::ObjectKind::kDetected, 0}};
    std::vector<wire::Point3f> pts(200, {0.1f, 0.2f, 1.0f});
    std::vector<std::byte> hout(wire::object_points_size(1, 200));
    ASSERT_TRUE(wire::encode_hull_vertices(kGen1, he, pts, hout).ok());
    expect_safe(small, small.complete(wire::PayloadType::kHullVertices, hout, 1, &none), s.volume,
                CompletionError::kCapacity);
  }
  // Level 3: an odd number of points in an object (a pair is near, far).
  {
    std::vector<wire::ObjectEntry> e = {{3, wire::ObjectKind::kDetected, 0}};
    std::vector<wire::Point3f> pts(3, {0.0f, 0.0f, 1.0f});
    std::vector<std::byte> out(wire::object_points_size(1, 3));
    ASSERT_TRUE(wire::encode_object_points(kGen1, e, pts, out).ok());
    expect_safe(c, c.complete(wire::PayloadType::kObjectPoints, out, 1, &none), s.volume,
                CompletionError::kShapeMismatch);
    // Points behind the camera do not project into the image.
    const Vec3 f = pmd.focal_point();
    const Vec3 behind = f - 1.0 * (Vec3(0, 0, 0.8) - f).normalized();
    std::vector<wire::Point3f> bp(2,
                                  {static_cast<float>(behind.x()), static_cast<float>(behind.y()),
                                   static_cast<float>(behind.z())});
    e[0].count = 2;
    std::vector<std::byte> out2(wire::object_points_size(1, 2));
    ASSERT_TRUE(wire::encode_object_points(kGen1, e, bp, out2).ok());
    expect_safe(c, c.complete(wire::PayloadType::kObjectPoints, out2, 1, &none), s.volume,
                CompletionError::kShapeMismatch);
  }
  // Truncated and garbage bytes of every level; a type that is no level.
  {
    std::vector<std::byte> junk(333);
    for (std::size_t i = 0; i < junk.size(); ++i)
      junk[i] = static_cast<std::byte>((i * 37 + 11) & 0xFF);
    for (int t = 0; t <= 5; ++t) {
      const fusion::CameraOccupancy& occ =
          c.complete(static_cast<wire::PayloadType>(t), junk, 1, &none);
      EXPECT_FALSE(occ.valid) << t;
      ASSERT_EQ(occ.pieces.size(), 1u);
      const fusion::CameraOccupancy& empty =
          c.complete(static_cast<wire::PayloadType>(t), std::span<const std::byte>{}, 1, &none);
      EXPECT_FALSE(empty.valid) << t;
    }
    expect_safe(c, c.complete(wire::PayloadType::kCameraStatus, junk, 1, &none), s.volume,
                CompletionError::kUnsupportedType);
  }
  // Level 0 before learning; a raw image of the wrong kind is refused for learning.
  {
    std::vector<float> range(n, 3.0f);
    std::vector<std::uint8_t> valid(n, 1);
    wire::RawImageInfo info{{}, static_cast<std::uint16_t>(w), static_cast<std::uint16_t>(h)};
    std::vector<std::byte> out(
        wire::raw_image_size(wire::CameraKind::kDepth, info.width, info.height));
    ASSERT_TRUE(wire::encode_raw_depth(info, range, valid, out).ok());
    expect_safe(c, c.complete(wire::PayloadType::kRawImage, out, 1, &none), s.volume,
                CompletionError::kNotLearned);
    // A degraded frame is never learned from.
    info.frame.flags = wire::frame_flag::kDegraded;
    ASSERT_TRUE(wire::encode_raw_depth(info, range, valid, out).ok());
    EXPECT_FALSE(c.learn(out));
    EXPECT_FALSE(c.background_learned());
    EXPECT_EQ(c.counters().refused_learning, 1u);
    EXPECT_THROW(c.finish_learning(), std::logic_error);  // no frame yet
  }
  // Level 5 without a robot state: the shadow is unknown.
  {
    wire::MinimumDistance d;
    d.distance = 1.0f;
    d.detected_distance = 1.0f;
    std::vector<std::byte> out(wire::kMinimumDistanceSize);
    ASSERT_TRUE(wire::encode_minimum_distance(d, out).ok());
    expect_safe(c, c.complete(wire::PayloadType::kMinimumDistance, out, 1, nullptr), s.volume,
                CompletionError::kNoRobotState);
    pipeline::RobotJoints wrong_dof;
    wrong_dof.dof = 2;
    wrong_dof.sequence = 3;
    expect_safe(c, c.complete(wire::PayloadType::kMinimumDistance, out, 1, &wrong_dof), s.volume,
                CompletionError::kNoRobotState);
  }
  EXPECT_GT(c.counters().safe_states, 10u);
}

// A degraded level-1 frame may be a corrupt one (the camera's segmentation all invalid, which
// the mask cannot carry): every ray unseen. The same frame not degraded: nothing in view.
TEST(CompletionBadInput, DegradedSegmentationIsAllUnseen) {
  Small s;
  const cam::CameraModel& pmd = s.world.cameras()[0];
  CameraCompleter c(7, pmd, s.world.robot_model(), s.volume, completer_capacity(true),
                    CompleterSettings{});
  give_thresholds(c, pmd);
  const auto w = static_cast<std::uint16_t>(pmd.intrinsics.width);
  const auto h = static_cast<std::uint16_t>(pmd.intrinsics.height);
  const std::size_t n = std::size_t{w} * h;
  std::vector<std::uint8_t> fg(n, 0), valid(n, 1);
  std::vector<float> range(n, 6.0f);
  const Vec3 f = pmd.focal_point();
  const Vec3 probe = f + 2.0 * (Vec3(0, 0, 0.8) - f).normalized();  // on the optical axis
  for (const bool degraded : {false, true}) {
    wire::SegmentationInfo info{kGen1, w, h};
    if (degraded) info.frame.flags = wire::frame_flag::kDegraded;
    std::vector<std::byte> out(wire::segmentation_size(wire::CameraKind::kDepth, w, h));
    ASSERT_TRUE(wire::encode_segmentation(info, fg, range, valid, out).ok());
    const fusion::CameraOccupancy& occ =
        c.complete(wire::PayloadType::kSegmentationImage, out, 1, nullptr);
    ASSERT_TRUE(occ.valid);
    EXPECT_EQ(occ.degraded, degraded);
    EXPECT_EQ(covering(occ, probe).unknown_or_unseen, degraded);
  }
}

TEST(CompletionBadInput, ConstructionRejectsBadSettings) {
  Small s;
  CompleterSettings bad;
  bad.shadow_tolerance_m = -1.0;
  EXPECT_THROW(CameraCompleter(1, s.world.cameras()[0], s.world.robot_model(), s.volume,
                               completer_capacity(true), bad),
               std::invalid_argument);
  CompleterCapacity cap = completer_capacity(true);
  cap.max_objects = 70000;
  EXPECT_THROW(CameraCompleter(1, s.world.cameras()[0], s.world.robot_model(), s.volume, cap,
                               CompleterSettings{}),
               std::invalid_argument);
  EXPECT_THROW(CameraCompleter(1, s.world.cameras()[0], s.world.robot_model(), geo::Aabb{},
                               completer_capacity(true), CompleterSettings{}),
               std::invalid_argument);
}

}  // namespace
}  // namespace vigil::completion::test
