// A depth camera's blind layer at the gateway (PROTOCOL.md 5.9, ARCHITECTURE.md principle 1).
// Behind a background pixel's foreground threshold the camera sees nothing: at levels 1..4 the
// gateway must count that segment of every ray as occupied-or-unseen, as the camera's own level
// 5 does. The oracle is the definition: points on the segment [threshold, exit of the monitored
// volume] of pixels whose segment is at least D long, taken from the thresholds the camera
// segmented with; a gateway without them (all +inf: what it did before revision 3) leaves such
// points free, which shows the check can fail. And frames of other thresholds are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "shared/pipeline/blind_layer.hpp"
#include "shared/pipeline/lift.hpp"
#include "tests/gateway/completion/completion_rig.hpp"

namespace vigil::completion::test {
namespace {

constexpr std::size_t kPmd1 = 0;
constexpr std::uint64_t kFrame = 60;  // 6 s: the person stands by the robot

struct BlindStats {
  long points = 0;      // points on blind segments
  long uncovered = 0;   // in no piece of the occupancy
  long robot_only = 0;  // only in robot shadow pieces (principle 2 suppresses them)
};

// Every 7th pixel with a blind segment of at least D: its near end (1 cm behind the threshold),
// middle and far end (1 cm before the exit).
BlindStats blind_points(const Rig& rig, const fusion::CameraOccupancy& occ) {
  const pipeline::RayTable rays(rig.model, rig.world.scenario().monitored_volume);
  const std::span<const float> t = rig.pipe->foreground_thresholds();
  const double d = pipeline::BlindLayerParams{}.detection_capability_m;
  BlindStats s;
  for (int y = 0; y < rays.height(); ++y) {
    for (int x = (y * 3) % 7; x < rays.width(); x += 7) {
      const std::size_t i = static_cast<std::size_t>(y) * rays.width() + x;
      const pipeline::PixelRay& r = rays.ray(x, y);
      if (!r.in_volume || !std::isfinite(t[i])) continue;
      const double t0 = std::max<double>(t[i], r.t_enter);
      const double t1 = r.t_exit;
      if (t1 - t0 < d + 0.02) continue;
      for (const double range : {t0 + 0.01, 0.5 * (t0 + t1), t1 - 0.01}) {
        const Cover c = covering(occ, rays.point(r, range), 1e-6);
        ++s.points;
        if (!c.any) ++s.uncovered;
        if (c.any && !c.unknown_or_unseen) ++s.robot_only;
      }
    }
  }
  return s;
}

void expect_blind_layer_unseen(int level) {
  Rig rig(kPmd1, level);
  rig.render(kFrame);
  const fusion::CameraOccupancy& occ = rig.camera_then_gateway(kFrame, &rig.joints);
  ASSERT_TRUE(occ.valid) << to_string(rig.completer->last_error());
  const BlindStats with = blind_points(rig, occ);
  EXPECT_GT(with.points, 1000) << "not vacuous";
  EXPECT_EQ(with.uncovered, 0) << "level " << level;

  // The gateway before revision 3: no thresholds, no blind layer (all +inf as its thresholds).
  const auto w = static_cast<std::uint16_t>(rig.cam.width());
  const auto h = static_cast<std::uint16_t>(rig.cam.height());
  std::vector<float> none(std::size_t{w} * h, std::numeric_limits<float>::infinity());
  std::vector<std::byte> p(wire::thresholds_size(w, h));
  ASSERT_TRUE(wire::encode_thresholds({rig.pipe->thresholds_generation(), w, h}, none, p).ok());
  ASSERT_TRUE(rig.completer->set_thresholds(p));
  const fusion::CameraOccupancy& old = rig.camera_then_gateway(kFrame, &rig.joints);
  ASSERT_TRUE(old.valid);
  const BlindStats without = blind_points(rig, old);
  EXPECT_GT(without.uncovered, without.points / 4) << "the check would have caught the gap";
  std::printf(
      "level %d: %ld blind points, uncovered %ld (robot shadow only %ld); without the "
      "camera's thresholds uncovered %ld\n",
      level, with.points, with.uncovered, with.robot_only, without.uncovered);
}

TEST(CompletionThresholds, BlindLayerIsUnseenAtLevel1) {
  expect_blind_layer_unseen(1);
}
TEST(CompletionThresholds, BlindLayerIsUnseenAtLevel2) {
  expect_blind_layer_unseen(2);
}
TEST(CompletionThresholds, BlindLayerIsUnseenAtLevel3) {
  expect_blind_layer_unseen(3);
}
TEST(CompletionThresholds, BlindLayerIsUnseenAtLevel4) {
  expect_blind_layer_unseen(4);
}

// A frame names the generation of the thresholds it was segmented with; the gateway completes
// levels 1..4 only with those (safe state otherwise, named and counted). Level 5 does not need
// them.
TEST(CompletionThresholds, FramesOfOtherThresholdsAreRefused) {
  Rig rig(kPmd1, 1);
  rig.render(kFrame);
  ASSERT_TRUE(rig.camera_then_gateway(kFrame, &rig.joints).valid);
  const std::uint8_t first = rig.pipe->thresholds_generation();
  EXPECT_EQ(rig.completer->thresholds_generation(), first);

  // The camera gets a new margin: new thresholds, the next generation; the old ones do not do.
  pipeline::PipelineSettings s = rig.pipe->settings();
  s.depth_min_margin_m += 0.02f;
  ASSERT_TRUE(rig.pipe->configure(s));
  EXPECT_EQ(rig.pipe->thresholds_generation(), first + 1);
  const fusion::CameraOccupancy& refused = rig.camera_then_gateway(kFrame, &rig.joints);
  EXPECT_FALSE(refused.valid);
  EXPECT_EQ(rig.completer->last_error(), CompletionError::kNoThresholds);
  EXPECT_EQ(rig.completer->counters().no_thresholds, 1u);
  ASSERT_EQ(refused.pieces.size(), 1u);  // the safe state: the whole volume unseen
  rig.deliver_thresholds();
  EXPECT_TRUE(rig.camera_then_gateway(kFrame, &rig.joints).valid);

  // A level change alone keeps the thresholds (and their generation).
  rig.set_level(3);
  EXPECT_EQ(rig.pipe->thresholds_generation(), first + 1);
  EXPECT_TRUE(rig.camera_then_gateway(kFrame, &rig.joints).valid);

  // The camera restarted (the service forgets on a new session): refused until they come again.
  rig.completer->forget_thresholds();
  EXPECT_FALSE(rig.completer->pipeline().has_adopted_thresholds());
  EXPECT_EQ(rig.completer->thresholds_generation(), 0);
  for (const int level : {1, 2, 3, 4}) {
    rig.set_level(level);
    EXPECT_FALSE(rig.camera_then_gateway(kFrame, &rig.joints).valid) << level;
    EXPECT_EQ(rig.completer->last_error(), CompletionError::kNoThresholds) << level;
  }
  rig.set_level(5);
  EXPECT_TRUE(rig.camera_then_gateway(kFrame, &rig.joints).valid)
      << to_string(rig.completer->last_error());
}

TEST(CompletionThresholds, BadThresholdsAreRefusedAndKeepTheOldOnes) {
  Rig rig(kPmd1, 1);
  const std::uint8_t kept = rig.completer->thresholds_generation();
  ASSERT_NE(kept, 0);
  const auto w = static_cast<std::uint16_t>(rig.cam.width());
  const auto h = static_cast<std::uint16_t>(rig.cam.height());
  // Another image size.
  std::vector<float> t(static_cast<std::size_t>(w / 2) * static_cast<std::size_t>(h / 2), 2.0f);
  std::vector<std::byte> p(wire::thresholds_size(w, h));
  auto enc = wire::encode_thresholds(
      {9, static_cast<std::uint16_t>(w / 2), static_cast<std::uint16_t>(h / 2)}, t, p);
  ASSERT_TRUE(enc.ok());
  EXPECT_FALSE(rig.completer->set_thresholds(std::span<const std::byte>(p.data(), enc.value)));
  EXPECT_EQ(rig.completer->thresholds_error(), CompletionError::kShapeMismatch);
  // Garbage, truncated, a NaN threshold.
  std::vector<std::byte> junk(333, std::byte{0x5A});
  EXPECT_FALSE(rig.completer->set_thresholds(junk));
  EXPECT_EQ(rig.completer->thresholds_error(), CompletionError::kMalformed);
  std::vector<float> full(std::size_t{w} * h, 2.0f);
  enc = wire::encode_thresholds({9, w, h}, full, p);
  ASSERT_TRUE(enc.ok());
  EXPECT_FALSE(rig.completer->set_thresholds(std::span<const std::byte>(p.data(), enc.value - 1)));
  wire::store_f32(p.data() + 8 + 4 * 100, std::numeric_limits<float>::quiet_NaN());
  EXPECT_FALSE(rig.completer->set_thresholds(p));
  EXPECT_EQ(rig.completer->thresholds_generation(), kept);
  EXPECT_EQ(rig.completer->counters().thresholds_refused, 4u);
  // Frames of the kept generation still complete.
  rig.render(kFrame);
  EXPECT_TRUE(rig.camera_then_gateway(kFrame, &rig.joints).valid);

  // A colour camera has no thresholds.
  Rig colour(2, 1);
  EXPECT_FALSE(colour.completer->set_thresholds(p));
  EXPECT_EQ(colour.completer->thresholds_error(), CompletionError::kWrongCameraKind);
}

}  // namespace
}  // namespace vigil::completion::test
