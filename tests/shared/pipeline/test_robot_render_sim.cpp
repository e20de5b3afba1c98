// B.a on the simulated demo workcell (hal/sim/scenarios/demo.yaml, all four cameras, the robot
// swinging over the 20 s while a person walks up to it), judged against the renderer's ground
// truth (truth id 2 = robot, per pixel-centre ray):
//  - rendering: every pixel whose truth is the robot is rendered as robot (finite robot range);
//  - classification after the real A.a segmentation of the simulated frames: the target
//    is "robot pixels not reported as unknown in >= 99 % of frames". A frame passes when no
//    truth-robot pixel is left kForeground, except pixels whose 3x3 neighbourhood holds an
//    object's truth id: their footprint (or the segmentation's 3x3 closing) mixes in an unknown
//    object, which is then rightly unknown (the person's hand in front of the arm). The strict
//    figure (no exception) is printed too;
//  - the robot's surroundings: background pixels next to the robot (within 3 px, no object
//    within 3 px) that are left unknown foreground, i.e. the segmentation's fringe around the
//    robot that the cover did not absorb (each such pixel is an unknown object touching the
//    robot: distance ~0 at level 5). Bounded by the segmentation's own false-foreground rate
//    (what remains at the recommended cover is that noise, near the robot by chance).
// Covers: recommended_cover_px() for the segmentation's default morphology. A DISABLED_ sweep
// prints the same figures for several cover widths (--gtest_also_run_disabled_tests).
#include <gtest/gtest.h>

#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "shared/pipeline/robot_render.hpp"
#include "tests/shared/pipeline/sim_frames.hpp"

namespace vigil::pipeline::test {
namespace {

struct RunStats {
  std::string camera;
  int frames = 0;
  int frames_with_robot = 0;
  long robot_pixels = 0;         // truth-robot pixels
  long robot_rendered = 0;       // of which rendered
  long robot_unknown = 0;        // of which left unknown (strict)
  long robot_unknown_mixed = 0;  // of those, next to an object (exempt)
  int frames_strict_ok = 0;
  int frames_ok = 0;
  long fringe_pixels = 0;  // background pixels within 3 px of the robot, none of an object
  long fringe_unknown = 0;
  int frames_fringe_clean = 0;
  long robot_class = 0;  // kRobot pixels
};

// Release: every PMD frame (200) and every third colour frame (200 of 600); fewer elsewhere (the
// simulator is 10-30x slower in Debug and under qemu), as test_segment_sim.cpp.
#if defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__) && !defined(__aarch64__)
constexpr int kDepthStep = 1;
constexpr int kColourStep = 3;
#elif defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__)
constexpr int kDepthStep = 1;
constexpr int kColourStep = 10;
#else
constexpr int kDepthStep = 5;
constexpr int kColourStep = 50;
#endif

// Chebyshev-r neighbourhood test by an integral image of a 0/1 mask: O(pixels).
class Near {
 public:
  Near(int w, int h) : w_(w), h_(h), sum_((static_cast<std::size_t>(w) + 1) * (h + 1)) {}
  template <class Pred>
  void build(std::span<const std::uint16_t> truth, Pred pred) {
    const std::size_t W = static_cast<std::size_t>(w_) + 1;
    for (int y = 0; y < h_; ++y) {
      std::uint32_t row = 0;
      for (int x = 0; x < w_; ++x) {
        row += pred(truth[static_cast<std::size_t>(y) * w_ + x]) ? 1u : 0u;
        sum_[(y + 1) * W + x + 1] = sum_[y * W + x + 1] + row;
      }
    }
  }
  bool any(int x, int y, int r) const {
    const std::size_t W = static_cast<std::size_t>(w_) + 1;
    const std::size_t x0 = std::max(x - r, 0), x1 = std::min(x + r, w_ - 1) + 1;
    const std::size_t y0 = std::max(y - r, 0), y1 = std::min(y + r, h_ - 1) + 1;
    return sum_[y1 * W + x1] - sum_[y0 * W + x1] - sum_[y1 * W + x0] + sum_[y0 * W + x0] != 0;
  }

 private:
  int w_, h_;
  std::vector<std::uint32_t> sum_;
};

RunStats run_camera(std::size_t index, int step, double cover_px) {
  sim::World world(sim::load_scenario(demo_scenario()));
  const sim::Scenario& sc = world.scenario();
  SimCamera cam(world, index);
  const int w = cam.width(), h = cam.height();
  const std::size_t n = static_cast<std::size_t>(w) * h;
  std::unique_ptr<DepthSegmenter> depth;
  std::unique_ptr<ColourSegmenter> colour;
  if (cam.depth())
    depth = std::make_unique<DepthSegmenter>(learn_depth(cam, sc.seed), DepthSegmentParams{});
  else
    colour = std::make_unique<ColourSegmenter>(learn_colour(cam, sc.seed), ColourSegmentParams{});
  const RobotRenderer renderer(world.cameras()[index], cover_px);

  std::vector<std::uint8_t> classes(n);
  std::vector<float> robot_range(n);
  const ImageView<std::uint8_t> view(w, h, classes);
  Near near_robot(w, h), near_object(w, h);
  RunStats s;
  s.camera = sc.cameras[index].id;
  const int total = static_cast<int>(sc.duration_s * cam.fps());
  for (int k = 0; k < total; k += step) {
    const double t = k / cam.fps();
    world.set_time(t);
    cam.render(world.scene(), sc.seed, static_cast<std::uint64_t>(k), t);
    const SegmentStats seg =
        depth ? depth->segment(cam.depth_frame(), view) : colour->segment(cam.bayer_frame(), view);
    EXPECT_TRUE(seg.ok);
    const RobotRenderStats rs = renderer.render(world.robot_geometry(), 0.0f, {w, h, robot_range});
    EXPECT_TRUE(rs.ok);
    const DepthFrame f = cam.depth_frame();
    const RobotClassifyStats cs =
        depth ? classify_robot_depth(view, {w, h, f.range_m}, {w, h, f.amplitude},
                                     {w, h, robot_range})
              : classify_robot_colour(view, {w, h, robot_range});
    EXPECT_TRUE(cs.ok);
    s.robot_class += cs.robot;

    const std::span<const std::uint16_t> truth = cam.truth();
    near_robot.build(truth, [](std::uint16_t id) { return id == sim::kTruthRobot; });
    near_object.build(truth, [](std::uint16_t id) { return id >= sim::kTruthFirstObject; });
    long unknown = 0, unknown_strict = 0, robot = 0, fringe_unknown = 0;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        const std::uint16_t id = truth[i];
        if (id == sim::kTruthRobot) {
          ++robot;
          s.robot_rendered += robot_range[i] < std::numeric_limits<float>::infinity();
          if (classes[i] == kForeground) {
            ++unknown_strict;
            if (near_object.any(x, y, 1))
              ++s.robot_unknown_mixed;
            else
              ++unknown;
          }
        } else if (id < sim::kTruthRobot && near_robot.any(x, y, 3) && !near_object.any(x, y, 3)) {
          ++s.fringe_pixels;
          fringe_unknown += classes[i] == kForeground;
        }
      }
    }
    ++s.frames;
    s.robot_pixels += robot;
    s.robot_unknown += unknown_strict;
    s.fringe_unknown += fringe_unknown;
    if (robot > 0) {
      ++s.frames_with_robot;
      s.frames_strict_ok += unknown_strict == 0;
      s.frames_ok += unknown == 0;
    }
    s.frames_fringe_clean += fringe_unknown == 0;
  }
  std::printf(
      "%s cover %.2f px: %d frames (%d with robot); truth-robot pixels %ld, rendered %.4f %%; "
      "frames without unknown robot pixels %d (%.2f %%), strict %d (%.2f %%); unknown robot "
      "pixels %ld (%ld next to an object); fringe unknown %ld of %ld (%.3f %%), clean frames "
      "%d (%.2f %%)\n",
      s.camera.c_str(), cover_px, s.frames, s.frames_with_robot, s.robot_pixels,
      100.0 * static_cast<double>(s.robot_rendered) / static_cast<double>(s.robot_pixels),
      s.frames_ok, 100.0 * s.frames_ok / std::max(s.frames_with_robot, 1), s.frames_strict_ok,
      100.0 * s.frames_strict_ok / std::max(s.frames_with_robot, 1), s.robot_unknown,
      s.robot_unknown_mixed, s.fringe_unknown, s.fringe_pixels,
      100.0 * static_cast<double>(s.fringe_unknown) /
          static_cast<double>(std::max(s.fringe_pixels, 1L)),
      s.frames_fringe_clean, 100.0 * s.frames_fringe_clean / std::max(s.frames, 1));
  return s;
}

// fringe_per: the segmentation's own false-foreground bound on far background
// (test_segment_sim.cpp: 1/1000 depth, 1/10000 colour); the robot must add no fringe beyond it.
void expect_target(const RunStats& s, int min_frames, long fringe_per) {
  ASSERT_GE(s.frames_with_robot, min_frames) << s.camera;  // not vacuous
  EXPECT_EQ(s.robot_rendered, s.robot_pixels) << s.camera << ": a truth-robot pixel not rendered";
  // The target: >= 99 % of frames.
  EXPECT_GE(100 * s.frames_ok, 99 * s.frames_with_robot) << s.camera;
  EXPECT_GT(s.robot_class, 0);
  EXPECT_LT(s.fringe_unknown * fringe_per, s.fringe_pixels) << s.camera << ": unknown fringe";
}

// The segmentation's default morphology (closing), as the tests above segment.
double depth_cover() {
  return recommended_cover_px(cam::SensorType::kPmd, DepthSegmentParams{}.morphology);
}
double colour_cover() {
  return recommended_cover_px(cam::SensorType::kColour, ColourSegmentParams{}.morphology);
}

TEST(RobotRenderSim, DepthPmd1RobotPixelsAreNotUnknown) {
  const RunStats s = run_camera(0, kDepthStep, depth_cover());
  expect_target(s, 150 / kDepthStep, 1000);
}

TEST(RobotRenderSim, DepthPmd2RobotPixelsAreNotUnknown) {
  const RunStats s = run_camera(1, kDepthStep, depth_cover());
  expect_target(s, 150 / kDepthStep, 1000);
}

TEST(RobotRenderSim, ColourCol1RobotPixelsAreNotUnknown) {
  const RunStats s = run_camera(2, kColourStep, colour_cover());
  expect_target(s, 500 / kColourStep, 10000);
}

TEST(RobotRenderSim, ColourCol2RobotPixelsAreNotUnknown) {
  const RunStats s = run_camera(3, kColourStep, colour_cover());
  expect_target(s, 500 / kColourStep, 10000);
}

TEST(RobotRenderSim, DISABLED_CoverSweep) {
  for (const std::size_t cam : {0u, 1u, 2u, 3u})
    for (const double cover : {0.0, kPixelHalfDiagonal, 1.5, 2.13, 2.5, 3.0, 3.55})
      run_camera(cam, cam < 2 ? kDepthStep : kColourStep, cover);
}

}  // namespace
}  // namespace vigil::pipeline::test
