// Gateway completion on the simulated demo workcell, through the real wire path (the camera
// pipeline at its level, LevelEncoder, the shared/wire decoders inside CameraCompleter):
//  - levels 0..4, both camera kinds: the occupancy built at the gateway contains every visible
//    true object surface point (sampled on the simulator's primitives) whose pixel the
//    segmentation did not leave as background (A.a's own misses are issue 3's proof, not
//    completion's), at the true robot state of the capture time;
//  - levels 1..3 without a robot state (no B.a on either side): every hull the camera itself
//    builds at level 4 from the same frame lies inside one gateway piece (same or containing).
//    Except the camera's capacity-overflow objects (flag kMerged: several components merged,
//    whose tiles span the gaps between them): the gateway labels the rebuilt image afresh, and
//    where a detected object lies between the merged unseen parts its pixels keep their measured
//    cones instead of the camera's over-wide merged one (every pixel stays covered as measured:
//    the truth tests above). They are counted and printed.
#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "shared/pipeline/unseen_space.hpp"
#include "tests/gateway/completion/completion_rig.hpp"

namespace vigil::completion::test {
namespace {

// Release: more frames; Debug and sanitizers run the simulator 10-30x slower.
// The second PMD and colour camera only there; fewer samples needed to call a run not vacuous.
#if defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__) && !defined(__aarch64__)
constexpr bool kFullRuns = true;
constexpr int kDepthFrames = 100;
constexpr int kColourFrames = 30;
constexpr long kMinChecked = 50;
#else
constexpr bool kFullRuns = false;
constexpr int kDepthFrames = 4;
constexpr int kColourFrames = 2;
constexpr long kMinChecked = 10;
#endif

constexpr std::size_t kPmd1 = 0;
constexpr std::size_t kPmd2 = 1;  // sees the person at up to 5 m: often all invalid rays
constexpr std::size_t kCol1 = 2;
constexpr std::size_t kCol2 = 3;

// Frames spread over the run (the person walks in at 2-5 s and stands by the robot at 5-12 s).
std::vector<std::uint64_t> frames_for(const Rig& rig, int count) {
  std::vector<std::uint64_t> ks;
  const double duration = rig.world.scenario().duration_s;
  for (int i = 0; i < count; ++i) {
    const double t = 1.0 + (duration - 2.0) * i / std::max(1, count - 1);
    ks.push_back(static_cast<std::uint64_t>(t * rig.cam.fps()));
  }
  return ks;
}

struct TruthStats {
  long samples = 0;      // visible object surface points
  long checked = 0;      // of which the segmentation saw (not background)
  long shadow_only = 0;  // covered only by robot-shadow pieces (allowed: principle 2)
  long failures = 0;
  long merged_objects = 0;  // objects the camera sent flagged kMerged (levels 2, 3)
};

TruthStats truth_run(std::size_t camera, int level, int frames, int camera_pixels_per_object = 0) {
  Rig rig(camera, level, camera_pixels_per_object);
  if (level == 0) rig.learn_gateway();
  std::mt19937 rng(static_cast<std::uint32_t>(100 + 10 * camera + static_cast<std::size_t>(level)));
  TruthStats st;
  for (const std::uint64_t k : frames_for(rig, frames)) {
    rig.render(k);
    // Camera side; its A.a classes (levels 1..4) are the reference for "seen by A.a".
    const pipeline::FrameResult& r = rig.process_current(k);
    EXPECT_TRUE(r.ok);
    for (const wire::ObjectEntry& o : r.objects)
      st.merged_objects += (o.flags & wire::object_flag::kMerged) != 0;
    std::vector<std::uint8_t> camera_classes(r.classes.pixels.begin(), r.classes.pixels.end());
    const pipeline::EncodedPayload e = rig.encode(r);
    const fusion::CameraOccupancy& occ =
        rig.completer->complete(e.type, std::span<const std::byte>(rig.payload.data(), e.size),
                                rig.joints.measured_ns, &rig.joints);
    EXPECT_TRUE(occ.valid) << to_string(rig.completer->last_error());
    EXPECT_EQ(occ.level, level);
    EXPECT_EQ(occ.robot_sequence, rig.joints.sequence);
    // Level 0: the gateway's own A.a.
    const pipeline::ImageView<const std::uint8_t> seg =
        level == 0 ? rig.completer->segmentation()
                   : pipeline::ImageView<const std::uint8_t>(rig.cam.width(), rig.cam.height(),
                                                             camera_classes);
    EXPECT_TRUE(seg.same_shape(rig.cam.width(), rig.cam.height()));
    for (const SurfaceSample& s : visible_object_points(rig.world.scene(), rig.model, rng, 150)) {
      ++st.samples;
      if (seg.at(s.x, s.y) == pipeline::kBackground) continue;  // A.a's miss (issue 3's proof)
      ++st.checked;
      const Cover c = covering(occ, s.p);
      if (!c.any) {
        if (st.failures++ < 5)
          ADD_FAILURE() << "camera " << camera << " level " << level << " frame " << k
                        << ": surface point " << s.p.transpose() << " (pixel " << s.x << ", " << s.y
                        << ") in no piece";
      } else if (!c.unknown_or_unseen) {
        ++st.shadow_only;
      }
    }
  }
  std::printf(
      "camera %zu level %d: %ld visible surface points, %ld seen by A.a, %ld only in "
      "robot shadow, %ld in no piece; %ld merged objects received\n",
      camera, level, st.samples, st.checked, st.shadow_only, st.failures, st.merged_objects);
  return st;
}

void expect_truth(std::size_t camera, int level) {
  const TruthStats st = truth_run(camera, level, camera < 2 ? kDepthFrames : kColourFrames);
  EXPECT_EQ(st.failures, 0);
  EXPECT_GT(st.checked, kMinChecked);  // not vacuous
}

TEST(CompletionTruth, Pmd1Level0) {
  expect_truth(kPmd1, 0);
}
TEST(CompletionTruth, Pmd1Level1) {
  expect_truth(kPmd1, 1);
}
TEST(CompletionTruth, Pmd1Level2) {
  expect_truth(kPmd1, 2);
}
TEST(CompletionTruth, Pmd1Level3) {
  expect_truth(kPmd1, 3);
}
TEST(CompletionTruth, Pmd1Level4) {
  expect_truth(kPmd1, 4);
}
TEST(CompletionTruth, Col1Level0) {
  expect_truth(kCol1, 0);
}
TEST(CompletionTruth, Col1Level1) {
  expect_truth(kCol1, 1);
}
TEST(CompletionTruth, Col1Level2) {
  if (!kFullRuns) GTEST_SKIP() << "release builds only (the simulator is slow here)";
  expect_truth(kCol1, 2);
}
TEST(CompletionTruth, Col1Level3) {
  if (!kFullRuns) GTEST_SKIP() << "release builds only (the simulator is slow here)";
  expect_truth(kCol1, 3);
}
TEST(CompletionTruth, Col1Level4) {
  expect_truth(kCol1, 4);
}
// Objects larger than the camera's list capacity go out as their silhouette corners (kMerged):
// the gateway fills the silhouette, and still nothing true is outside the pieces.
TEST(CompletionTruth, ReducedPixelListsLevels2And3) {
  for (const std::size_t camera : {kPmd1, kCol1}) {
    if (camera == kCol1 && !kFullRuns) continue;  // slow simulator: PMD only
    for (const int level : {2, 3}) {
      const TruthStats st =
          truth_run(camera, level, camera < 2 ? kDepthFrames / 2 : kColourFrames / 2, 100);
      EXPECT_EQ(st.failures, 0);
      EXPECT_GT(st.checked, kMinChecked);
      EXPECT_GT(st.merged_objects, 0) << "the reduced lists were exercised";
    }
  }
}

TEST(CompletionTruth, Pmd2Levels0To4) {
  if (!kFullRuns) GTEST_SKIP() << "release builds only (the simulator is slow here)";
  for (int level = 0; level <= 4; ++level)
    expect_truth(kPmd2, level);
}
TEST(CompletionTruth, Col2Levels0To4) {
  if (!kFullRuns) GTEST_SKIP() << "release builds only (the simulator is slow here)";
  for (int level = 0; level <= 4; ++level)
    expect_truth(kCol2, level);
}

// Levels 1..3 against the camera's own level-4 hulls of the same frame, without B.a on either
// side: each camera hull lies in one gateway piece (vertices within 0.1 mm: float on the wire).
void expect_equivalent(std::size_t camera, int level) {
  Rig rig(camera, level);
  long hulls = 0, contained = 0, identical_counts = 0, frames = 0, merged = 0;
  for (const std::uint64_t k : frames_for(rig, camera < 2 ? kDepthFrames : kColourFrames)) {
    rig.render(k);
    rig.set_level(4);
    const pipeline::FrameResult& ref = rig.process_with(k, nullptr);
    ASSERT_TRUE(ref.ok);
    std::vector<std::vector<Vec3>> camera_hulls;
    std::vector<wire::ObjectEntry> camera_entries(ref.objects.begin(), ref.objects.end());
    for (const geo::Polytope* h : ref.hulls)
      camera_hulls.emplace_back(h->vertices().begin(), h->vertices().end());
    rig.set_level(level);
    const fusion::CameraOccupancy& occ = rig.camera_then_gateway(k, nullptr);
    ASSERT_TRUE(occ.valid) << to_string(rig.completer->last_error());
    EXPECT_EQ(occ.robot_sequence, wire::kNoRobotState);
    ++frames;
    // Outside pieces (6 at most) are the gateway's own addition.
    identical_counts += occ.pieces.size() >= camera_hulls.size() &&
                        occ.pieces.size() <= camera_hulls.size() + pipeline::kMaxUnseenPieces;
    for (std::size_t i = 0; i < camera_hulls.size(); ++i) {
      if ((camera_entries[i].flags & wire::object_flag::kMerged) != 0) {
        ++merged;
        continue;
      }
      ++hulls;
      bool inside = false;
      for (const fusion::Piece& p : occ.pieces) {
        inside = std::all_of(camera_hulls[i].begin(), camera_hulls[i].end(),
                             [&](const Vec3& v) { return p.hull->contains(v, 1e-4); });
        if (inside) break;
      }
      contained += inside;
      if (!inside && hulls - contained <= 3)
        ADD_FAILURE() << "camera " << camera << " level " << level << " frame " << k << ": hull "
                      << i << " of " << camera_hulls.size() << " (kind "
                      << static_cast<int>(camera_entries[i].kind) << ", flags "
                      << static_cast<int>(camera_entries[i].flags) << ", " << camera_hulls[i].size()
                      << " vertices) is in no gateway piece";
    }
  }
  std::printf(
      "camera %zu level %d: %ld camera level-4 hulls over %ld frames, %ld inside one "
      "gateway piece (%ld overflow-merged hulls not compared); piece counts alike in %ld "
      "frames\n",
      camera, level, hulls, frames, contained, merged, identical_counts);
  EXPECT_EQ(contained, hulls);
  EXPECT_GT(hulls, frames);  // not vacuous
}

TEST(CompletionEquivalence, Pmd1Level1) {
  expect_equivalent(kPmd1, 1);
}
TEST(CompletionEquivalence, Pmd1Level2) {
  expect_equivalent(kPmd1, 2);
}
TEST(CompletionEquivalence, Pmd1Level3) {
  expect_equivalent(kPmd1, 3);
}
TEST(CompletionEquivalence, Col1Level1) {
  expect_equivalent(kCol1, 1);
}
TEST(CompletionEquivalence, Col1Level2) {
  if (!kFullRuns) GTEST_SKIP() << "release builds only (the simulator is slow here)";
  expect_equivalent(kCol1, 2);
}
TEST(CompletionEquivalence, Col1Level3) {
  if (!kFullRuns) GTEST_SKIP() << "release builds only (the simulator is slow here)";
  expect_equivalent(kCol1, 3);
}
TEST(CompletionEquivalence, Pmd2Levels1To3) {
  if (!kFullRuns) GTEST_SKIP() << "release builds only (the simulator is slow here)";
  for (int level = 1; level <= 3; ++level)
    expect_equivalent(kPmd2, level);
}

}  // namespace
}  // namespace vigil::completion::test
