// B.a at the robot's outline, as the gateway's fusion depends on it (gateway/fusion/FUSION.md,
// principle 2): invalid depth inside the rendered robot is the robot's (kRobot), invalid depth
// elsewhere stays unseen and its one-pixel ring does not enter the robot's pixels; and on the
// simulated demo a person measurably in front of the robot is never suppressed as robot (the
// simulator's noise-free range is the oracle for "in front").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <vector>

#include "shared/pipeline/camera_pipeline.hpp"
#include "shared/pipeline/robot_render.hpp"
#include "shared/pipeline/unseen_mask.hpp"
#include "tests/shared/pipeline/sim_frames.hpp"

namespace vigil::pipeline::test {
namespace {

constexpr float kInfF = std::numeric_limits<float>::infinity();

TEST(RobotFringe, InvalidInsideTheRobotIsRobotElsewhereUnseen) {
  // One row of 10: the robot rendered at 2 m on pixels 2..6.
  //   0: invalid, far from the robot -> unseen (and its neighbour 1 by the ring)
  //   3: invalid inside the robot    -> robot, not unseen
  //   5: foreground behind the robot -> robot
  //   8: invalid beside the robot    -> unseen, and by the ring its neighbours 7 and 9
  //   6: rendered but background      -> stays background (B.a relabels only what it explains)
  const int w = 10, h = 1;
  std::vector<std::uint8_t> classes{kInvalid,    kBackground, kBackground, kInvalid, kBackground,
                                    kForeground, kBackground, kBackground, kInvalid, kBackground};
  const std::vector<float> range{0.0f, 5.0f, 5.0f, 0.0f, 5.0f, 2.5f, 5.0f, 5.0f, 0.0f, 5.0f};
  const std::vector<float> robot{kInfF, kInfF, 2.0f, 2.0f, 2.0f, 2.0f, 2.0f, kInfF, kInfF, kInfF};
  const RobotClassifyStats st =
      classify_robot_depth({w, h, classes}, {w, h, range}, {}, {w, h, robot});
  ASSERT_TRUE(st.ok);
  EXPECT_EQ(classes[3], kRobot);
  EXPECT_EQ(classes[5], kRobot);
  EXPECT_EQ(classes[0], kInvalid);
  EXPECT_EQ(classes[8], kInvalid);
  EXPECT_EQ(st.robot_invalid, 1u);
  EXPECT_EQ(st.invalid, 2u);

  std::vector<std::uint8_t> mask(classes.size());
  const std::uint32_t n = unseen_mask(ImageView<const std::uint8_t>(w, h, classes), {w, h, mask});
  const std::vector<std::uint8_t> want{kForeground, kForeground, kBackground, kBackground,
                                       kBackground, kBackground, kBackground, kForeground,
                                       kForeground, kForeground};
  EXPECT_EQ(mask, want);
  EXPECT_EQ(n, 5u);

  // An invalid pixel right beside a robot pixel: the ring stops at the robot.
  classes = {kBackground, kInvalid, kRobot, kRobot, kBackground};
  mask.assign(classes.size(), 9);
  EXPECT_EQ(unseen_mask(ImageView<const std::uint8_t>(5, 1, classes), {5, 1, mask}), 2u);
  const std::vector<std::uint8_t> want2{kForeground, kForeground, kBackground, kBackground,
                                        kBackground};
  EXPECT_EQ(mask, want2);
}

// On the demo's second pmd camera the person walks between the camera and the robot. Every pixel
// that sees the person (its whole 3x3 neighbourhood is the person, so the footprint is the
// person's) at a true range more than 20 cm in front of the rendered robot is not suppressed: it
// stays a foreground pixel of a detected object. Also: such pixels exist (the test can fail).
TEST(RobotFringe, PersonInFrontOfTheRobotStaysDetectedOnTheDemo) {
  sim::World world(sim::load_scenario(demo_scenario()));
  const sim::Scenario& sc = world.scenario();
  std::size_t index = world.cameras().size();
  int pmds = 0;
  for (std::size_t c = 0; c < world.cameras().size() && pmds < 2; ++c) {
    if (world.cameras()[c].type == cam::SensorType::kPmd && ++pmds == 2) index = c;
  }
  ASSERT_LT(index, world.cameras().size());
  SimCamera cam(world, index);
  cam.enable_ideal(world);
  PipelineCapacity cap;
  cap.max_objects = 32;
  cap.max_unseen_objects = 32;
  cap.max_pixels_per_object = 19200;
  cap.max_hull_vertices = 64;
  PipelineSettings settings;
  settings.level = 5;
  CameraPipeline pipe(world.cameras()[index], world.robot_model(), sc.monitored_volume, cap,
                      settings);
  const sim::Scene empty;
  for (int k = 0; !pipe.learning_done(); ++k) {
    cam.render(empty, sc.seed, kTrainingFrameBase + static_cast<std::uint64_t>(k), k / cam.fps());
    pipe.learn(cam.depth_frame());
  }
  pipe.finish_learning();
  const cam::CameraModel& model = world.cameras()[index];
  const RobotRenderer renderer(model, recommended_cover_px(model.type, MorphologyOptions{}));
  const int w = cam.width(), h = cam.height();
  std::vector<float> rr(static_cast<std::size_t>(w) * h);
  long in_front = 0, suppressed = 0;
  for (int i = 0; i < 40; ++i) {
    const double t = 0.25 + 0.5 * i;
    world.set_time(t);
    const auto k = static_cast<std::uint64_t>(std::llround(t * cam.fps()));
    cam.render(world.scene(), sc.seed, k, t);
    RobotJoints j;
    j.sequence = static_cast<std::uint32_t>(k);
    j.measured_ns = static_cast<std::uint64_t>(std::llround(t * 1e9));
    j.dof = world.robot_model().dof;
    const auto q = world.joint_state();
    std::copy(q.begin(), q.end(), j.q.begin());
    FrameMeta meta;
    meta.frame_number = static_cast<std::uint32_t>(k);
    meta.capture_ns = j.measured_ns;
    const FrameResult& r = pipe.process(cam.depth_frame(), meta, &j);
    ASSERT_TRUE(r.ok);
    ASSERT_EQ(r.classes.size(), rr.size());
    renderer.render(world.robot_geometry(), 0.0f, {w, h, rr});
    bool detected = false;
    for (const wire::ObjectKind kind : pipe.occupancy().kinds)
      detected = detected || kind == wire::ObjectKind::kDetected;
    const auto truth = cam.truth();
    const auto ideal = cam.ideal_range();
    for (int y = 1; y + 1 < h; ++y) {
      for (int x = 1; x + 1 < w; ++x) {
        const std::size_t p = static_cast<std::size_t>(y) * w + x;
        bool person = true;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx)
            person = person &&
                     truth[p + static_cast<std::size_t>(dy * w + dx)] >= sim::kTruthFirstObject;
        if (!person || !(rr[p] < kInfF) || !(ideal[p] < rr[p] - 0.2f)) continue;
        if (r.classes.pixels[p] == kBackground || r.classes.pixels[p] == kInvalid) continue;
        ++in_front;
        suppressed += r.classes.pixels[p] == kRobot;
        EXPECT_EQ(r.classes.pixels[p], kForeground) << "t " << t << " pixel " << x << "," << y;
        EXPECT_TRUE(detected) << "t " << t;
      }
    }
  }
  std::printf("person pixels in front of the robot: %ld, suppressed %ld\n", in_front, suppressed);
  EXPECT_GT(in_front, 1000);
  EXPECT_EQ(suppressed, 0);
}

// B.a calls a depth pixel robot when its range is within the noise tolerance (max(3 cm, 5 sigma))
// in front of the rendered robot: for a grey ball 3 m away that is 10-20 cm. The robot's shadow
// must then hold the ball: otherwise this camera has it in no piece at all, and the fusion's
// intersection drops it. A 6 cm ball on the ray of the robot's nearest pixel (the demo cell, the
// robot standing at its first pose, no other object), 10, 15 and 25 cm in front of the rendered
// surface; the simulator's noise-free range gives the ball's true surface points. While the
// shadow started at the rendered robot surface, 82 and 74 of them (pmd1, 10 and 15 cm) and 34 and
// 33 (pmd2, 15 and 25 cm) were in no piece.
// Release: three distances, 10 frames each; elsewhere (the simulator is 10-30x slower in Debug
// and under qemu) the middle one, 3 frames.
#if defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__) && !defined(__aarch64__)
constexpr double kGaps[] = {0.10, 0.15, 0.25};
constexpr int kBallFrames = 10;
constexpr long kMinBallRobotPixels = 300;
#else
constexpr double kGaps[] = {0.15};
constexpr int kBallFrames = 3;
constexpr long kMinBallRobotPixels = 40;
#endif

TEST(RobotFringe, AnObjectJustInFrontOfTheRobotLiesInTheShadow) {
  sim::Scenario base = sim::load_scenario(demo_scenario());
  base.objects.clear();
  base.robot.trajectory.resize(1);
  long robot_pixels = 0, outside = 0, cases = 0;
  for (std::size_t index = 0; index < base.cameras.size(); ++index) {
    if (base.cameras[index].type != cam::SensorType::kPmd) continue;
    for (const double gap : kGaps) {
      const sim::World empty_world(base);
      const cam::CameraModel& model = empty_world.cameras()[index];
      const RobotRenderer grown(model, recommended_cover_px(model.type, MorphologyOptions{}));
      const int w = model.intrinsics.width, h = model.intrinsics.height;
      std::vector<float> rr(static_cast<std::size_t>(w) * h);
      ASSERT_TRUE(grown.render(empty_world.robot_geometry(), 0.0f, {w, h, rr}).ok);
      const std::size_t nearest =
          static_cast<std::size_t>(std::min_element(rr.begin(), rr.end()) - rr.begin());
      ASSERT_TRUE(std::isfinite(rr[nearest]));
      constexpr double kRadius = 0.03;
      sim::Scenario sc = base;
      sim::ObjectSpec ball;
      ball.id = "ball";
      ball.shape = sim::ObjectShape::kSphere;
      ball.radius = kRadius;
      ball.path.push_back(
          {0.0, model.focal_point() + grown.rays()[nearest] * (rr[nearest] - gap + kRadius)});
      sc.objects.push_back(ball);
      sim::World world(sc);
      SimCamera cam(world, index);
      cam.enable_ideal(world);
      PipelineSettings settings;
      settings.level = 5;
      CameraPipeline pipe(model, world.robot_model(), sc.monitored_volume, PipelineCapacity{},
                          settings);
      const sim::Scene empty;
      for (int k = 0; !pipe.learning_done(); ++k) {
        cam.render(empty, sc.seed, kTrainingFrameBase + static_cast<std::uint64_t>(k), 0.0);
        pipe.learn(cam.depth_frame());
      }
      pipe.finish_learning();
      long case_robot = 0, case_outside = 0;
      for (int k = 0; k < kBallFrames; ++k) {
        RobotJoints j;
        const FrameResult& r = render_and_process(world, cam, pipe, sc.seed, k, j);
        ASSERT_TRUE(r.ok);
        const Occupancy& occ = pipe.occupancy();
        ASSERT_TRUE(occ.ok);
        const auto truth = cam.truth();
        const auto ideal = cam.ideal_range();
        for (std::size_t i = 0; i < rr.size(); ++i) {
          if (truth[i] < sim::kTruthFirstObject || r.classes.pixels[i] != kRobot) continue;
          ++case_robot;
          const geo::Vec3 p = model.focal_point() + grown.rays()[i] * static_cast<double>(ideal[i]);
          bool in = false;
          for (const geo::Polytope* piece : occ.hulls)
            in = in || piece->contains(p, 1e-6);
          case_outside += in ? 0 : 1;
        }
      }
      std::printf(
          "%s, ball %.2f m in front of the robot: %ld ball pixels called robot, %ld of "
          "their surface points in no piece\n",
          sc.cameras[index].id.c_str(), gap, case_robot, case_outside);
      robot_pixels += case_robot;
      outside += case_outside;
      ++cases;
    }
  }
  EXPECT_EQ(cases, 2 * static_cast<long>(std::size(kGaps)));
  // The tolerance does call the ball robot: the test can fail.
  EXPECT_GT(robot_pixels, kMinBallRobotPixels);
  EXPECT_EQ(outside, 0);
}

}  // namespace
}  // namespace vigil::pipeline::test
