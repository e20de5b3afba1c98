// The per-cycle path allocates nothing: Fusion::run on four cameras of random boxes at different
// capture times (growth), two level-5 cameras with their virtual parts (C.c), the shadow pass,
// and a budget overflow. Construction may allocate; from the first cycle on, nothing does.
#define VIGIL_DEFINE_ALLOC_COUNTER  // the only definition in fusion_tests
// GCC 12 cannot see that the counter's operator new/delete pair malloc with free.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#include "tests/support/alloc_counter.hpp"
#pragma GCC diagnostic pop

#include <gtest/gtest.h>

#include <random>

#include "gateway/fusion/fusion.hpp"
#include "tests/gateway/fusion/fusion_test_util.hpp"

namespace vigil::fusion {
namespace {

TEST(FusionAllocations, RunAllocatesNothing) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-2.5, 2.5), uz(0, 2.5), size(0.2, 1.5);
  std::uniform_int_distribution<int> kind(0, 2);
  std::vector<test::TestCamera> cams(6);
  for (std::size_t k = 0; k < cams.size(); ++k) {
    cams[k].id = static_cast<std::uint16_t>(k + 1);
    cams[k].level = k < 4 ? static_cast<int>(k) : 5;
    cams[k].capture_ns = 1'000'000'000 + 10'000'000 * k;
    for (int i = 0; i < 25; ++i) {
      const geo::Vec3 lo(u(rng), u(rng), uz(rng));
      cams[k].add(test::box(lo, lo + geo::Vec3(size(rng), size(rng), size(rng))),
                  static_cast<PieceKind>(kind(rng)));
    }
  }
  std::vector<CameraOccupancy> occ;
  for (const auto& c : cams)
    occ.push_back(c.occupancy());
  std::vector<CameraDistance> dist(2);
  for (std::size_t k = 0; k < 2; ++k) {
    dist[k].camera_id = cams[4 + k].id;
    dist[k].capture_ns = cams[4 + k].capture_ns;
    dist[k].distance.distance = 0.5f + static_cast<float>(k);
    dist[k].distance.object_point = {1.0f, static_cast<float>(k), 1.0f};
    dist[k].distance.detected_distance = dist[k].distance.distance;
    dist[k].distance.detected_point = dist[k].distance.object_point;
  }
  const pipeline::SafetyZone zone = test::sphere_zone({0, 0, 1.2}, 0.3);
  FusionInput in;
  in.occupancies = occ;
  in.distances = dist;
  in.zone = &zone;
  in.robot_speed_mps = 1.0;

  FusionConfig cfg = test::test_config();
  cfg.max_cameras = 8;
  Fusion f(cfg);
  FusionConfig small = cfg;
  small.max_fused_pieces = 5;
  Fusion tight(small);
  FusionConfig guarded_cfg = cfg;  // the guarded-volume clipping too
  guarded_cfg.guarded_volumes.push_back(test::box({-1, -1, 0}, {1, 1, 1.5}));
  Fusion guarded(guarded_cfg);
  f.run(in);  // first cycle outside the scope too: nothing lazy may remain
  tight.run(in);
  guarded.run(in);
  const vigil::test::AllocationScope scope;
  for (int i = 0; i < 5; ++i) {
    const FusionReport& r = f.run(in);
    ASSERT_EQ(r.cameras.size(), 6u);
    ASSERT_EQ(r.fused_cameras, 4);
    const FusionReport& t = tight.run(in);
    ASSERT_TRUE(t.overflow);
    const FusionReport& g = guarded.run(in);
    ASSERT_EQ(g.fused_cameras, 4);
    ASSERT_GT(g.fused_distance, r.fused_distance);  // the guard mattered: its clipping ran
  }
  EXPECT_EQ(scope.count(), 0);
}

}  // namespace
}  // namespace vigil::fusion
