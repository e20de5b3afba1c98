// Issue 3/4's safety gap, end to end on the camera: a flat box on the far floor of pmd1
// (tests/shared/pipeline/scenarios/blind_box.yaml) lies in pmd1's blind layer, so the
// segmentation does not see it. Judged against the simulator's ground truth (the box's geometry
// from the scenario, the true robot-object distance):
//  - without the blind-layer pieces (the occupancy before this fix: detected cones, unseen
//    regions, the outside pieces) most of the box's points lie in no hull: that part vanished
//    (checked, so that the case stays a real blind-layer case; the box's edges are detected). The
//    level-5 distance over those hulls is printed: on one PMD camera it is 0 anyway (outside pieces
//    reach the robot); the loss shows in the fused occupancy, where the other cameras' views remove
//    those pieces;
//  - with them (CameraPipeline's occupancy and level-5 distance now) every point of the box lies
//    in some hull and the reported distance never exceeds the truth.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "shared/pipeline/camera_pipeline.hpp"
#include "shared/pipeline/safety_distance.hpp"
#include "shared/pipeline/unseen_space.hpp"
#include "shared/robot/kinematic_model.hpp"
#include "tests/shared/pipeline/sim_frames.hpp"

namespace vigil::pipeline {
namespace {

TEST(BlindLayerSim, FlatBoxInPmd1BlindLayerIsOccupiedAndDistanceStaysBelowTruth) {
  sim::World world(sim::load_scenario(std::filesystem::path(VIGIL_SOURCE_DIR) /
                                      "tests/shared/pipeline/scenarios/blind_box.yaml"));
  const sim::Scenario& sc = world.scenario();
  test::SimCamera cam(world, 0);
  const cam::CameraModel& model = world.cameras()[0];
  PipelineCapacity cap;
  cap.max_pixels_per_object = 19200;
  cap.max_unseen_objects = 32;
  PipelineSettings settings;
  settings.level = 5;
  CameraPipeline pipe(model, world.robot_model(), sc.monitored_volume, cap, settings);
  const sim::Scene empty;
  for (int k = 0; !pipe.learning_done(); ++k) {
    cam.render(empty, sc.seed, test::kTrainingFrameBase + static_cast<std::uint64_t>(k), 0.0);
    pipe.learn(cam.depth_frame());
  }
  pipe.finish_learning();
  const std::size_t outside = UnseenSpace(model, sc.monitored_volume).pieces().size();

  // Points of the box (interior grid, the scenario's geometry: 0.5 x 0.5 x 0.03 at (-1.6,
  // -1.6, 0), bottom centre).
  std::vector<geo::Vec3> box_points;
  for (int i = 0; i <= 6; ++i)
    for (int j = 0; j <= 6; ++j)
      for (double z : {0.005, 0.015, 0.025})
        box_points.emplace_back(-1.84 + 0.08 * i, -1.84 + 0.08 * j, z);

  robot::LinkPoses poses;
  robot::RobotGeometry geometry;
  SafetyZone zone;
  RobotJoints joints;
  int frames = 0, fg_frames = 0, before_exceeds = 0;
  long lost_before = 0, points = 0;
  long box_pixels = 0, box_fg = 0;
  double worst_ratio = 0.0, before_ratio = 0.0;
  for (std::uint64_t k = 0; k < 200; k += 10) {
    const FrameResult& r = test::render_and_process(world, cam, pipe, sc.seed, k, joints);
    ASSERT_TRUE(r.ok);
    const Occupancy& occ = pipe.occupancy();
    ASSERT_TRUE(occ.ok);
    ++frames;
    const double truth = world.truth().min_distance_m;
    ASSERT_TRUE(std::isfinite(truth));
    // Segmentation: how much of the box pmd1 sees at all.
    long fg = 0;
    for (std::size_t i = 0; i < cam.truth().size(); ++i) {
      if (cam.truth()[i] < sim::kTruthFirstObject) continue;
      ++box_pixels;
      fg += r.classes.pixels[i] == kForeground;
    }
    box_fg += fg;
    fg_frames += fg > 0;
    // Before: the hulls without the blind-layer pieces.
    const std::size_t before_n = occ.outside_first + outside;
    ASSERT_LE(before_n, occ.hulls.size());
    for (const geo::Vec3& p : box_points) {
      bool in_before = false, in_after = false;
      for (std::size_t h = 0; h < occ.hulls.size(); ++h) {
        if (occ.kinds[h] == wire::ObjectKind::kRobot) continue;
        if (!occ.hulls[h]->contains(p, 1e-6)) continue;
        in_after = true;
        in_before = in_before || h < before_n;
      }
      EXPECT_TRUE(in_after) << "frame " << k << " point " << p.transpose();
      lost_before += !in_before;
      ++points;
    }
    ASSERT_TRUE(robot::forward_kinematics(
        world.robot_model(), std::span<const double>(joints.q.data(), joints.dof), poses));
    ASSERT_TRUE(robot::world_geometry(world.robot_model(), poses, geometry));
    ASSERT_TRUE(build_safety_zone(geometry, settings.safety_margin_m, zone));
    const ZoneDistance before =
        minimum_distance(zone, occ.hulls.first(before_n), occ.kinds.first(before_n));
    before_exceeds += before.distance > truth + 1e-6;
    before_ratio = std::max(before_ratio, before.distance / truth);
    const double d = r.distance.distance;
    ASSERT_LE(d, truth + 1e-6) << "frame " << k;
    worst_ratio = std::max(worst_ratio, d / truth);
  }
  std::printf(
      "blind box, pmd1: %d frames; box pixels foreground %ld of %ld (frames with any: %d); box "
      "points in no hull without the blind layer %ld of %ld, that distance above the truth in %d "
      "(up to %.2f x truth); with it, reported / true distance at most %.3f\n",
      frames, box_fg, box_pixels, fg_frames, lost_before, points, before_exceeds, before_ratio,
      worst_ratio);
  EXPECT_GT(box_pixels, 20 * frames);  // the box is in view
  // A real blind-layer case: most of the box vanished without the pieces.
  EXPECT_GT(lost_before * 2, points);
}

// The price on the demo (figures only; the lower bound is test_camera_pipeline.cpp's): the
// level-5 distance of each PMD camera with and without the blind-layer pieces, and where the
// closest point lies.
TEST(BlindLayerSim, DemoPriceOfTheBlindLayer) {
  for (std::size_t c = 0; c < 2; ++c) {
    sim::World world(sim::load_scenario(test::demo_scenario()));
    const sim::Scenario& sc = world.scenario();
    test::SimCamera cam(world, c);
    const cam::CameraModel& model = world.cameras()[c];
    PipelineCapacity cap;
    cap.max_pixels_per_object = 19200;
    cap.max_unseen_objects = 32;
    CameraPipeline pipe(model, world.robot_model(), sc.monitored_volume, cap, {});
    const sim::Scene empty;
    for (int k = 0; !pipe.learning_done(); ++k) {
      cam.render(empty, sc.seed, test::kTrainingFrameBase + static_cast<std::uint64_t>(k), 0.0);
      pipe.learn(cam.depth_frame());
    }
    pipe.finish_learning();
    const std::size_t outside = UnseenSpace(model, sc.monitored_volume).pieces().size();
    robot::LinkPoses poses;
    robot::RobotGeometry geometry;
    SafetyZone zone;
    RobotJoints joints;
    double sum_before = 0, sum_after = 0, max_z = 0;
    int frames = 0, blind_closest = 0;
    for (std::uint64_t k = 0; k < 200; k += 10) {
      const FrameResult& r = test::render_and_process(world, cam, pipe, sc.seed, k, joints);
      ASSERT_TRUE(r.ok);
      const Occupancy& occ = pipe.occupancy();
      ASSERT_TRUE(occ.ok);
      const double truth = world.truth().min_distance_m;
      if (!std::isfinite(truth) || truth <= 0) continue;
      ASSERT_TRUE(robot::forward_kinematics(
          world.robot_model(), std::span<const double>(joints.q.data(), joints.dof), poses));
      ASSERT_TRUE(robot::world_geometry(world.robot_model(), poses, geometry));
      ASSERT_TRUE(build_safety_zone(geometry, 0.0, zone));
      const std::size_t before_n = occ.outside_first + outside;
      const ZoneDistance before =
          minimum_distance(zone, occ.hulls.first(before_n), occ.kinds.first(before_n));
      const ZoneDistance after = minimum_distance(zone, occ.hulls, occ.kinds);
      ASSERT_LE(after.distance, truth + 1e-6);
      ++frames;
      sum_before += std::min(before.distance, truth) / truth;
      sum_after += after.distance / truth;
      if (after.object >= static_cast<int>(before_n)) {
        ++blind_closest;
        max_z = std::max(max_z, after.object_point.z());
      }
    }
    std::printf(
        "demo camera %zu: %d frames; level-5 reported / true distance mean %.3f without the "
        "blind layer, %.3f with it; closest object a blind-layer piece in %d frames (closest "
        "point at most %.2f m above the floor)\n",
        c, frames, sum_before / std::max(frames, 1), sum_after / std::max(frames, 1), blind_closest,
        max_z);
    EXPECT_GT(frames, 10);
  }
}

}  // namespace
}  // namespace vigil::pipeline
