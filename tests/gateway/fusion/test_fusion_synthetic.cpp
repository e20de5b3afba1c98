// Fusion on synthetic cameras whose pieces are axis-aligned boxes: intersections, distances and
// volumes then have closed forms, computed here by brute force over every tuple (the oracle, not
// the code under test). Also: the tuple rule for every kind combination, time growth of a moving
// sphere, the C.c plausibility rule and the mixed-level rule, and conservative overflow.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <span>

#include "gateway/fusion/fusion.hpp"
#include "shared/geometry/clip.hpp"
#include "tests/gateway/fusion/fusion_test_util.hpp"

namespace vigil::fusion {
namespace {

using test::box;
using test::TestCamera;

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Oracle {
  double distance = kInf;
  double shadow_volume = 0.0;
  bool unseen_only = false;
  double sampled = kInf;  // with guards: sampled_distance_outside over the unknown tuples
};

// The distance from the sphere (c, r) to the part of box b outside every guard, sampled on an
// 11^3 grid of b: at least the exact distance (the samples lie in the set), so the lower bound
// the fusion reports must not exceed it. An independent check of soundness, not of the rule.
double sampled_distance_outside(const geo::Aabb& b, std::span<const geo::Aabb> guards,
                                const geo::Vec3& c, double r) {
  double best = kInf;
  constexpr int kN = 10;
  for (int i = 0; i <= kN; ++i) {
    for (int j = 0; j <= kN; ++j) {
      for (int k = 0; k <= kN; ++k) {
        const geo::Vec3 f(i / double(kN), j / double(kN), k / double(kN));
        const geo::Vec3 p = b.min + (b.max - b.min).cwiseProduct(f);
        bool in_guard = false;
        for (const geo::Aabb& g : guards)  // closed: its surface (a flat set) is not sampled
          in_guard = in_guard ||
                     ((p.array() >= g.min.array()).all() && (p.array() <= g.max.array()).all());
        if (!in_guard) best = std::min(best, std::max(0.0, (p - c).norm() - r));
      }
    }
  }
  return best;
}

// Brute force over all tuples with the rule of FUSION.md (the specification).
// With guards (guarded volumes): a tuple inside one counts for nothing; otherwise, per guard it
// meets, by its part outside that guard (the union of its meets with the six boxes of the
// monitored volume beyond each face), and the largest of those distances counts.
Oracle brute_force(const std::vector<TestCamera>& cams, const geo::Aabb& monitored,
                   const geo::Vec3& c, double r, double contact,
                   std::span<const geo::Aabb> guards = {}) {
  Oracle o;
  std::vector<std::size_t> idx(cams.size(), 0);
  for (;;) {
    geo::Aabb b = monitored;
    bool shadow = false, unknown = false, unseen_only = true;
    for (std::size_t k = 0; k < cams.size(); ++k) {
      b = test::meet(b, cams[k].boxes[idx[k]]);
      const PieceKind kind = cams[k].pieces[idx[k]].kind;
      shadow = shadow || kind == PieceKind::kRobotShadow;
      unknown = unknown || kind == PieceKind::kUnknown;
      unseen_only = unseen_only && kind == PieceKind::kUnseen;
    }
    if (test::solid(b)) {
      const double d = test::sphere_box_distance(c, r, b);
      if (shadow && !unknown && d <= contact) {
        o.shadow_volume += test::box_volume(b);
      } else {
        double dg = d;
        for (const geo::Aabb& guard : guards) {
          if (!test::solid(test::meet(b, guard))) continue;
          double dgi = kInf;
          for (int axis = 0; axis < 3; ++axis) {
            for (int side = 0; side < 2; ++side) {
              geo::Aabb beyond = monitored;
              if (side == 0) beyond.max[axis] = guard.min[axis];
              if (side == 1) beyond.min[axis] = guard.max[axis];
              const geo::Aabb part = test::meet(b, beyond);
              if (test::solid(part)) dgi = std::min(dgi, test::sphere_box_distance(c, r, part));
            }
          }
          if (std::isinf(dgi)) {  // inside this guard
            dg = kInf;
            break;
          }
          dg = std::max(dg, dgi);
        }
        if (dg < o.distance) {
          o.distance = dg;
          o.unseen_only = unseen_only;
        }
        if (!guards.empty())
          o.sampled = std::min(o.sampled, sampled_distance_outside(b, guards, c, r));
      }
    }
    std::size_t k = 0;
    while (k < cams.size() && ++idx[k] == cams[k].boxes.size())
      idx[k++] = 0;
    if (k == cams.size()) break;
  }
  return o;
}

std::vector<CameraOccupancy> occupancies(const std::vector<TestCamera>& cams) {
  std::vector<CameraOccupancy> o;
  for (const TestCamera& c : cams)
    o.push_back(c.occupancy());
  return o;
}

FusionInput input_for(std::span<const CameraOccupancy> occ, const pipeline::SafetyZone& zone) {
  FusionInput in;
  in.occupancies = occ;
  in.zone = &zone;
  in.robot_speed_mps = 0.0;
  return in;
}

TEST(Fusion, TwoCamerasKnownBoxes) {
  // A1 ∩ B1 = [1.5, 2] x [0.5, 1] x [1, 2]; A2 lies close to the robot but B has nothing there.
  std::vector<TestCamera> cams(2);
  cams[0].id = 1;
  cams[0].add(box({1, -1, 0}, {2, 1, 2}), PieceKind::kUnknown);
  cams[0].add(box({-0.6, -0.1, 0.9}, {-0.4, 0.1, 1.1}), PieceKind::kUnknown);
  cams[1].id = 2;
  cams[1].add(box({1.5, 0.5, 1}, {3, 2, 2.5}), PieceKind::kUnknown);
  cams[1].add(box({-2.5, -2.5, 0}, {-2, -2, 1}), PieceKind::kUnseen);
  const geo::Vec3 c(0, 0, 1);
  const pipeline::SafetyZone zone = test::sphere_zone(c, 0.2);
  Fusion f(test::test_config());
  const auto occ = occupancies(cams);
  const FusionReport& r = f.run(input_for(occ, zone));
  const double expect = std::sqrt(1.5 * 1.5 + 0.5 * 0.5) - 0.2;  // to the corner (1.5, 0.5, 1)
  EXPECT_NEAR(r.distance, expect, 1e-9);
  EXPECT_NEAR(r.fused_distance, expect, 1e-9);
  EXPECT_EQ(r.source, Source::kFused);
  EXPECT_NEAR((r.object_point - geo::Vec3(1.5, 0.5, 1)).norm(), 0.0, 1e-6);
  EXPECT_NEAR((r.robot_point - c).norm(), 0.2, 1e-9);
  EXPECT_FALSE(r.unseen_only);
  ASSERT_EQ(r.cameras.size(), 2u);
  EXPECT_EQ(r.cameras[0].closest_piece, 0);
  EXPECT_EQ(r.cameras[1].closest_piece, 0);
  EXPECT_TRUE(r.cameras[0].has_closest && r.cameras[1].has_closest);
  EXPECT_EQ(r.cameras[0].closest_kind, PieceKind::kUnknown);
  EXPECT_EQ(r.cameras[1].closest_kind, PieceKind::kUnknown);
  EXPECT_EQ(r.cameras[0].use, CameraUse::kFused);
  ASSERT_NE(r.closest_piece, nullptr);
  EXPECT_NEAR(geo::volume(*r.closest_piece), 0.5 * 0.5 * 1.0, 1e-9);
}

// Random boxes of 1..4 cameras against the brute force, optionally with guarded volumes.
void random_boxes_match_brute_force(std::span<const geo::Aabb> guards) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-2.8, 2.8), uz(-0.3, 3.2), size(0.2, 1.6);
  std::uniform_int_distribution<int> kind(0, 2);
  FusionConfig cfg = test::test_config();
  cfg.shadow_contact_m = 0.05;
  cfg.guarded_volumes.assign(guards.begin(), guards.end());
  Fusion f(cfg);
  std::uint64_t guarded = 0;
  int changed = 0;
  int finite = 0, robot_volume_cases = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const std::size_t ncam = 1 + static_cast<std::size_t>(trial % 4);
    std::vector<TestCamera> cams(ncam);
    for (std::size_t k = 0; k < ncam; ++k) {
      cams[k].id = static_cast<std::uint16_t>(k + 1);
      for (int i = 0; i < 10; ++i) {
        const geo::Vec3 lo(u(rng), u(rng), uz(rng));
        const geo::Vec3 hi = lo + geo::Vec3(size(rng), size(rng), size(rng));
        cams[k].add(box(lo, hi), static_cast<PieceKind>(kind(rng)));
      }
    }
    const geo::Vec3 c(u(rng) * 0.5, u(rng) * 0.5, 1.2);
    const double radius = 0.3;
    for (TestCamera& cam : cams) {  // a shadow behind the robot, as each camera has one
      geo::Vec3 lo = c - geo::Vec3::Constant(0.35), hi = c + geo::Vec3::Constant(0.35);
      const int axis = kind(rng);
      (trial % 2 ? lo : hi)[axis] += (trial % 2 ? -1.0 : 1.0) * size(rng);
      cam.add(box(lo, hi), PieceKind::kRobotShadow);
    }
    const pipeline::SafetyZone zone = test::sphere_zone(c, radius);
    const Oracle o =
        brute_force(cams, cfg.monitored_volume, c, radius, cfg.shadow_contact_m, guards);
    const auto occ = occupancies(cams);
    const FusionReport& r = f.run(input_for(occ, zone));
    ASSERT_FALSE(r.overflow) << trial;
    guarded += r.counters.guarded;
    if (!guards.empty()) {  // the guards matter in some trials (else the test proves little)
      const Oracle open = brute_force(cams, cfg.monitored_volume, c, radius, cfg.shadow_contact_m);
      changed += o.distance > open.distance + 1e-9;
      EXPECT_LE(r.distance, o.sampled + 1e-9) << "trial " << trial << ": not a lower bound";
    }
    if (std::isinf(o.distance)) {
      EXPECT_TRUE(std::isinf(r.distance)) << trial;
    } else {
      ++finite;
      EXPECT_NEAR(r.distance, o.distance, 1e-7) << "trial " << trial << " cameras " << ncam;
      if (o.distance > 0) {
        EXPECT_EQ(r.unseen_only, o.unseen_only) << trial;
      }
    }
    EXPECT_NEAR(r.shadow_volume_m3, o.shadow_volume, 1e-7 * (1 + o.shadow_volume)) << trial;
    robot_volume_cases += o.shadow_volume > 0;
    EXPECT_NEAR(r.robot_volume_m3, 4.0 / 3.0 * M_PI * radius * radius * radius, 1e-12);
  }
  EXPECT_GT(finite, 30);
  EXPECT_GT(robot_volume_cases, 5);
  if (!guards.empty()) {
    EXPECT_GT(guarded, 0u) << "no tuple lay wholly inside a guard";
    EXPECT_GT(changed, 5) << "the guard changed too few distances";
  }
  std::printf(
      "random boxes%s: %d of 60 trials with a finite distance, %d with fused shadow, "
      "%llu tuples inside the guard, %d distances larger for it\n",
      guards.empty() ? "" : " with guards", finite, robot_volume_cases,
      static_cast<unsigned long long>(guarded), changed);
}

TEST(Fusion, RandomBoxesMatchBruteForce) {
  random_boxes_match_brute_force({});
}

// A guarded volume round the robot's base (as in a cell whose robot stands on a guarded
// pedestal): the fused distance is that of the unknown space outside it.
TEST(Fusion, RandomBoxesWithAGuardedVolumeMatchBruteForce) {
  const geo::Aabb guard[] = {box({-1, -1, 0}, {1, 1, 1.5})};
  random_boxes_match_brute_force(guard);
}

// Two guards side by side (a pedestal and a machine beside it) and one apart: every guard a
// piece meets raises its bound, not only the first.
TEST(Fusion, RandomBoxesWithSeveralGuardedVolumesMatchBruteForce) {
  const geo::Aabb guards[] = {box({-1, -1, 0}, {1, 1, 1.5}), box({1, -2, 0}, {2.5, 0.5, 1.0}),
                              box({-2.5, 1.5, 0}, {-1.5, 3, 2})};
  random_boxes_match_brute_force(guards);
}

// Closed form: a slab over two adjacent guards counts by its part beyond both only through the
// larger of the two single-guard distances (a lower bound; FUSION.md).
TEST(Fusion, EveryGuardAPieceMeetsRaisesItsDistance) {
  const geo::Vec3 c(0, 0, 1.2);
  const pipeline::SafetyZone zone = test::sphere_zone(c, 0.3);
  std::vector<TestCamera> cams(1);
  cams[0].id = 1;
  cams[0].add(box({-2, -0.2, 0}, {2, 0.2, 0.4}), PieceKind::kUnknown);  // a slab along x
  const auto occ = occupancies(cams);
  FusionConfig cfg = test::test_config();
  // Guard A covers x in [-0.5, 2.5] of it, guard B x in [-2.5, -0.5]: together all of it.
  cfg.guarded_volumes = {box({-0.5, -1, 0}, {2.5, 1, 0.5}), box({-2.5, -1, 0}, {-0.5, 1, 0.5})};
  Fusion f(cfg);
  const FusionReport& r = f.run(input_for(occ, zone));
  // Outside A alone: x <= -0.5, nearest (-0.5, 0, 0.4); outside B alone: x >= -0.5, nearest
  // (0, 0, 0.4). The larger: sqrt(0.25 + 0.64) - 0.3. With A alone it would be that too, with
  // B alone 0.5: the order of the guards must not matter.
  const double both = std::sqrt(0.5 * 0.5 + 0.8 * 0.8) - 0.3;
  EXPECT_NEAR(r.distance, both, 1e-9);
  std::swap(cfg.guarded_volumes[0], cfg.guarded_volumes[1]);
  Fusion swapped(cfg);
  EXPECT_NEAR(swapped.run(input_for(occ, zone)).distance, both, 1e-9);
  EXPECT_FALSE(r.degraded);
}

// Closed forms: a floor slab round the base, a guard over the base's part of it.
TEST(Fusion, GuardedVolumeLeavesOnlyTheUnknownSpaceOutsideIt) {
  const geo::Vec3 c(0, 0, 1.2);
  const pipeline::SafetyZone zone = test::sphere_zone(c, 0.3);
  std::vector<TestCamera> cams(1);
  cams[0].id = 1;
  cams[0].add(box({-1, -1, 0}, {1, 1, 0.4}), PieceKind::kUnknown);
  const auto occ = occupancies(cams);
  FusionConfig cfg = test::test_config();
  Fusion open(cfg);
  EXPECT_NEAR(open.run(input_for(occ, zone)).distance, 1.2 - 0.4 - 0.3, 1e-9);
  cfg.guarded_volumes.push_back(box({-0.5, -0.5, 0}, {0.5, 0.5, 0.6}));
  Fusion guarded(cfg);
  const FusionReport& r = guarded.run(input_for(occ, zone));
  // Nearest outside the guard: (0.5, 0, 0.4) or its symmetric points.
  EXPECT_NEAR(r.distance, std::sqrt(0.5 * 0.5 + 0.8 * 0.8) - 0.3, 1e-9);
  EXPECT_NEAR(std::max(std::abs(r.object_point.x()), std::abs(r.object_point.y())), 0.5, 1e-6);
  ASSERT_NE(r.closest_piece, nullptr);
  EXPECT_LE(geo::volume(*r.closest_piece), 0.5 * 2 * 0.4 + 1e-9);  // one slab beyond a face

  // A piece wholly inside the guard counts for nothing.
  std::vector<TestCamera> inside(1);
  inside[0].id = 1;
  inside[0].add(box({-0.4, -0.4, 0}, {0.4, 0.4, 0.3}), PieceKind::kUnknown);
  const auto occ2 = occupancies(inside);
  const FusionReport& r2 = guarded.run(input_for(occ2, zone));
  EXPECT_TRUE(std::isinf(r2.distance));
  EXPECT_EQ(r2.counters.guarded, 1u);

  // A piece that touches the guard on a face only counts whole.
  std::vector<TestCamera> touching(1);
  touching[0].id = 1;
  touching[0].add(box({0.5, -0.2, 0.2}, {0.9, 0.2, 0.3}), PieceKind::kUnknown);
  const auto occ3 = occupancies(touching);
  const FusionReport& r3 = guarded.run(input_for(occ3, zone));
  EXPECT_NEAR(r3.distance, std::sqrt(0.5 * 0.5 + 0.9 * 0.9) - 0.3, 1e-9);
  EXPECT_EQ(r3.counters.guarded, 0u);
  EXPECT_FALSE(r3.degraded);
}

const char* kind_name(PieceKind k) {
  return k == PieceKind::kUnknown ? "unknown" : k == PieceKind::kUnseen ? "unseen" : "shadow";
}

// Every kind combination of two cameras, once touching the robot and once detached from it.
TEST(Fusion, TupleRuleForEveryKindCombination) {
  const geo::Vec3 c(0, 0, 1);
  const pipeline::SafetyZone zone = test::sphere_zone(c, 0.3);
  Fusion f(test::test_config());
  for (const double shift : {0.0, 1.0}) {
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        std::vector<TestCamera> cams(2);
        cams[0].id = 1;
        cams[1].id = 2;
        const geo::Vec3 s(shift, 0, 0);
        cams[0].add(box(geo::Vec3(0.2, -0.5, 0.5) + s, geo::Vec3(1, 0.5, 1.5) + s),
                    static_cast<PieceKind>(a));
        cams[1].add(box(geo::Vec3(0.25, -0.4, 0.6) + s, geo::Vec3(1.2, 0.6, 1.4) + s),
                    static_cast<PieceKind>(b));
        const auto occ = occupancies(cams);
        const FusionReport& r = f.run(input_for(occ, zone));
        const PieceKind ka = static_cast<PieceKind>(a), kb = static_cast<PieceKind>(b);
        const PieceKind kinds[] = {ka, kb};
        const bool robot = robot_tuple(kinds);
        const bool expect_robot = ka != PieceKind::kUnknown && kb != PieceKind::kUnknown &&
                                  (ka == PieceKind::kRobotShadow || kb == PieceKind::kRobotShadow);
        EXPECT_EQ(robot, expect_robot);
        const double d = std::max(0.0, 0.25 + shift - 0.3);
        SCOPED_TRACE(std::string(kind_name(ka)) + " x " + kind_name(kb) +
                     (shift > 0 ? " detached" : " touching"));
        if (expect_robot && shift == 0.0) {
          EXPECT_TRUE(std::isinf(r.distance));  // suppressed: the robot's own shadow
          EXPECT_EQ(r.counters.robot_pieces, 1u);
          EXPECT_NEAR(r.shadow_volume_m3, 0.75 * 0.9 * 0.8, 1e-9);
        } else {
          EXPECT_NEAR(r.distance, d, 1e-9);
          EXPECT_EQ(r.unseen_only, ka == PieceKind::kUnseen && kb == PieceKind::kUnseen);
          EXPECT_EQ(r.counters.detached_shadow, expect_robot ? 1u : 0u);
          EXPECT_EQ(r.shadow_volume_m3, 0.0);
        }
      }
    }
  }
}

// A sphere of radius 0.1 moving at 1.6 m/s along +x, seen by camera A at t = 0 and by camera B at
// t = 0.1 s (each piece bounds the sphere at its capture, as a cone behind it would). The fusion
// at t_ref = 0.1 s must contain the sphere where it is then.
TEST(Fusion, TimeGrowthKeepsAMovingSphereInside) {
  const double v = 1.6, radius = 0.1, t1 = 0.1;
  const auto center = [&](double t) { return geo::Vec3(1.0 + v * t, 0.0, 1.0); };
  std::vector<TestCamera> cams(2);
  cams[0].id = 1;
  cams[0].capture_ns = 0;
  const geo::Vec3 a = center(0.0);  // A looks along +y: its cone runs from the sphere to y = 3
  cams[0].add(box(a + geo::Vec3(-radius, -radius, -radius), geo::Vec3(a.x() + radius, 3, 1.1)),
              PieceKind::kUnknown);
  cams[1].id = 2;
  cams[1].capture_ns = static_cast<std::uint64_t>(t1 * 1e9);
  const geo::Vec3 b = center(t1);  // B looks along -x: its cone runs from the sphere to x = 3
  cams[1].add(box(b - geo::Vec3::Constant(radius), geo::Vec3(3, b.y() + radius, b.z() + radius)),
              PieceKind::kUnknown);
  const geo::Vec3 robot(2.0, 0.0, 1.0);
  const pipeline::SafetyZone zone = test::sphere_zone(robot, 0.2);
  const double truth = (robot - center(t1)).norm() - radius - 0.2;
  const auto occ = occupancies(cams);

  FusionConfig still = test::test_config();
  still.human_speed_mps = 0.0;
  Fusion f0(still);
  const double without = f0.run(input_for(occ, zone)).distance;
  EXPECT_GT(without, truth + 0.1);  // without growth the fusion misses where the sphere went

  Fusion f(test::test_config());
  const FusionReport& r = f.run(input_for(occ, zone));
  EXPECT_EQ(r.t_ref_ns, cams[1].capture_ns);
  EXPECT_NEAR(r.cameras[0].growth_m, v * t1, 1e-12);
  EXPECT_EQ(r.cameras[1].growth_m, 0.0);
  EXPECT_LE(r.distance, truth + 1e-9);
  ASSERT_NE(r.closest_piece, nullptr);
  int outside = 0;
  for (int i = 0; i < 200; ++i) {  // points of the sphere's surface at t_ref
    const double z = -1.0 + 2.0 * (i + 0.5) / 200.0, phi = 2.39996 * i;
    const geo::Vec3 d(std::sqrt(1 - z * z) * std::cos(phi), std::sqrt(1 - z * z) * std::sin(phi),
                      z);
    outside += !r.closest_piece->contains(center(t1) + radius * d, 1e-9);
  }
  EXPECT_EQ(outside, 0);
  std::printf("moving sphere: true %.3f m, fused with growth %.3f m, without %.3f m\n", truth,
              r.distance, without);
}

wire::Point3f point3f(const geo::Vec3& p) {
  return {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
}

// A level-5 camera's result whose closest point is a detected object.
CameraDistance level5(std::uint16_t id, double d, const geo::Vec3& object, std::uint64_t t = 0) {
  CameraDistance cd;
  cd.camera_id = id;
  cd.capture_ns = t;
  cd.distance.distance = static_cast<float>(d);
  cd.distance.object_point = point3f(object);
  cd.distance.detected_distance = cd.distance.distance;
  cd.distance.detected_point = cd.distance.object_point;
  return cd;
}

// Its closest point is unseen space; its closest detected object is at detected_d (+inf: none).
CameraDistance level5_unseen(std::uint16_t id, double d, const geo::Vec3& unseen, double detected_d,
                             const geo::Vec3& detected) {
  CameraDistance cd = level5(id, d, unseen);
  cd.distance.flags = wire::distance_flag::kUnseenSpaceClosest;
  cd.distance.detected_distance = static_cast<float>(detected_d);
  cd.distance.detected_point = point3f(detected);
  if (!std::isfinite(detected_d)) {
    cd.distance.flags |= wire::distance_flag::kNoDetectedObject;
    cd.distance.detected_point = {};
  }
  return cd;
}

// Two level-5 cameras: B reports the larger distance, but its robot shadow holds A's closest
// point, so B is not the one whose distance is taken.
TEST(Fusion, Level5CameraWhoseShadowHoldsTheOtherClosestPointIsExcluded) {
  const pipeline::SafetyZone zone = test::sphere_zone({0, 0, 1}, 0.3);
  const geo::Vec3 pa(1.3, 0, 1), pb(0, 2.3, 1);
  for (const bool hides : {true, false}) {
    std::vector<TestCamera> cams(2);
    cams[0].id = 1;
    cams[0].level = 5;
    cams[0].add(box({-1, -1, 0}, {-0.3, 1, 2}), PieceKind::kRobotShadow);  // holds neither point
    cams[1].id = 2;
    cams[1].level = 5;
    cams[1].add(hides ? box({0.3, -0.5, 0.5}, {2, 0.5, 1.5}) : box({0.3, -2, 0.5}, {2, -1, 1.5}),
                PieceKind::kRobotShadow);
    cams[1].add(box({-3, -3, 0}, {-2.9, 3, 3}), PieceKind::kUnseen);
    const auto occ = occupancies(cams);
    const CameraDistance dist[] = {level5(1, 1.0, pa), level5(2, 2.0, pb)};
    FusionInput in = input_for(occ, zone);
    in.distances = dist;
    Fusion f(test::test_config());
    const FusionReport& r = f.run(in);
    ASSERT_EQ(r.cameras.size(), 2u);
    EXPECT_EQ(r.source, Source::kLevel5);
    if (hides) {
      EXPECT_DOUBLE_EQ(r.distance, 1.0);
      EXPECT_EQ(r.camera_id, 1);
      EXPECT_EQ(r.cameras[0].use, CameraUse::kChosen);
      EXPECT_EQ(r.cameras[1].use, CameraUse::kImplausible);
      EXPECT_EQ(r.cameras[1].implausible_by, 1);
    } else {
      EXPECT_DOUBLE_EQ(r.distance, 2.0);  // the paper's maximum
      EXPECT_EQ(r.camera_id, 2);
      EXPECT_EQ(r.cameras[0].use, CameraUse::kPlausible);
      EXPECT_EQ(r.cameras[1].use, CameraUse::kChosen);
    }
  }
}

// Principle 2's evidence is a detected object: A's closest point is unseen space inside B's
// shadow (A cannot see there, nor can B: nobody can), which does not refute B; A's closest
// detected object inside B's shadow, closer than B's distance, does.
TEST(Fusion, OnlyADetectedObjectInAShadowMakesItsCameraImplausible) {
  const pipeline::SafetyZone zone = test::sphere_zone({0, 0, 1}, 0.3);
  const geo::Vec3 in_b_shadow(1.3, 0, 1), elsewhere(0, -1.5, 1), pb(0, 2.3, 1);
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    CameraDistance a;
    bool b_chosen;
  };
  const Case cases[] = {
      {level5_unseen(1, 1.0, in_b_shadow, inf, geo::Vec3::Zero()), true},  // only unseen
      {level5_unseen(1, 1.0, in_b_shadow, 1.5, elsewhere), true},   // detected outside B's shadow
      {level5_unseen(1, 1.0, elsewhere, 1.5, in_b_shadow), false},  // detected inside, closer
      {level5_unseen(1, 1.0, elsewhere, 2.5, in_b_shadow), true},   // inside, but not closer
      {level5(1, 1.0, in_b_shadow), false},                         // detected closest (as before)
  };
  int k = 0;
  for (const Case& c : cases) {
    std::vector<TestCamera> cams(2);
    cams[0].id = 1;
    cams[0].level = 5;
    cams[0].add(box({-1, -1, 0}, {-0.3, 1, 2}), PieceKind::kRobotShadow);
    cams[1].id = 2;
    cams[1].level = 5;
    cams[1].add(box({0.3, -0.5, 0.5}, {2, 0.5, 1.5}), PieceKind::kRobotShadow);
    const auto occ = occupancies(cams);
    const CameraDistance dist[] = {c.a, level5(2, 2.0, pb)};
    FusionInput in = input_for(occ, zone);
    in.distances = dist;
    Fusion f(test::test_config());
    const FusionReport& r = f.run(in);
    ASSERT_EQ(r.cameras.size(), 2u);
    EXPECT_EQ(r.camera_id, c.b_chosen ? 2 : 1) << "case " << k;
    EXPECT_DOUBLE_EQ(r.distance, c.b_chosen ? 2.0 : 1.0) << "case " << k;
    EXPECT_EQ(r.cameras[1].use, c.b_chosen ? CameraUse::kChosen : CameraUse::kImplausible)
        << "case " << k;
    ++k;
  }
}

// Cameras at levels 3, 4 (the fused group) and 5 in one cycle, the level-5 one 0.1 s older.
TEST(Fusion, MixedLevelsTakeTheLargestPlausibleCandidate) {
  const geo::Vec3 c(0, 0, 1);
  const pipeline::SafetyZone zone = test::sphere_zone(c, 0.3);
  std::vector<TestCamera> cams(3);
  cams[0].id = 1;
  cams[0].level = 3;
  cams[0].capture_ns = 100'000'000;
  cams[0].add(box({1, -0.5, 0.5}, {2, 0.5, 1.5}), PieceKind::kUnknown);
  cams[1].id = 2;
  cams[1].level = 4;
  cams[1].capture_ns = 100'000'000;
  cams[1].add(box({1.2, -1, 0}, {3, 1, 2}), PieceKind::kUnknown);
  cams[2].id = 3;
  cams[2].level = 5;
  cams[2].capture_ns = 0;
  cams[2].add(box({-3, 2.5, 0}, {3, 3, 3}), PieceKind::kUnseen);
  const double fused = 1.2 - 0.3;
  for (const bool hides : {false, true}) {
    if (hides) cams[2].add(box({1.1, -0.4, 0.6}, {2, 0.4, 1.4}), PieceKind::kRobotShadow);
    const auto occ = occupancies(cams);
    const CameraDistance dist[] = {level5(3, 1.5, {0, -1.8, 1}, 0)};
    FusionInput in = input_for(occ, zone);
    in.distances = dist;
    in.robot_speed_mps = 0.4;
    Fusion f(test::test_config());
    const FusionReport& r = f.run(in);
    EXPECT_NEAR(r.fused_distance, fused, 1e-9);
    const double aged = 1.5 - (1.6 + 0.4) * 0.1;
    EXPECT_NEAR(r.cameras[2].distance, aged, 1e-6);
    if (!hides) {
      EXPECT_NEAR(r.distance, aged, 1e-6);
      EXPECT_EQ(r.source, Source::kLevel5);
    } else {
      // Its shadow holds the fused closest point (1.2, 0, 1): the fused group's distance counts.
      EXPECT_NEAR(r.distance, fused, 1e-9);
      EXPECT_EQ(r.source, Source::kFused);
      EXPECT_EQ(r.cameras[2].use, CameraUse::kImplausible);
      EXPECT_EQ(r.cameras[2].implausible_by, kFusedGroup);
    }
  }
}

// Each camera's report names what it has at the closest point (cycles.jsonl "closest"): here a
// robot-shadow piece of camera 2 meets an unseen piece of camera 1 0.3 m from the robot (too far
// to be the robot's: unknown), closer than the detected object both see at 0.9 m; the level-5
// camera's own closest is unseen space.
TEST(Fusion, ReportsNameTheKindOfEachCamerasClosestPiece) {
  const geo::Vec3 c(0, 0, 1);
  const pipeline::SafetyZone zone = test::sphere_zone(c, 0.3);
  std::vector<TestCamera> cams(3);
  cams[0].id = 1;
  cams[0].add(box({1.2, -0.5, 0.5}, {2, 0.5, 1.5}), PieceKind::kUnknown);
  cams[0].add(box({-1.2, -0.2, 0.8}, {-0.6, 0.2, 1.2}), PieceKind::kUnseen);
  cams[1].id = 2;
  cams[1].add(box({1, -1, 0}, {3, 1, 2}), PieceKind::kUnknown);
  cams[1].add(box({-2, -1, 0}, {-0.5, 1, 2}), PieceKind::kRobotShadow);
  cams[2].id = 3;
  cams[2].level = 5;
  cams[2].add(box({-3, 2.5, 0}, {3, 3, 3}), PieceKind::kUnseen);
  const auto occ = occupancies(cams);
  const CameraDistance dist[] = {level5_unseen(3, 0.2, {0, 0.5, 1}, kInf, {0, 0, 0})};
  FusionInput in = input_for(occ, zone);
  in.distances = dist;
  Fusion f(test::test_config());
  const FusionReport& r = f.run(in);
  EXPECT_NEAR(r.fused_distance, 0.6 - 0.3, 1e-9);
  ASSERT_EQ(r.cameras.size(), 3u);
  EXPECT_TRUE(r.cameras[0].has_closest && r.cameras[1].has_closest && r.cameras[2].has_closest);
  EXPECT_EQ(r.cameras[0].closest_piece, 1);
  EXPECT_EQ(r.cameras[0].closest_kind, PieceKind::kUnseen);
  EXPECT_EQ(r.cameras[1].closest_piece, 1);
  EXPECT_EQ(r.cameras[1].closest_kind, PieceKind::kRobotShadow);
  EXPECT_EQ(r.cameras[2].closest_kind, PieceKind::kUnseen);
  EXPECT_STREQ(to_string(PieceKind::kRobotShadow), "robot_shadow");

  // Nothing occupied at all: no camera has a closest piece.
  std::vector<TestCamera> empty(1);
  empty[0].id = 1;
  empty[0].add(box({-1, -1, 3.5}, {1, 1, 4}), PieceKind::kUnknown);  // above the volume
  const auto occ2 = occupancies(empty);
  Fusion f2(test::test_config());
  const FusionReport& r2 = f2.run(input_for(occ2, zone));
  ASSERT_EQ(r2.cameras.size(), 1u);
  EXPECT_FALSE(r2.cameras[0].has_closest);
}

TEST(Fusion, NothingPlausibleTakesTheMinimumAndNothingAtAllIsZero) {
  const pipeline::SafetyZone zone = test::sphere_zone({0, 0, 1}, 0.3);
  std::vector<TestCamera> cams(2);
  const geo::Vec3 pa(1.3, 0, 1), pb(0, 2.3, 1);
  for (std::size_t k = 0; k < 2; ++k) {
    cams[k].id = static_cast<std::uint16_t>(k + 1);
    cams[k].level = 5;
    cams[k].add(box({-3, -3, 0}, {3, 3, 3}), PieceKind::kRobotShadow);  // holds everything
  }
  const auto occ = occupancies(cams);
  const CameraDistance dist[] = {level5(1, 1.0, pa), level5(2, 2.0, pb)};
  FusionInput in = input_for(occ, zone);
  in.distances = dist;
  Fusion f(test::test_config());
  EXPECT_DOUBLE_EQ(f.run(in).distance, 1.0);

  FusionInput none;
  none.zone = &zone;
  const FusionReport& r = f.run(none);
  EXPECT_EQ(r.distance, 0.0);
  EXPECT_TRUE(r.no_candidate);

  // A level-5 distance without its virtual occupancy cannot be checked: not a candidate.
  FusionInput lone;
  lone.zone = &zone;
  lone.distances = std::span<const CameraDistance>(dist, 1);
  const FusionReport& l = f.run(lone);
  EXPECT_EQ(l.distance, 0.0);
  EXPECT_EQ(l.cameras[0].use, CameraUse::kNoOccupancy);

  // No (valid) zone: the robot's place is unknown.
  FusionInput no_zone = in;
  no_zone.zone = nullptr;
  EXPECT_EQ(f.run(no_zone).distance, 0.0);
  // Robot speed not given (+inf): a level-5 distance older than t_ref counts as 0.
  CameraDistance older[] = {level5(1, 1.0, pa, 0), level5(2, 2.0, pb, 50'000'000)};
  FusionInput aged = in;
  aged.distances = older;
  aged.robot_speed_mps = kInf;
  EXPECT_EQ(f.run(aged).distance, 0.0);
}

// Budget and capacity overflows stay below the truth and are flagged.
TEST(Fusion, OverflowIsConservativeAndFlagged) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 1.5), uz(0, 2), size(0.5, 2.0);
  std::vector<TestCamera> cams(3);
  for (std::size_t k = 0; k < 3; ++k) {
    cams[k].id = static_cast<std::uint16_t>(k + 1);
    for (int i = 0; i < 20; ++i) {
      const geo::Vec3 lo(u(rng), u(rng), uz(rng));
      cams[k].add(box(lo, lo + geo::Vec3(size(rng), size(rng), size(rng))), PieceKind::kUnknown);
    }
  }
  const geo::Vec3 c(-2.7, -2.7, 2.7);  // in a corner: the exact distance is positive
  const pipeline::SafetyZone zone = test::sphere_zone(c, 0.2);
  FusionConfig cfg = test::test_config();
  const Oracle o = brute_force(cams, cfg.monitored_volume, c, 0.2, cfg.shadow_contact_m);
  ASSERT_TRUE(std::isfinite(o.distance));
  ASSERT_GT(o.distance, 0.1);
  const auto occ = occupancies(cams);
  for (const std::size_t budget : {1u, 2u, 3u, 10u}) {
    cfg.max_fused_pieces = budget;
    Fusion f(cfg);
    const FusionReport& r = f.run(input_for(occ, zone));
    // A triple needs a pair first: one intersection can never be enough.
    if (budget == 1) {
      EXPECT_TRUE(r.fused_budget_exhausted);
    }
    EXPECT_EQ(r.overflow, r.fused_budget_exhausted);
    EXPECT_LE(r.distance, o.distance + 1e-9) << budget;
    // The bound of a partial tuple may be the result: the cameras searched so far name their
    // pieces (at least one), the others none, and every name is one of the camera's pieces.
    int named = 0;
    for (std::size_t k = 0; k < 3; ++k) {
      const CameraReport& rep = r.cameras[k];
      if (!rep.has_closest) continue;
      ++named;
      ASSERT_GE(rep.closest_piece, 0);
      ASSERT_LT(rep.closest_piece, 20);
      EXPECT_EQ(rep.closest_kind, PieceKind::kUnknown);
    }
    EXPECT_GE(named, 1) << budget;
    if (!r.fused_budget_exhausted) {
      EXPECT_EQ(named, 3) << budget;
    }
    std::printf("budget %zu: exhausted %d, distance %.4f (exact %.4f), %llu clips\n", budget,
                r.fused_budget_exhausted ? 1 : 0, r.distance, o.distance,
                static_cast<unsigned long long>(r.counters.clips));
  }
  cfg = test::test_config();
  cfg.max_pieces_per_camera = 10;  // every camera overflows: left out, the whole volume counts
  Fusion f(cfg);
  const FusionReport& r = f.run(input_for(occ, zone));
  EXPECT_TRUE(r.overflow);
  EXPECT_EQ(r.cameras[0].use, CameraUse::kOverflow);
  EXPECT_EQ(r.distance, 0.0);
}

TEST(Fusion, RejectsBadConfiguration) {
  FusionConfig c = test::test_config();
  c.monitored_volume = geo::Aabb{};
  EXPECT_THROW(Fusion{c}, std::invalid_argument);
  c = test::test_config();
  c.human_speed_mps = -1;
  EXPECT_THROW(Fusion{c}, std::invalid_argument);
  c = test::test_config();
  c.max_fused_pieces = 0;
  EXPECT_THROW(Fusion{c}, std::invalid_argument);
  for (const geo::Aabb& g :
       {geo::Aabb{}, box({0, 0, 0}, {1, 1, kInf}), box({5, 5, 5}, {6, 6, 6})}) {
    c = test::test_config();
    c.guarded_volumes.push_back(g);
    EXPECT_THROW(Fusion{c}, std::invalid_argument);
  }
  c = test::test_config();
  c.guarded_volumes.assign(kMaxGuardedVolumes + 1, box({0, 0, 0}, {1, 1, 1}));
  EXPECT_THROW(Fusion{c}, std::invalid_argument);
}

}  // namespace
}  // namespace vigil::fusion
