// A.c lift, A.d cone hulls (camera and gateway paths, with and without lens distortion), the
// per-object summaries and pixel lists, the unseen mask and the unseen-space test allocate
// nothing per frame, on
// simulator frames with small capacities so that the overflow paths (truncated pixel lists
// reduced to silhouettes, box silhouettes) run too. Start-up (tables, builders) may allocate.
// The counter itself is defined in test_allocations.cpp (one definition per executable).
#include <gtest/gtest.h>

#include <vector>

#include "shared/pipeline/cone_hull.hpp"
#include "shared/pipeline/lift.hpp"
#include "shared/pipeline/object_summary.hpp"
#include "shared/pipeline/unseen_mask.hpp"
#include "shared/pipeline/unseen_space.hpp"
#include "tests/shared/pipeline/sim_frames.hpp"
#include "tests/support/alloc_counter.hpp"

namespace vigil::pipeline::test {
namespace {

TEST(Allocations, LiftConesAndSummariesPerFrameAllocateNothing) {
  sim::World world(sim::load_scenario(demo_scenario()));
  const std::uint64_t seed = world.scenario().seed;
  const geo::Aabb& box = world.scenario().monitored_volume;
  SimCamera cam(world, 0);
  ASSERT_TRUE(cam.depth());
  const cam::CameraModel& model = world.cameras()[0];
  cam::CameraModel bent = model;  // the same pixels through a distorted lens
  bent.intrinsics.k1 = -0.2;
  bent.intrinsics.p1 = 0.001;
  DepthLearnParams lp;
  lp.frames = 16;
  DepthSegmenter seg(learn_depth(cam, seed, lp), DepthSegmentParams{});
  constexpr int kMaxCorners = 12;
  constexpr int kMaxPixels = 300;
  Labeller labeller({cam.width(), cam.height(), 8, kMaxPixels, kMaxCorners});
  const RayTable rays(model, box);
  ConeHullBuilder cones(model, box, kMaxCorners);
  ConeHullBuilder bent_cones(bent, box, kMaxCorners);
  const UnseenSpace unseen(model, box);
  std::vector<std::uint8_t> classes(static_cast<std::size_t>(cam.width()) * cam.height());
  std::vector<std::uint8_t> unseen_pixels(classes.size());
  const ImageView<std::uint8_t> view(cam.width(), cam.height(), classes);
  const ImageView<std::uint8_t> unseen_view(cam.width(), cam.height(), unseen_pixels);
  std::vector<wire::PixelSample> samples(kMaxPixels);
  std::vector<wire::Point3f> points(2 * kMaxPixels);
  std::vector<wire::Point3f> vertices(cone_vertex_capacity(kMaxCorners));
  geo::FixedPolytope<cone_vertex_capacity(kMaxCorners), cone_plane_capacity(kMaxCorners)> a, b;

  long long allocations = 0;
  int objects = 0, reduced = 0, boxes = 0, unseen_hits = 0;
  for (int k = 0; k < 20; ++k) {
    const double t = 1.0 * k;
    world.set_time(t);
    cam.render(world.scene(), seed, static_cast<std::uint64_t>(k), t);
    const vigil::test::AllocationScope scope;
    ASSERT_TRUE(seg.segment(cam.depth_frame(), view).ok);
    const LabellingResult& labels = labeller.label(view);
    unseen_mask(view, unseen_view);
    const ImageView<const float> range(cam.width(), cam.height(), cam.range());
    for (const Component& c : labels.components) {
      const ObjectSummary sum = summarize(c, range);
      const PixelListResult pl = object_pixel_samples(c, sum, range, samples);
      const std::span<const wire::PixelSample> list(samples.data(), pl.count);
      const LiftStats ls = lift_object(rays, wire::ObjectKind::kDetected, list, points);
      const double start = cone_start_range(sum.min_range_m, 0.05);
      const ConeResult r = cones.build(c.silhouette, start, a);
      cones.build_from_pixels(list, true, 0.05, b);
      cones.build_from_points(std::span(points).first(ls.points), true, 0.05, b);
      bent_cones.build(c.silhouette, start, b);
      bent_cones.build_from_pixels(list, true, 0.05, b);
      write_vertices(a, vertices);
      unseen_hits += unseen.contains(a.vertices()[0]) ? 1 : 0;
      ++objects;
      reduced += pl.reduced ? 1 : 0;
      boxes += c.silhouette_is_box ? 1 : 0;
      EXPECT_TRUE(r.ok() && ls.ok);
    }
    allocations += scope.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(objects, 20);  // the paths were exercised, overflow included
  EXPECT_GT(reduced, 0);
  EXPECT_GT(boxes, 0);
  std::printf("%d objects, %d reduced pixel lists, %d box silhouettes, %d near vertices unseen\n",
              objects, reduced, boxes, unseen_hits);
}

}  // namespace
}  // namespace vigil::pipeline::test
