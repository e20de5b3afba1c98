// The gateway's B.a is the camera's, at every depth level (ARCHITECTURE.md: the level moves the
// cut, it never selects another implementation). On simulated frames of a person walking up to
// the moving robot (tests/gateway/service/scenarios/walking_human.yaml, PMD 1), for each level
// 0..3 the camera runs at that level, its payload goes through the real wire path (LevelEncoder,
// the shared/wire decoders in CameraCompleter), and the gateway's completed classification is
// compared with the camera's own level-5 classification of the same frame (the reference: the
// camera's B.a with its amplitude):
//  - kForeground pixels inside the rendered robot silhouette (the unknown pixels that touch the
//    robot, each an unknown cone: distance 0) are the same set;
//  - kRobot pixels are the same set at levels 0 and 1. At levels 2 and 3 the gateway's set may be
//    larger by pixels the camera called background that lie in the one-pixel ring it grows around
//    invalid rays (sent as unseen space: kInvalid at the gateway, then robot where rendered,
//    completer file comment); each such extra pixel is checked to be camera-background.
// Level 3 carries ranges as points (float): a pixel within float rounding of its tolerance could
// flip; none does on these frames, and the test allows none.
// The same payloads without amplitude (range only: the gateway before this change) are completed
// too, and the unknown pixels inside the silhouette are printed for both: the report's figure.
#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "shared/pipeline/robot_render.hpp"
#include "tests/gateway/completion/completion_rig.hpp"

namespace vigil::completion::test {
namespace {

constexpr int kFrames = kFastBuild ? 12 : 3;

std::filesystem::path walking_human() {
  return std::filesystem::path(VIGIL_SOURCE_DIR) /
         "tests/gateway/service/scenarios/walking_human.yaml";
}

// The payload as a camera without amplitude would send it (the range-only layouts).
pipeline::EncodedPayload encode_without_amplitude(Rig& rig, const pipeline::FrameResult& r,
                                                  std::vector<std::byte>& out) {
  pipeline::FrameResult plain = r;
  plain.amplitude = {};
  const pipeline::DepthFrame f = rig.cam.depth_frame();
  const pipeline::DepthFrame range_only{f.width, f.height, f.range_m, f.valid, {}};
  const wire::Result<pipeline::EncodedPayload> e = rig.encoder.encode(plain, range_only, out);
  if (!e.ok()) throw std::runtime_error("encode failed");
  return e.value;
}

struct LevelStats {
  int frames = 0;
  long reference_unknown = 0;    // camera level 5: kForeground inside the silhouette
  long after_unknown = 0;        // gateway, with amplitude
  long before_unknown = 0;       // gateway, range only
  long robot_pixels = 0;         // camera level 5 kRobot
  long unknown_mismatch = 0;     // pixels in one unknown set only
  long foreground_mismatch = 0;  // the same over the whole image
  long robot_missing = 0;        // camera kRobot, gateway not
  long robot_extra = 0;          // gateway kRobot, camera not (levels 2, 3: camera-background ring)
  long robot_extra_not_background = 0;
  std::size_t bytes = 0, bytes_range_only = 0;  // payload bytes over the frames
};

LevelStats run_level(int level) {
  Rig rig(0, level, 0, walking_human());
  const int w = rig.cam.width(), h = rig.cam.height();
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  // The range-only gateway: a second completer fed the same frames without amplitude.
  CameraCompleter before(1, rig.model, rig.world.robot_model(),
                         rig.world.scenario().monitored_volume, completer_capacity(true),
                         CompleterSettings{});
  std::vector<std::byte> plain(rig.payload.size());
  rig.deliver_thresholds(before);
  if (level == 0) {
    rig.set_level(0);
    for (int k = 0; !rig.completer->learning_done(); ++k) {
      rig.render_empty(k);
      const pipeline::FrameResult& r = rig.process_current(static_cast<std::uint64_t>(k));
      const pipeline::EncodedPayload e = rig.encode(r);
      EXPECT_TRUE(rig.completer->learn(std::span<const std::byte>(rig.payload.data(), e.size)));
      const pipeline::EncodedPayload p = encode_without_amplitude(rig, r, plain);
      EXPECT_TRUE(before.learn(std::span<const std::byte>(plain.data(), p.size)));
    }
    rig.completer->finish_learning();
    before.finish_learning();
  }
  // The rendered robot silhouette (the pipeline's own renderer and cover growth).
  pipeline::RobotRenderer renderer(
      rig.model, pipeline::recommended_cover_px(rig.model.type, pipeline::MorphologyOptions{}));
  std::vector<float> robot_range(n);
  robot::RobotGeometry geometry;

  LevelStats st;
  for (int i = 0; i < kFrames; ++i) {
    // Over the run: the person walks in (0-1 s) and stands by the moving robot (1-3 s).
    const std::uint64_t k = rig.render_spread(i, kFrames, 0.5, 0.1);
    if (!rig.robot_geometry(geometry)) {
      ADD_FAILURE() << "robot geometry";
      break;
    }
    EXPECT_TRUE(renderer.render(geometry, 0.0f, {w, h, robot_range}).ok);

    rig.set_level(5);
    const pipeline::FrameResult& ref = rig.process_current(k);
    EXPECT_TRUE(ref.ok);
    const std::vector<std::uint8_t> reference(ref.classes.pixels.begin(), ref.classes.pixels.end());
    rig.set_level(level);
    const pipeline::FrameResult& r = rig.process_current(k);
    EXPECT_TRUE(r.ok);
    const pipeline::EncodedPayload e = rig.encode(r);
    const pipeline::EncodedPayload p = encode_without_amplitude(rig, r, plain);
    EXPECT_GT(e.size, p.size) << "the amplitude is on the wire";
    st.bytes += e.size;
    st.bytes_range_only += p.size;
    const fusion::CameraOccupancy& occ =
        rig.completer->complete(e.type, std::span<const std::byte>(rig.payload.data(), e.size),
                                rig.joints.measured_ns, &rig.joints);
    EXPECT_TRUE(occ.valid) << to_string(rig.completer->last_error());
    EXPECT_EQ(occ.robot_sequence, rig.joints.sequence);
    const fusion::CameraOccupancy& occ_before =
        before.complete(p.type, std::span<const std::byte>(plain.data(), p.size),
                        rig.joints.measured_ns, &rig.joints);
    EXPECT_TRUE(occ_before.valid) << to_string(before.last_error());
    const pipeline::ImageView<const std::uint8_t> after = rig.completer->segmentation();
    const pipeline::ImageView<const std::uint8_t> range_only = before.segmentation();
    if (!after.same_shape(w, h) || !range_only.same_shape(w, h)) {
      ADD_FAILURE() << "no segmentation at level " << level;
      break;
    }
    long ref_unknown = 0, after_unknown = 0, before_unknown = 0;
    for (std::size_t j = 0; j < n; ++j) {
      const bool inside = std::isfinite(robot_range[j]);
      const bool ref_fg = inside && reference[j] == pipeline::kForeground;
      const bool after_fg = inside && after.pixels[j] == pipeline::kForeground;
      ref_unknown += ref_fg;
      after_unknown += after_fg;
      before_unknown += inside && range_only.pixels[j] == pipeline::kForeground;
      st.unknown_mismatch += ref_fg != after_fg;
      st.foreground_mismatch +=
          (reference[j] == pipeline::kForeground) != (after.pixels[j] == pipeline::kForeground);
      const bool ref_robot = reference[j] == pipeline::kRobot;
      const bool after_robot = after.pixels[j] == pipeline::kRobot;
      st.robot_pixels += ref_robot;
      st.robot_missing += ref_robot && !after_robot;
      if (after_robot && !ref_robot) {
        ++st.robot_extra;
        st.robot_extra_not_background += reference[j] != pipeline::kBackground;
      }
    }
    std::printf(
        "level %d frame %3llu: unknown pixels inside the robot silhouette: camera level 5 %ld, "
        "gateway with amplitude %ld, gateway range only %ld\n",
        level, static_cast<unsigned long long>(k), ref_unknown, after_unknown, before_unknown);
    st.reference_unknown += ref_unknown;
    st.after_unknown += after_unknown;
    st.before_unknown += before_unknown;
    ++st.frames;
  }
  std::printf(
      "level %d over %d frames: unknown inside silhouette camera %ld / gateway %ld (range only "
      "%ld); %ld unknown pixels differ (whole image %ld); camera robot pixels %ld, missing at "
      "the gateway %ld, extra %ld (of which not camera-background %ld); payload %zu bytes per "
      "frame (range only %zu)\n",
      level, st.frames, st.reference_unknown, st.after_unknown, st.before_unknown,
      st.unknown_mismatch, st.foreground_mismatch, st.robot_pixels, st.robot_missing,
      st.robot_extra, st.robot_extra_not_background,
      st.bytes / static_cast<std::size_t>(std::max(1, st.frames)),
      st.bytes_range_only / static_cast<std::size_t>(std::max(1, st.frames)));
  return st;
}

void expect_same_as_camera(int level) {
  const LevelStats st = run_level(level);
  EXPECT_EQ(st.frames, kFrames);
  EXPECT_GT(st.robot_pixels, 1000 * st.frames) << "the robot is in view (not vacuous)";
  EXPECT_EQ(st.unknown_mismatch, 0);
  EXPECT_EQ(st.foreground_mismatch, 0);
  // The comparison can fail: range only (the gateway before amplitude) it does on these frames.
  EXPECT_GT(st.before_unknown, st.reference_unknown);
  EXPECT_EQ(st.robot_missing, 0);
  if (level <= 1) {
    EXPECT_EQ(st.robot_extra, 0);
  }
  EXPECT_EQ(st.robot_extra_not_background, 0);
}

TEST(CompletionAmplitude, Level0GatewayClassifiesAsTheCamera) {
  expect_same_as_camera(0);
}
TEST(CompletionAmplitude, Level1GatewayClassifiesAsTheCamera) {
  expect_same_as_camera(1);
}
TEST(CompletionAmplitude, Level2GatewayClassifiesAsTheCamera) {
  expect_same_as_camera(2);
}
TEST(CompletionAmplitude, Level3GatewayClassifiesAsTheCamera) {
  expect_same_as_camera(3);
}

}  // namespace
}  // namespace vigil::completion::test
