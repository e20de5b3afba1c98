// The pipeline facade (camera_pipeline.hpp) on the simulated demo workcell: every level runs,
// its output decodes with the wire codec to what the pipeline produced, nothing is allocated
// per frame, and the level-5 distance never exceeds the true distance (ground truth of the
// simulator) in any frame of any camera.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "shared/pipeline/camera_pipeline.hpp"
#include "shared/pipeline/guarded_distance.hpp"
#include "shared/pipeline/level_payload.hpp"
#include "shared/pipeline/safety_distance.hpp"
#include "shared/robot/kinematic_model.hpp"
#include "shared/wire/payload.hpp"
#include "shared/wire/payload_objects.hpp"
#include "shared/wire/payload_status.hpp"
#include "sim_frames.hpp"
#include "tests/support/alloc_counter.hpp"

namespace vigil::pipeline {
namespace {

using test::SimCamera;

PipelineCapacity capacity_for(const SimCamera& cam) {
  PipelineCapacity c;
  c.max_objects = 32;
  c.max_unseen_objects = 32;
  c.max_pixels_per_object = cam.depth() ? 19200 : 65536;
  c.max_hull_vertices = 64;
  return c;
}

struct Rig {
  explicit Rig(std::size_t camera, int level = 5, std::span<const geo::Aabb> guards = {})
      : world(sim::load_scenario(test::demo_scenario())), cam(world, camera) {
    PipelineSettings s;
    s.level = level;
    pipe = std::make_unique<CameraPipeline>(world.cameras()[camera], world.robot_model(),
                                            world.scenario().monitored_volume, capacity_for(cam), s,
                                            guards);
    const sim::Scene empty;
    for (int k = 0; !pipe->learning_done(); ++k) {
      cam.render(empty, world.scenario().seed,
                 test::kTrainingFrameBase + static_cast<std::uint64_t>(k), k / cam.fps());
      if (cam.depth()) {
        pipe->learn(cam.depth_frame());
      } else {
        pipe->learn(cam.bayer_frame());
      }
    }
    pipe->finish_learning();
  }

  // Renders frame k at t = k / fps and processes it with the true robot state.
  const FrameResult& step(std::uint64_t k) {
    return render_and_process(world, cam, *pipe, world.scenario().seed, k, joints);
  }

  sim::World world;
  SimCamera cam;
  std::unique_ptr<CameraPipeline> pipe;
  RobotJoints joints;
};

wire::Limits limits_for(const SimCamera& cam) {
  wire::Limits l;
  l.max_width = static_cast<std::uint16_t>(cam.width());
  l.max_height = static_cast<std::uint16_t>(cam.height());
  l.max_objects = 200;
  l.max_points_per_object = 2 * 640 * 480;
  l.max_total_points = 2 * 640 * 480;
  return l;
}

// The level-5 distance is a lower bound of the true distance in every frame (principle 1: what
// the camera cannot see counts as occupied).
TEST(CameraPipeline, Level5DistanceNeverExceedsTruthOnTheDemo) {
  for (std::size_t c = 0; c < 4; ++c) {
    Rig rig(c, 5);
    const double fps = rig.cam.fps();
    int finite = 0;
    double max_ratio = 0.0;
    for (std::uint64_t k = 0; k < static_cast<std::uint64_t>(20 * fps); k += (c < 2 ? 10 : 30)) {
      const FrameResult& r = rig.step(k);
      ASSERT_TRUE(r.ok);
      ASSERT_EQ(r.level, 5);
      const double truth = rig.world.truth().min_distance_m;
      const double d = r.distance.distance;
      ASSERT_LE(d, truth + 1e-6) << "camera " << c << " frame " << k << " t "
                                 << static_cast<double>(k) / fps;
      if (std::isfinite(d)) {
        ++finite;
        if (truth > 0) max_ratio = std::max(max_ratio, d / truth);
      }
    }
    EXPECT_GT(finite, 0) << "camera " << c;
    std::printf("camera %zu: level-5 distance / true distance at most %.3f\n", c, max_ratio);
  }
}

// Guarded volumes at level 5 (guarded_distance.hpp), as the gateway's fusion counts them: a
// pedestal round the base of the demo robot (the person and the box stay outside it). Same
// frames with and without it: never smaller, never above the simulator's truth, the closest
// point never inside the guard, larger in some frames, and no heap per frame.
TEST(CameraPipeline, Level5LeavesOutTheGuardedVolumes) {
  const geo::Aabb guard[] = {geo::Aabb{{-0.8, -0.8, 0.0}, {0.8, 0.8, 0.5}}};
  int frames = 0, larger = 0;
  for (std::size_t c : {std::size_t{0}, std::size_t{1}, std::size_t{2}}) {
    Rig open(c, 5);
    Rig guarded(c, 5, guard);
    const double fps = open.cam.fps();
    long long allocations = 0;
    for (std::uint64_t k = 0; k < static_cast<std::uint64_t>(20 * fps); k += (c < 2 ? 10 : 30)) {
      const double d_open = open.step(k).distance.distance;
      const FrameResult* rp = nullptr;
      {
        const vigil::test::AllocationScope scope;
        rp = &guarded.step(k);
        allocations += scope.count();
      }
      const FrameResult& r = *rp;
      ASSERT_TRUE(r.ok);
      const wire::MinimumDistance& d = r.distance;
      const double truth = guarded.world.truth().min_distance_m;
      ++frames;
      EXPECT_GE(d.distance, d_open) << "camera " << c << " frame " << k;
      EXPECT_LE(d.distance, truth + 1e-6) << "camera " << c << " frame " << k;
      EXPECT_GE(d.detected_distance, d.distance);
      if (std::isfinite(d.distance)) {
        const geo::Vec3 p(d.object_point.x, d.object_point.y, d.object_point.z);
        const double depth = std::min({p.x() - guard[0].min.x(), guard[0].max.x() - p.x(),
                                       p.y() - guard[0].min.y(), guard[0].max.y() - p.y(),
                                       p.z() - guard[0].min.z(), guard[0].max.z() - p.z()});
        EXPECT_LE(depth, 1e-3) << "camera " << c << " frame " << k << ": closest point inside";
      }
      larger += d.distance > d_open + 0.01;
      // The closest detected object against a plain loop over the frame's detected hulls, each
      // whole or, where it meets the guard, by its part outside it (the pipeline masks and
      // prunes; this does not).
      robot::LinkPoses poses;
      robot::RobotGeometry geom;
      ASSERT_TRUE(robot::forward_kinematics(guarded.world.robot_model(),
                                            guarded.world.joint_state(), poses));
      ASSERT_TRUE(robot::world_geometry(guarded.world.robot_model(), poses, geom));
      SafetyZone zone;
      ASSERT_TRUE(build_safety_zone(geom, 0.0, zone));
      GuardedDistance oracle(guarded.world.scenario().monitored_volume, guard, 256);
      const Occupancy& occ = guarded.pipe->occupancy();
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < occ.hulls.size(); ++i) {
        if (occ.kinds[i] != wire::ObjectKind::kDetected || occ.hulls[i]->empty()) continue;
        const ZoneDistance one = minimum_distance(zone, std::span(&occ.hulls[i], 1));
        const GuardedDistance::Result& g = oracle.distance(zone, *occ.hulls[i], one);
        if (g.outcome != GuardedDistance::Outcome::kInside) best = std::min(best, g.zd.distance);
      }
      if (std::isfinite(best)) {
        EXPECT_NEAR(d.detected_distance, best, 1e-4) << "camera " << c << " frame " << k;
      } else {
        EXPECT_NE(d.flags & wire::distance_flag::kNoDetectedObject, 0) << "camera " << c;
      }
    }
    EXPECT_EQ(allocations, 0) << "camera " << c;
  }
  std::printf("level 5 with a guarded base: larger by > 1 cm in %d of %d frames\n", larger, frames);
  EXPECT_GT(larger, 0) << "the guard never mattered: the test proves little";
}

// The closest detected object (for the gateway's plausibility check) in every frame: the
// brute-force minimum over the frame's kDetected hulls, each measured alone; equal to the overall
// distance when a detected object is closest, never below it.
TEST(CameraPipeline, Level5ReportsTheClosestDetectedObjectApart) {
  int unseen_closest = 0, frames = 0;
  double gap_sum = 0.0;
  for (std::size_t c = 0; c < 4; ++c) {
    Rig rig(c, 5);
    const double fps = rig.cam.fps();
    for (std::uint64_t k = 0; k < static_cast<std::uint64_t>(20 * fps); k += (c < 2 ? 20 : 60)) {
      const FrameResult& r = rig.step(k);
      ASSERT_TRUE(r.ok);
      const wire::MinimumDistance& d = r.distance;
      ++frames;
      // The oracle: the zone at the true robot state, each detected hull on its own.
      robot::LinkPoses poses;
      robot::RobotGeometry g;
      const auto q = rig.world.joint_state();
      ASSERT_TRUE(robot::forward_kinematics(rig.world.robot_model(), q, poses));
      ASSERT_TRUE(robot::world_geometry(rig.world.robot_model(), poses, g));
      SafetyZone zone;
      ASSERT_TRUE(build_safety_zone(g, 0.0, zone));
      const Occupancy& occ = rig.pipe->occupancy();
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < occ.hulls.size(); ++i) {
        if (occ.kinds[i] != wire::ObjectKind::kDetected || occ.hulls[i]->empty()) continue;
        const ZoneDistance one = minimum_distance(zone, std::span(&occ.hulls[i], 1));
        ASSERT_TRUE(one.valid);
        best = std::min(best, one.distance);
      }
      const bool none = (d.flags & wire::distance_flag::kNoDetectedObject) != 0;
      EXPECT_EQ(none, !std::isfinite(best)) << "camera " << c << " frame " << k;
      EXPECT_GE(d.detected_distance, d.distance);
      if (std::isfinite(best)) {
        EXPECT_NEAR(d.detected_distance, best, 1e-4) << "camera " << c << " frame " << k;
        EXPECT_LE(static_cast<double>(d.detected_distance), best + 1e-6);  // rounded down
      }
      if ((d.flags & wire::distance_flag::kUnseenSpaceClosest) == 0) {
        EXPECT_EQ(d.detected_distance, d.distance);
        EXPECT_EQ(d.detected_point, d.object_point);
      } else {
        ++unseen_closest;
        if (!none) gap_sum += d.detected_distance - d.distance;
      }
    }
  }
  std::printf(
      "level 5: unseen space closest in %d of %d frames; detected object then %.3f m "
      "farther on average\n",
      unseen_closest, frames, unseen_closest > 0 ? gap_sum / unseen_closest : 0.0);
}

TEST(CameraPipeline, EveryLevelEncodesAndDecodesToItsResult) {
  for (std::size_t c : {std::size_t{0}, std::size_t{2}}) {
    Rig rig(c, 0);
    LevelEncoder enc(rig.cam.width(), rig.cam.height());
    std::vector<std::byte> out(max_payload(rig.world.cameras()[c].type, rig.cam.width(),
                                           rig.cam.height(), capacity_for(rig.cam)));
    const wire::Limits limits = limits_for(rig.cam);
    for (int level = 0; level <= 5; ++level) {
      PipelineSettings s = rig.pipe->settings();
      s.level = level;
      ASSERT_TRUE(rig.pipe->configure(s));
      const FrameResult& r = rig.step(110);
      ASSERT_TRUE(r.ok);
      ASSERT_EQ(r.level, level);
      const auto e = rig.cam.depth()
                         ? enc.encode(r, rig.cam.depth_frame(), out)
                         : enc.encode(r, rig.cam.bayer_frame(), wire::BayerPattern::kRggb, out);
      ASSERT_TRUE(e.ok()) << "camera " << c << " level " << level;
      EXPECT_EQ(static_cast<int>(e.value.type), level);
      const std::span<const std::byte> payload(out.data(), e.value.size);
      EXPECT_EQ(wire::validate_payload(e.value.type, payload, limits), wire::Error::kOk);
      EXPECT_LE(e.value.size, max_level_payload(rig.world.cameras()[c].type, rig.cam.width(),
                                                rig.cam.height(), capacity_for(rig.cam), level));
      if (level == 2) {
        wire::ObjectPixelsInfo info;
        std::vector<wire::ObjectEntry> objects(200);
        std::vector<wire::PixelSample> pixels(r.pixels.size());
        ASSERT_EQ(wire::decode_object_pixels(payload, limits, info, objects, pixels),
                  wire::Error::kOk);
        EXPECT_EQ(info.object_count, r.objects.size());
        EXPECT_TRUE(std::equal(r.pixels.begin(), r.pixels.end(), pixels.begin()));
        EXPECT_GT(r.objects.size(), 0u);
      }
      if (level == 4) {
        wire::ObjectPointsInfo info;
        std::vector<wire::ObjectEntry> objects(200);
        std::vector<wire::Point3f> v(r.hull_vertices.size());
        ASSERT_EQ(wire::decode_hull_vertices(payload, limits, info, objects, v), wire::Error::kOk);
        EXPECT_TRUE(std::equal(r.hull_vertices.begin(), r.hull_vertices.end(), v.begin()));
        EXPECT_EQ(r.hulls.size(), r.objects.size());
      }
      if (level == 5) {
        wire::MinimumDistance d;
        ASSERT_EQ(wire::decode_minimum_distance(payload, d), wire::Error::kOk);
        EXPECT_EQ(d, r.distance);
      }
    }
  }
}

TEST(CameraPipeline, NoHeapPerFrameAtAnyLevel) {
  for (std::size_t c : {std::size_t{0}, std::size_t{3}}) {
    Rig rig(c, 0);
    for (int level = 0; level <= 5; ++level) {
      PipelineSettings s = rig.pipe->settings();
      s.level = level;
      s.depth_k_sigma = 3.0f + static_cast<float>(level) * 0.1f;
      const vigil::test::AllocationScope scope;
      ASSERT_TRUE(rig.pipe->configure(s));
      for (std::uint64_t k = 100; k < 106; ++k)
        ASSERT_TRUE(rig.step(k).ok);
      EXPECT_EQ(scope.count(), 0) << "camera " << c << " level " << level;
    }
  }
}

TEST(CameraPipeline, StaleOrMissingRobotStateReportsZero) {
  Rig rig(1, 5);
  rig.step(50);
  FrameMeta meta;
  meta.capture_ns = 5'000'000'000;
  const FrameResult& none = rig.pipe->process(rig.cam.depth_frame(), meta, nullptr);
  EXPECT_EQ(none.distance.distance, 0.0f);
  EXPECT_NE(none.info.flags & wire::frame_flag::kRobotStateStale, 0);
  RobotJoints old = rig.joints;
  old.measured_ns = 1'000'000'000;  // 4 s before capture
  const FrameResult& stale = rig.pipe->process(rig.cam.depth_frame(), meta, &old);
  EXPECT_EQ(stale.distance.distance, 0.0f);
  EXPECT_EQ(rig.pipe->counters().stale_robot_frames, 2u);
}

TEST(CameraPipeline, CorruptFrameIsAllUnseen) {
  Rig rig(0, 5);
  rig.step(10);
  FrameMeta meta;
  meta.capture_ns = rig.joints.measured_ns;
  meta.corrupt = true;
  const FrameResult& r = rig.pipe->process(rig.cam.depth_frame(), meta, &rig.joints);
  ASSERT_TRUE(r.ok);
  EXPECT_NE(r.info.flags & wire::frame_flag::kDegraded, 0);
  // The whole image is unseen: the robot is inside this camera's view, so the distance is 0.
  EXPECT_EQ(r.distance.distance, 0.0f);
  EXPECT_EQ(rig.pipe->counters().corrupt_frames, 1u);
}

TEST(CameraPipeline, RejectsBadSettingsAndConstruction) {
  Rig rig(0, 3);
  PipelineSettings s = rig.pipe->settings();
  s.level = 6;
  EXPECT_FALSE(rig.pipe->configure(s));
  s.level = 2;
  s.depth_k_sigma = -1.0f;
  EXPECT_FALSE(rig.pipe->configure(s));
  EXPECT_EQ(rig.pipe->settings().level, 3);
  PipelineCapacity bad;
  bad.max_hull_vertices = 3;
  EXPECT_THROW(CameraPipeline(rig.world.cameras()[0], rig.world.robot_model(),
                              rig.world.scenario().monitored_volume, bad, PipelineSettings{}),
               std::invalid_argument);
  EXPECT_THROW(CameraPipeline(rig.world.cameras()[0], rig.world.robot_model(), geo::Aabb{},
                              PipelineCapacity{}, PipelineSettings{}),
               std::invalid_argument);
}

}  // namespace
}  // namespace vigil::pipeline
