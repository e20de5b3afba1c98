// B.a and C.a/C.b per frame allocate nothing: robot rendering and classification of simulator
// frames of both camera types (the demo robot moving), the safety zone and the minimum distance
// to a set of polytopes including more than one sort chunk, unseen pieces and bad input. The
// counter is defined once for the module's test executable (test_allocations.cpp).
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "shared/pipeline/robot_render.hpp"
#include "shared/pipeline/safety_distance.hpp"
#include "tests/shared/pipeline/sim_frames.hpp"
#include "tests/support/alloc_counter.hpp"

namespace vigil::pipeline::test {
namespace {

void render_and_classify(std::size_t index, int frames) {
  sim::World world(sim::load_scenario(demo_scenario()));
  const std::uint64_t seed = world.scenario().seed;
  SimCamera cam(world, index);
  const int w = cam.width(), h = cam.height();
  const std::size_t n = static_cast<std::size_t>(w) * h;
  const RobotRenderer renderer(world.cameras()[index],
                               cam.depth() ? recommended_cover_px(cam::SensorType::kPmd, {})
                                           : recommended_cover_px(cam::SensorType::kColour, {}));
  std::vector<std::uint8_t> classes(n);
  std::vector<float> robot_range(n);
  std::vector<std::uint16_t> primitive(n);
  const ImageView<std::uint8_t> view(w, h, classes);
  long long allocations = 0;
  std::uint64_t robot = 0;
  for (int k = 0; k < frames; ++k) {
    const double t = 20.0 * k / frames;
    world.set_time(t);
    cam.render(world.scene(), seed, static_cast<std::uint64_t>(k), t);
    // Every pixel foreground or invalid: classification touches every branch.
    for (std::size_t i = 0; i < n; ++i)
      classes[i] = i % 3 == 0 ? kInvalid : kForeground;
    const DepthFrame f = cam.depth_frame();
    const vigil::test::AllocationScope scope;
    const RobotRenderStats rs =
        renderer.render(world.robot_geometry(), 0.02f, {w, h, robot_range}, {w, h, primitive});
    const RobotClassifyStats cs =
        cam.depth() ? classify_robot_depth(view, {w, h, f.range_m}, {w, h, f.amplitude},
                                           {w, h, robot_range})
                    : classify_robot_colour(view, {w, h, robot_range});
    allocations += scope.count();
    ASSERT_TRUE(rs.ok && cs.ok);
    robot += cs.robot;
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(robot, 0u);  // the path was exercised
}

TEST(Allocations, RobotRenderAndClassifyDepthAllocateNothing) {
  render_and_classify(0, 8);
}

TEST(Allocations, RobotRenderAndClassifyColourAllocateNothing) {
  render_and_classify(2, 3);
}

TEST(Allocations, SafetyZoneAndMinimumDistanceAllocateNothing) {
  sim::World world(sim::load_scenario(demo_scenario()));
  using Hull = geo::FixedPolytope<16, 32>;
  constexpr int kObjects = 150;  // more than one sort chunk
  std::vector<std::unique_ptr<Hull>> hulls;
  std::vector<const geo::Polytope*> objects;
  std::vector<wire::ObjectKind> kinds;
  for (int i = 0; i < kObjects; ++i) {
    auto h = std::make_unique<Hull>();
    const double a = 0.05 * i;
    const geo::Vec3 c(1.8 * std::cos(a), 1.8 * std::sin(a), 0.02 * (i % 100));
    h->set_aabb({c - geo::Vec3::Constant(0.1), c + geo::Vec3::Constant(0.1)});
    objects.push_back(h.get());
    hulls.push_back(std::move(h));
    kinds.push_back(i % 4 == 0 ? wire::ObjectKind::kUnseen : wire::ObjectKind::kDetected);
  }
  const std::vector<const geo::Polytope*> with_null{objects[0], nullptr};
  SafetyZone zone;
  long long allocations = 0;
  int evaluated = 0;
  for (int k = 0; k < 10; ++k) {
    world.set_time(2.0 * k);
    const vigil::test::AllocationScope scope;
    const bool built = build_safety_zone(world.robot_geometry(), 0.05, zone);
    const ZoneDistance d = minimum_distance(zone, objects, kinds);
    const ZoneDistance bad = minimum_distance(zone, with_null);
    allocations += scope.count();
    ASSERT_TRUE(built && d.valid && !bad.valid);
    EXPECT_LT(d.distance, 3.0);
    evaluated += d.pairs_evaluated;
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(evaluated, 10);
}

}  // namespace
}  // namespace vigil::pipeline::test
