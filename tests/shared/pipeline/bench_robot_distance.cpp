// B.a robot rendering + classification per frame on simulator frames of the demo workcell (pmd1:
// PMD 160x120; col1: colour 640x480), and C.b minimum distance of the demo robot's safety zone
// (8 primitives at 20 configurations, margin 5 cm) to 7 polytopes (4 object cones of 16
// vertices as A.d builds them, 3 unseen slabs) against a reference in the same run: the minimum
// of fcl::distance over every pair (libccd solver with the tight tolerance the geometry oracle
// uses, nearest points wanted), and our GJK over every pair without pruning. Medians over
// repetitions, allocations per call, and the ratios are printed at the end.
#define VIGIL_DEFINE_ALLOC_COUNTER  // own executable: the only definition
// GCC 12 cannot see that the counter's operator new/delete pair malloc with free.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#include "tests/support/alloc_counter.hpp"
#pragma GCC diagnostic pop

#include <benchmark/benchmark.h>

#include <fcl/fcl.h>
#include <algorithm>
#include <array>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "shared/pipeline/robot_render.hpp"
#include "shared/pipeline/safety_distance.hpp"
#include "tests/shared/geometry/qhull_test_util.hpp"
#include "tests/shared/pipeline/sim_frames.hpp"
#include "tests/support/bench_medians.hpp"

namespace {

namespace pl = vigil::pipeline;
namespace sim = vigil::sim;
namespace geo = vigil::geo;
namespace robot = vigil::robot;

constexpr int kFrames = 20;
constexpr double kMargin = 0.05;

// Frames rendered and segmented once, with the robot geometry of each.
struct CameraFrames {
  int width = 0, height = 0;
  bool depth = false;
  std::unique_ptr<pl::RobotRenderer> renderer;
  std::vector<std::vector<std::uint8_t>> classes;  // A.a output
  std::vector<std::vector<float>> range, amplitude;
  std::vector<robot::RobotGeometry> geometry;
};

CameraFrames make_frames(std::size_t index) {
  sim::World w(sim::load_scenario(pl::test::demo_scenario()));
  const std::uint64_t seed = w.scenario().seed;
  pl::test::SimCamera cam(w, index);
  CameraFrames f;
  f.width = cam.width();
  f.height = cam.height();
  f.depth = cam.depth();
  const std::size_t n = static_cast<std::size_t>(f.width) * f.height;
  f.renderer = std::make_unique<pl::RobotRenderer>(
      w.cameras()[index],
      pl::recommended_cover_px(w.cameras()[index].type, pl::MorphologyOptions{}));
  std::unique_ptr<pl::DepthSegmenter> ds;
  std::unique_ptr<pl::ColourSegmenter> cs;
  if (f.depth)
    ds = std::make_unique<pl::DepthSegmenter>(pl::test::learn_depth(cam, seed),
                                              pl::DepthSegmentParams{});
  else
    cs = std::make_unique<pl::ColourSegmenter>(pl::test::learn_colour(cam, seed),
                                               pl::ColourSegmentParams{});
  for (int k = 0; k < kFrames; ++k) {
    const double t = w.scenario().duration_s * k / kFrames;
    w.set_time(t);
    cam.render(w.scene(), seed, static_cast<std::uint64_t>(t * cam.fps()), t);
    std::vector<std::uint8_t> c(n);
    if (ds)
      ds->segment(cam.depth_frame(), {f.width, f.height, c});
    else
      cs->segment(cam.bayer_frame(), {f.width, f.height, c});
    f.classes.push_back(std::move(c));
    if (f.depth) {
      f.range.emplace_back(cam.range().begin(), cam.range().end());
      f.amplitude.emplace_back(cam.amplitude().begin(), cam.amplitude().end());
    }
    f.geometry.push_back(w.robot_geometry());
  }
  return f;
}

const CameraFrames& pmd_frames() {
  static const CameraFrames f = make_frames(0);
  return f;
}
const CameraFrames& colour_frames() {
  static const CameraFrames f = make_frames(2);
  return f;
}

void count_allocations(benchmark::State& state, const vigil::test::AllocationScope& scope) {
  state.counters["allocs_per_call"] =
      static_cast<double>(scope.count()) / static_cast<double>(state.iterations());
}

// render (+ classify): one frame per iteration, cycling over the frames. The classes are restored
// from the segmentation before each classify (a memcpy of one byte per pixel, included).
void run_robot(benchmark::State& state, const CameraFrames& f, bool classify) {
  const int w = f.width, h = f.height;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  std::vector<float> robot_range(n);
  std::vector<std::uint8_t> classes(n);
  std::size_t k = 0;
  std::uint64_t robot = 0;
  const vigil::test::AllocationScope scope;
  for (auto _ : state) {
    const pl::RobotRenderStats rs = f.renderer->render(f.geometry[k], 0.0f, {w, h, robot_range});
    benchmark::DoNotOptimize(rs);
    if (classify) {
      std::copy(f.classes[k].begin(), f.classes[k].end(), classes.begin());
      const pl::RobotClassifyStats cs =
          f.depth ? pl::classify_robot_depth({w, h, classes}, {w, h, f.range[k]},
                                             {w, h, f.amplitude[k]}, {w, h, robot_range})
                  : pl::classify_robot_colour({w, h, classes}, {w, h, robot_range});
      robot += cs.robot;
    }
    k = (k + 1) % f.geometry.size();
  }
  count_allocations(state, scope);
  benchmark::DoNotOptimize(robot);
}

void BM_Pmd_Render(benchmark::State& s) {
  run_robot(s, pmd_frames(), false);
}
void BM_Pmd_RenderClassify(benchmark::State& s) {
  run_robot(s, pmd_frames(), true);
}
void BM_Colour_Render(benchmark::State& s) {
  run_robot(s, colour_frames(), false);
}
void BM_Colour_RenderClassify(benchmark::State& s) {
  run_robot(s, colour_frames(), true);
}

// C.b scene: the robot at kFrames configurations, 7 polytopes with their FCL twins.
using Hull = geo::FixedPolytope<16, 32>;
struct DistanceScene {
  std::vector<pl::SafetyZone> zones;
  std::vector<robot::RobotGeometry> geometry;
  std::vector<std::unique_ptr<Hull>> hulls;
  std::vector<const geo::Polytope*> objects;
  std::vector<vigil::wire::ObjectKind> kinds;
  // FCL: per configuration the primitives (grown by the margin where FCL's shape allows it;
  // boxes: distance - margin), and the hulls as Convex.
  struct FclPrimitive {
    std::shared_ptr<fcl::CollisionGeometryd> shape;
    fcl::Transform3d pose = fcl::Transform3d::Identity();
    double subtract = 0.0;
  };
  std::vector<std::vector<FclPrimitive>> fcl_robot;
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> fcl_objects;
};

// A cone hull as A.d builds it: the 8 corners of an object box seen from the focal point f, and
// the same pushed out to 1.5 times their distance (the far cap).
void cone(Hull& h, const geo::Vec3& f, const geo::Vec3& lo, const geo::Vec3& hi) {
  h.clear();
  for (int i = 0; i < 8; ++i) {
    const geo::Vec3 c((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(),
                      (i & 4) ? hi.z() : lo.z());
    h.push_vertex(c);
    h.push_vertex(f + 1.5 * (c - f));
  }
}

std::shared_ptr<fcl::CollisionGeometryd> fcl_convex(const geo::Polytope& p) {
  auto vertices =
      std::make_shared<std::vector<geo::Vec3>>(p.vertices().begin(), p.vertices().end());
  const geo::testutil::TriangulatedHull t = geo::testutil::qhull_triangulated(*vertices);
  if (!t.ok) throw std::runtime_error("qhull failed on a benchmark hull");
  auto faces = std::make_shared<std::vector<int>>();
  for (const std::array<int, 3>& tri : t.triangles)
    faces->insert(faces->end(), {3, tri[0], tri[1], tri[2]});
  return std::make_shared<fcl::Convexd>(vertices, static_cast<int>(t.triangles.size()), faces);
}

const DistanceScene& distance_scene() {
  static const DistanceScene s = [] {
    DistanceScene d;
    sim::World w(sim::load_scenario(pl::test::demo_scenario()));
    const geo::Vec3 f = w.cameras()[1].focal_point();  // pmd2, south-west corner
    // Objects: a person-sized and a hand-sized cone near the arm, the box, a person far off, none
    // touching the robot (the minimum is then a real search, not an early exit at 0);
    // unseen slabs along three walls (outside the view volume).
    const std::array<std::array<geo::Vec3, 2>, 4> boxes{{
        {geo::Vec3(-1.3, -1.3, 0.0), geo::Vec3(-0.9, -1.0, 1.8)},
        {geo::Vec3(-1.2, 0.3, 1.2), geo::Vec3(-1.1, 0.4, 1.3)},
        {geo::Vec3(-1.5, 1.3, 0.0), geo::Vec3(-0.9, 1.7, 0.4)},
        {geo::Vec3(1.2, -1.8, 0.0), geo::Vec3(1.6, -1.5, 1.7)},
    }};
    for (const auto& b : boxes) {
      auto h = std::make_unique<Hull>();
      cone(*h, f, b[0], b[1]);
      d.hulls.push_back(std::move(h));
      d.kinds.push_back(vigil::wire::ObjectKind::kDetected);
    }
    const std::array<std::array<geo::Vec3, 2>, 3> slabs{{
        {geo::Vec3(-2.0, 1.6, 0.0), geo::Vec3(2.0, 2.0, 3.0)},
        {geo::Vec3(1.6, -2.0, 0.0), geo::Vec3(2.0, 2.0, 3.0)},
        {geo::Vec3(-2.0, -2.0, 2.6), geo::Vec3(2.0, 2.0, 3.0)},
    }};
    for (const auto& b : slabs) {
      auto h = std::make_unique<Hull>();
      h->set_aabb({b[0], b[1]});
      d.hulls.push_back(std::move(h));
      d.kinds.push_back(vigil::wire::ObjectKind::kUnseen);
    }
    for (const auto& h : d.hulls) {
      d.objects.push_back(h.get());
      d.fcl_objects.push_back(fcl_convex(*h));
    }
    for (int k = 0; k < kFrames; ++k) {
      w.set_time(w.scenario().duration_s * k / kFrames);
      const robot::RobotGeometry& g = w.robot_geometry();
      d.geometry.push_back(g);
      pl::SafetyZone z;
      if (!pl::build_safety_zone(g, kMargin, z)) throw std::runtime_error("safety zone");
      d.zones.push_back(z);
      std::vector<DistanceScene::FclPrimitive> prims;
      for (int i = 0; i < g.count; ++i) {
        const robot::WorldPrimitive& p = g.primitives[static_cast<std::size_t>(i)];
        DistanceScene::FclPrimitive q;
        switch (p.kind) {
          case robot::PrimitiveKind::kCapsule: {
            const geo::Vec3 axis = p.capsule.b - p.capsule.a;
            q.shape = std::make_shared<fcl::Capsuled>(p.capsule.radius + kMargin, axis.norm());
            q.pose.linear() = Eigen::Quaterniond::FromTwoVectors(geo::Vec3::UnitZ(), axis).matrix();
            q.pose.translation() = 0.5 * (p.capsule.a + p.capsule.b);
            break;
          }
          case robot::PrimitiveKind::kSphere:
            q.shape = std::make_shared<fcl::Sphered>(p.sphere.radius + kMargin);
            q.pose.translation() = p.sphere.center;
            break;
          case robot::PrimitiveKind::kBox:
            q.shape = std::make_shared<fcl::Boxd>(2.0 * p.box.half_extents);
            q.pose = p.box.pose;
            q.subtract = kMargin;
            break;
        }
        prims.push_back(q);
      }
      d.fcl_robot.push_back(std::move(prims));
    }
    return d;
  }();
  return s;
}

void BM_Ours_ZoneDistance(benchmark::State& state) {
  const DistanceScene& s = distance_scene();
  std::size_t k = 0;
  const vigil::test::AllocationScope scope;
  long evaluated = 0;
  for (auto _ : state) {
    const pl::ZoneDistance r = pl::minimum_distance(s.zones[k], s.objects, s.kinds);
    benchmark::DoNotOptimize(r);
    evaluated += r.pairs_evaluated;
    k = (k + 1) % s.zones.size();
  }
  count_allocations(state, scope);
  state.counters["gjk_per_call"] =
      static_cast<double>(evaluated) / static_cast<double>(state.iterations());
}

// Our GJK on every pair, no pruning.
void BM_OursAllPairs_ZoneDistance(benchmark::State& state) {
  const DistanceScene& s = distance_scene();
  std::size_t k = 0;
  const vigil::test::AllocationScope scope;
  for (auto _ : state) {
    const pl::SafetyZone& z = s.zones[k];
    double best = std::numeric_limits<double>::infinity();
    for (const geo::Polytope* o : s.objects)
      for (int i = 0; i < z.count; ++i) {
        const pl::ZonePrimitive& p = z.primitives[static_cast<std::size_t>(i)];
        best = std::min(best, std::max(geo::distance(p.core(), o).distance - p.rounding_m, 0.0));
      }
    benchmark::DoNotOptimize(best);
    k = (k + 1) % s.zones.size();
  }
  count_allocations(state, scope);
}

void BM_Fcl_ZoneDistance(benchmark::State& state) {
  const DistanceScene& s = distance_scene();
  fcl::DistanceRequestd request;
  request.enable_nearest_points = true;
  request.gjk_solver_type = fcl::GST_LIBCCD;
  request.distance_tolerance = 1e-12;  // as the geometry oracle: FCL accurate to ~2e-8 m
  const fcl::Transform3d identity = fcl::Transform3d::Identity();
  std::size_t k = 0;
  const vigil::test::AllocationScope scope;
  for (auto _ : state) {
    double best = std::numeric_limits<double>::infinity();
    for (const DistanceScene::FclPrimitive& p : s.fcl_robot[k])
      for (const auto& o : s.fcl_objects) {
        fcl::DistanceResultd result;
        fcl::distance(p.shape.get(), p.pose, o.get(), identity, request, result);
        best = std::min(best, std::max(result.min_distance - p.subtract, 0.0));
      }
    benchmark::DoNotOptimize(best);
    k = (k + 1) % s.fcl_robot.size();
  }
  count_allocations(state, scope);
}

// The reference agrees: largest |ours - fcl| over the configurations (printed).
double max_disagreement(double& lo, double& hi) {
  lo = std::numeric_limits<double>::infinity();
  hi = 0.0;
  const DistanceScene& s = distance_scene();
  fcl::DistanceRequestd request;
  request.enable_nearest_points = true;
  request.gjk_solver_type = fcl::GST_LIBCCD;
  request.distance_tolerance = 1e-12;
  double worst = 0.0;
  for (std::size_t k = 0; k < s.zones.size(); ++k) {
    double best = std::numeric_limits<double>::infinity();
    for (const DistanceScene::FclPrimitive& p : s.fcl_robot[k])
      for (const auto& o : s.fcl_objects) {
        fcl::DistanceResultd result;
        fcl::distance(p.shape.get(), p.pose, o.get(), fcl::Transform3d::Identity(), request,
                      result);
        best = std::min(best, std::max(result.min_distance - p.subtract, 0.0));
      }
    const double ours = pl::minimum_distance(s.zones[k], s.objects, s.kinds).distance;
    worst = std::max(worst, std::abs(ours - best));
    lo = std::min(lo, ours);
    hi = std::max(hi, ours);
  }
  return worst;
}

constexpr int kRepetitions = 7;
#define VIGIL_BENCH(fn)               \
  BENCHMARK(fn)                       \
      ->Unit(benchmark::kMicrosecond) \
      ->MinTime(0.1)                  \
      ->Repetitions(kRepetitions)     \
      ->ReportAggregatesOnly(true)
VIGIL_BENCH(BM_Pmd_Render);
VIGIL_BENCH(BM_Pmd_RenderClassify);
VIGIL_BENCH(BM_Colour_Render);
VIGIL_BENCH(BM_Colour_RenderClassify);
VIGIL_BENCH(BM_Ours_ZoneDistance);
VIGIL_BENCH(BM_OursAllPairs_ZoneDistance);
VIGIL_BENCH(BM_Fcl_ZoneDistance);

}  // namespace

int main(int argc, char** argv) {
  vigil::test::MedianCollector reporter;
  if (!vigil::test::run_benchmarks(argc, argv, {}, reporter)) return 1;
  auto get = [&](const char* name) {
    const auto* m = reporter.find(name);
    return m != nullptr ? *m : vigil::test::MedianCollector::Median{};
  };
  std::printf("\nMedians over %d repetitions (real / CPU time, microseconds):\n", kRepetitions);
  for (const char* name :
       {"BM_Pmd_Render", "BM_Pmd_RenderClassify", "BM_Colour_Render", "BM_Colour_RenderClassify"}) {
    const vigil::test::MedianCollector::Median m = get(name);
    std::printf("  B.a %-26s %8.1f / %8.1f us per frame, %.1f allocs/frame\n", name + 3, m.real,
                m.cpu, m.counter("allocs_per_call"));
  }
  const vigil::test::MedianCollector::Median o = get("BM_Ours_ZoneDistance");
  const vigil::test::MedianCollector::Median a = get("BM_OursAllPairs_ZoneDistance");
  const vigil::test::MedianCollector::Median f = get("BM_Fcl_ZoneDistance");
  std::printf(
      "  C.b robot (8 primitives) vs 7 polytopes: ours %.1f / %.1f us, %.1f allocs | ours on "
      "every pair %.1f / %.1f us | fcl::distance on every pair %.1f / %.1f us, %.1f allocs | "
      "ratio fcl / ours %.1fx / %.1fx\n",
      o.real, o.cpu, o.counter("allocs_per_call"), a.real, a.cpu, f.real, f.cpu,
      f.counter("allocs_per_call"), f.real / o.real, f.cpu / o.cpu);
  double lo = 0.0, hi = 0.0;
  const double worst = max_disagreement(lo, hi);
  std::printf(
      "  C.b agreement: largest |ours - fcl| over %d configurations %.2e m (distances %.3f .. "
      "%.3f m)\n",
      kFrames, worst, lo, hi);
  return 0;
}
