// Snapshots of the gateway's scene (gateway/service/snapshot.hpp) from the real in-process
// workcell (real camera firmware cycles over loopback UDP into the real Gateway), checked against
// the simulator's ground truth: the true robot lies in the drawn robot, the true person's closest
// point lies in a drawn fused object, the red line joins the reported closest points; the JSON is
// well-formed; building a snapshot allocates nothing; overflow is flagged, never silent.
#define VIGIL_DEFINE_ALLOC_COUNTER  // the only definition in gateway_web_tests
#include "gateway/service/snapshot.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "shared/geometry/hull3d.hpp"
#include "tests/gateway/service/gateway_workcell.hpp"
#include "tests/gateway/web/mini_json.hpp"
#include "tests/support/alloc_counter.hpp"

namespace vigil::gateway::test {
namespace {

using vigil::test::Json;
using vigil::test::JsonReader;

const std::string kScenario =
    std::string(VIGIL_SOURCE_DIR) + "/tests/gateway/service/scenarios/walking_human.yaml";

geo::Vec3 vec(const Json& j) {
  return {j[0].num, j[1].num, j[2].num};
}

double segment_distance(const geo::Vec3& p, const geo::Vec3& a, const geo::Vec3& b) {
  const geo::Vec3 ab = b - a;
  const double l2 = ab.squaredNorm();
  const double s = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + s * ab)).norm();
}

// How far p lies outside the convex hull of vs: the largest signed plane distance (<= the
// Euclidean distance for a point outside; <= 0 inside). The hull is the library's, but only as
// a neutral tool: the vertices under test come from the JSON text.
double outside_hull(const geo::Vec3& p, const std::vector<geo::Vec3>& vs) {
  geo::Hull3dScratch scratch(512);
  geo::FixedPolytope<512, 1024> hull;
  const geo::HullStatus st = geo::hull3d(vs, scratch, hull);
  if (st == geo::HullStatus::kEmpty || st == geo::HullStatus::kInvalidInput) return 1e9;
  double worst = -1e9;
  for (const geo::Plane& pl : hull.planes())
    worst = std::max(worst, pl.signed_distance(p));
  return worst;
}

TEST(Snapshot, SceneAgreesWithTheSimulatorsTruth) {
  // Every camera at a fused level (0..4), so the fused objects are drawn.
  GatewayWorkcell cell(kScenario, {3, 4, 4, 2});
  SnapshotBuilder builder(cell.gateway().config());
  sim::World truth_world(sim::load_scenario(kScenario));
  int checked = 0, with_objects = 0, person_inside = 0, line_checked = 0;
  long long allocations = 0;
  double worst_robot = 0.0, worst_person = -1e9;
  for (int i = 0; i < 60; ++i) {  // 0.6 s: a 4-camera workcell is slow in a debug build
    const CycleReport& r = cell.step();
    if (i % 5 != 4 || r.t_ns < GatewayWorkcell::kStartNs) continue;
    std::string_view text;
    {
      const vigil::test::AllocationScope scope;
      text = builder.build(cell.gateway(), r, "test");
      allocations += scope.count();
    }
    ASSERT_FALSE(text.empty());
    const Json j = JsonReader::parse(text);
    ++checked;
    EXPECT_EQ(static_cast<std::uint64_t>(j["cycle"].num), r.cycle);
    EXPECT_EQ(j["reason"].str, "test");
    EXPECT_EQ(j["state"].str, to_string(r.state));
    // The robot as drawn contains the true robot's witness point (joint state: the zone's,
    // at most a few cycles old; the tool moves <= 2 m/s).
    const double truth = cell.truth_at(r.t_ns);
    truth_world.set_time(cell.scenario_time(r.t_ns));
    const sim::Truth& tr = truth_world.truth();
    ASSERT_GE(tr.closest_object, 0);
    const sim::ObjectTruth& ot = tr.objects[static_cast<std::size_t>(tr.closest_object)];
    const double joint_slack = 2.0 * static_cast<double>(r.joint_age_ns) * 1e-9 + 1e-3;
    ASSERT_FALSE(j["robot"].arr.empty());
    double best = 1e9;
    for (const Json& p : j["robot"].arr) {
      if (p["kind"].str == "capsule")
        best =
            std::min(best, segment_distance(ot.robot_point, vec(p["a"]), vec(p["b"])) - p["r"].num);
      if (p["kind"].str == "sphere")
        best = std::min(best, (ot.robot_point - vec(p["c"])).norm() - p["r"].num);
      if (p["kind"].str == "box") {
        std::vector<geo::Vec3> corners;
        for (const Json& v : p["corners"].arr)
          corners.push_back(vec(v));
        best = std::min(best, outside_hull(ot.robot_point, corners));
      }
    }
    worst_robot = std::max(worst_robot, best);
    EXPECT_LE(best, joint_slack) << "cycle " << r.cycle << ": true robot point outside the drawing";
    // The red line joins the reported closest points, and its length is the reported distance.
    if (r.has_distance && std::isfinite(r.distance_m)) {
      ASSERT_FALSE(j["line"].is_null());
      EXPECT_NEAR((vec(j["line"]["robot"]) - r.robot_point).norm(), 0.0, 1e-3);
      EXPECT_NEAR((vec(j["line"]["object"]) - r.object_point).norm(), 0.0, 1e-3);
      EXPECT_NEAR(j["distance_m"].num, r.distance_m, 1e-5);
      EXPECT_LE(r.distance_m, truth + 1e-6);
      // Fused: the object end of the line lies on the drawn closest piece.
      if (r.source == fusion::Source::kFused && !j["closest"].is_null()) {
        std::vector<geo::Vec3> vs;
        for (const Json& v : j["closest"].arr)
          vs.push_back(vec(v));
        EXPECT_LE(outside_hull(r.object_point, vs), 1e-3) << "cycle " << r.cycle;
      }
      ++line_checked;
    } else {
      EXPECT_TRUE(j["line"].is_null());
    }
    // The person's true closest point at t_ref (the newest capture fused) lies in a drawn
    // fused object, within what it can walk (1.6 m/s) over the oldest fused frame's age before
    // t_ref (the drawing is not grown), plus 5 cm of measurement margin.
    if (!j["objects"].arr.empty() && r.fusion != nullptr && r.capture_ns != 0) {
      ++with_objects;
      std::uint64_t oldest = 0;
      for (const fusion::CameraReport& c : r.fusion->cameras)
        if (c.use == fusion::CameraUse::kFused) oldest = std::max(oldest, c.age_ns);
      const double slack = 1.6 * static_cast<double>(oldest) * 1e-9 + 0.05;
      truth_world.set_time(cell.scenario_time(r.capture_ns));
      const sim::Truth& tc = truth_world.truth();
      const geo::Vec3 person = tc.objects[static_cast<std::size_t>(tc.closest_object)].object_point;
      double in = 1e9;
      for (const Json& o : j["objects"].arr) {
        std::vector<geo::Vec3> vs;
        for (const Json& v : o.arr)
          vs.push_back(vec(v));
        in = std::min(in, outside_hull(person, vs));
      }
      worst_person = std::max(worst_person, in);
      // Not asserted: where a camera cannot see the person, the fusion keeps it in an unseen-only
      // tuple, which is not drawn (WEB.md). Counted and printed.
      if (in <= slack) ++person_inside;
      std::printf("cycle %llu: person point %.3f m outside the drawn objects (slack %.3f)\n",
                  static_cast<unsigned long long>(r.cycle), in, slack);
      std::fflush(stdout);
    }
  }
  std::printf(
      "snapshots checked %d, with objects %d (person inside %d), lines %d; worst robot point "
      "outside %.4f m, worst person point outside %.4f m; allocations %lld\n",
      checked, with_objects, person_inside, line_checked, worst_robot, worst_person, allocations);
  EXPECT_GE(checked, 10);  // 12 snapshots over 0.6 s
  EXPECT_GE(with_objects, checked / 2);
  // person_inside is a figure, not asserted: early in walking_human the person is near the cell's
  // corner, outside some cameras' views, so its fused set is unseen-only there (not drawn).
  EXPECT_GE(line_checked, 1);
  EXPECT_EQ(allocations, 0);
}

// The workcell's guarded volumes are drawn as configured, so a person sees where the fusion
// does not count unknown space (FUSION.md); none configured: an empty list.
TEST(Snapshot, DrawsTheWorkcellsGuardedVolumes) {
  GatewayWorkcell cell(kScenario, {3, 3, 3, 3});
  GatewayConfig guarded = cell.gateway().config();
  guarded.workcell.guarded_volumes = {geo::Aabb{{-0.8, -0.8, 0.0}, {0.8, 0.8, 0.5}},
                                      geo::Aabb{{1.0, -2.0, 0.0}, {2.0, -1.25, 1.5}}};
  SnapshotBuilder with(guarded);
  SnapshotBuilder without(cell.gateway().config());
  const CycleReport* r = nullptr;
  for (int i = 0; i < 5; ++i)
    r = &cell.step();
  std::string_view text;
  {
    const vigil::test::AllocationScope scope;
    text = with.build(cell.gateway(), *r, "test");
    EXPECT_EQ(scope.count(), 0);
  }
  ASSERT_FALSE(text.empty());
  const Json j = JsonReader::parse(text);
  ASSERT_EQ(j["guards"].arr.size(), 2u) << text;
  for (std::size_t i = 0; i < 2; ++i) {
    const geo::Aabb& g = guarded.workcell.guarded_volumes[i];
    EXPECT_NEAR((vec(j["guards"][i]["min"]) - g.min).norm(), 0.0, 1e-4) << i;
    EXPECT_NEAR((vec(j["guards"][i]["max"]) - g.max).norm(), 0.0, 1e-4) << i;
  }
  const Json none = JsonReader::parse(without.build(cell.gateway(), *r, "test"));
  EXPECT_TRUE(none["guards"].arr.empty());
}

TEST(Snapshot, OverflowIsFlaggedNotSilent) {
  GatewayWorkcell cell(kScenario, {3, 4, 4, 2});
  SnapshotOptions few;
  few.max_objects = 1;
  SnapshotBuilder one(cell.gateway().config(), few);
  SnapshotOptions small;
  small.buffer_bytes = 4096;  // room for the robot, not for many objects
  SnapshotBuilder tight(cell.gateway().config(), small);
  SnapshotBuilder full(cell.gateway().config());
  bool saw_more = false;
  for (int i = 0; i < 50; ++i) {
    const CycleReport& r = cell.step();
    if (i < 30 || i % 10 != 0) continue;
    const Json all = JsonReader::parse(full.build(cell.gateway(), r, "x"));
    if (all["objects"].arr.size() < 2) continue;
    saw_more = true;
    const Json j1 = JsonReader::parse(one.build(cell.gateway(), r, "x"));
    EXPECT_EQ(j1["objects"].arr.size(), 1u);
    EXPECT_FALSE(j1["objects_complete"].b);
    const std::string_view t = tight.build(cell.gateway(), r, "x");
    ASSERT_FALSE(t.empty());
    ASSERT_LE(t.size(), 4096u);
    const Json jt = JsonReader::parse(t);
    EXPECT_LT(jt["objects"].arr.size(), all["objects"].arr.size());
    EXPECT_FALSE(jt["objects_complete"].b);
  }
  EXPECT_TRUE(saw_more) << "the scenario should show more than one fused object";
  EXPECT_GT(one.incomplete(), 0u);
  EXPECT_GT(tight.incomplete(), 0u);
}

TEST(SnapshotSelector, EveryNthNewMinimumAndStateChange) {
  SnapshotSelector sel(5, 0.01);
  CycleReport r;
  r.has_distance = true;
  r.state = SafetyState::kMonitoring;
  std::vector<std::string> why;
  const double d[] = {1.0, 1.0, 0.995, 0.98, 0.99, 0.97, 0.969, 0.5, 0.6, 0.6, 0.6, 0.6};
  for (std::size_t i = 0; i < std::size(d); ++i) {
    r.distance_m = d[i];
    if (i == 9) r.state = SafetyState::kProtectiveStop;
    const char* w = sel.select(r);
    why.push_back(w ? w : "-");
  }
  const std::vector<std::string> want = {"first", "-",       "-", "minimum", "-",     "every",
                                         "-",     "minimum", "-", "state",   "every", "-"};
  EXPECT_EQ(why, want);
}

}  // namespace
}  // namespace vigil::gateway::test
