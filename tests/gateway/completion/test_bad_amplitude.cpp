// Bad amplitude never crashes the gateway's completion and never looks safe: a payload of levels
// 0..3 with a non-finite or negative amplitude gives the safe state (kMalformed, the wire
// decoder's rejection); level-0 training frames must all carry amplitude or all lack it (a mix is
// refused, not thrown); a level-0 frame without amplitude after a background learned with it
// gives the safe state (the segmenter refuses it) instead of a segmentation without the cue.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "shared/wire/payload_image.hpp"
#include "shared/wire/payload_objects.hpp"
#include "tests/gateway/completion/completion_rig.hpp"

namespace vigil::completion::test {
namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();

void expect_safe(const CameraCompleter& c, const fusion::CameraOccupancy& occ,
                 CompletionError why) {
  EXPECT_FALSE(occ.valid);
  EXPECT_EQ(c.last_error(), why) << to_string(c.last_error());
  ASSERT_EQ(occ.pieces.size(), 1u);
  EXPECT_EQ(occ.pieces[0].kind, fusion::PieceKind::kUnseen);
}

struct AmplitudeRig {
  AmplitudeRig()
      : world(sim::load_scenario(pipeline::test::demo_scenario())),
        pmd(world.cameras()[0]),
        w(static_cast<std::uint16_t>(pmd.intrinsics.width)),
        h(static_cast<std::uint16_t>(pmd.intrinsics.height)),
        n(std::size_t{w} * h),
        range(n, 3.0f),
        amplitude(n, 0.4f),
        valid(n, 1),
        fg(n, 0) {}
  CameraCompleter make() const {
    return CameraCompleter(7, pmd, world.robot_model(), world.scenario().monitored_volume,
                           completer_capacity(true), CompleterSettings{});
  }
  std::vector<std::byte> raw(bool with_amplitude) const {
    std::vector<std::byte> out(wire::raw_image_size(wire::CameraKind::kDepth, w, h, true));
    const wire::Result<std::size_t> r = wire::encode_raw_depth(
        {{}, w, h}, range, valid,
        with_amplitude ? std::span<const float>(amplitude) : std::span<const float>{}, out);
    EXPECT_TRUE(r.ok());
    out.resize(r.value);
    return out;
  }
  sim::World world;
  cam::CameraModel pmd;
  std::uint16_t w, h;
  std::size_t n;
  std::vector<float> range, amplitude;
  std::vector<std::uint8_t> valid, fg;
};

TEST(CompletionBadAmplitude, NonFiniteOrNegativeAmplitudeIsMalformed) {
  AmplitudeRig s;
  CameraCompleter c = s.make();
  pipeline::RobotJoints none;
  for (const float bad : {kNaN, std::numeric_limits<float>::infinity(), -0.25f}) {
    // Level 1: pixel 7's amplitude.
    std::vector<std::byte> seg(wire::segmentation_size(wire::CameraKind::kDepth, s.w, s.h, true));
    ASSERT_TRUE(
        wire::encode_segmentation({{}, s.w, s.h}, s.fg, s.range, s.valid, s.amplitude, seg).ok());
    wire::store_f32(seg.data() + 20 + 4 * s.n + 4 * 7, bad);
    expect_safe(c, c.complete(wire::PayloadType::kSegmentationImage, seg, 1, &none),
                CompletionError::kMalformed);
    // Level 2: one object of two pixels, the second pixel's amplitude.
    const wire::ObjectEntry objects[] = {{2, wire::ObjectKind::kDetected, 0}};
    const wire::PixelSample pixels[] = {{3, 4, 2.0f}, {5, 6, 2.5f}};
    const float amp[] = {0.5f, 0.5f};
    std::vector<std::byte> px(wire::object_pixels_size(wire::CameraKind::kDepth, 1, 2, true));
    ASSERT_TRUE(wire::encode_object_pixels({}, s.w, s.h, objects, pixels, amp, px).ok());
    wire::store_f32(px.data() + 20 + 8 + 12 + 8, bad);
    expect_safe(c, c.complete(wire::PayloadType::kObjectPixels, px, 1, &none),
                CompletionError::kMalformed);
    // Level 3: one pixel (near, far), its amplitude.
    const wire::Point3f points[] = {{0.0f, 0.0f, 1.0f}, {0.0f, 0.0f, 0.5f}};
    const float amp1[] = {0.5f};
    std::vector<std::byte> pt(wire::object_points_size(1, 2, true));
    ASSERT_TRUE(wire::encode_object_points({}, objects, points, amp1, pt).ok());
    wire::store_f32(pt.data() + 16 + 8 + 24, bad);
    expect_safe(c, c.complete(wire::PayloadType::kObjectPoints, pt, 1, &none),
                CompletionError::kMalformed);
    // Level 0, learning: refused.
    std::vector<std::byte> raw = s.raw(true);
    wire::store_f32(raw.data() + 20 + 4 * s.n + 4 * 9, bad);
    EXPECT_FALSE(c.learn(raw));
    EXPECT_EQ(c.last_error(), CompletionError::kMalformed);
  }
  EXPECT_EQ(c.counters().malformed, 9u);
}

TEST(CompletionBadAmplitude, TrainingFramesMustAgreeOnAmplitude) {
  AmplitudeRig s;
  CameraCompleter c = s.make();
  ASSERT_TRUE(c.learn(s.raw(true)));
  EXPECT_FALSE(c.learn(s.raw(false)));  // refused, not thrown
  EXPECT_EQ(c.last_error(), CompletionError::kShapeMismatch);
  EXPECT_EQ(c.counters().refused_learning, 1u);
  while (!c.learning_done())
    ASSERT_TRUE(c.learn(s.raw(true)));
  c.finish_learning();
  // A later frame without amplitude: the segmenter learned with the cue refuses it.
  pipeline::RobotJoints none;
  expect_safe(c, c.complete(wire::PayloadType::kRawImage, s.raw(false), 1, &none),
              CompletionError::kShapeMismatch);
  // With amplitude it is completed.
  EXPECT_TRUE(c.complete(wire::PayloadType::kRawImage, s.raw(true), 1, &none).valid)
      << to_string(c.last_error());
}

}  // namespace
}  // namespace vigil::completion::test
