// The simulator as a HAL frame source: its frames are the frames vigil-sim renders (same seed,
// time and camera: checked against the renderers driven directly, as vigil-sim drives them),
// pacing against a manual clock (waits, timeouts, drops), the ring (kNoBuffer, usage errors),
// the empty-cell background frames, the robot driven from outside, and zero heap allocations
// in dequeue/enqueue over 200 frames of each camera type.
#include "tests/support/alloc_counter.hpp"  // defined in test_world.cpp

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "hal/posix/manual_clock.hpp"
#include "hal/sim/render_colour.hpp"
#include "hal/sim/render_depth.hpp"
#include "hal/sim/rng.hpp"
#include "hal/sim/scenario.hpp"
#include "hal/sim/sim_frame_source.hpp"
#include "hal/sim/world.hpp"

namespace vigil::sim {
namespace {

Scenario demo() {
  return load_scenario(std::filesystem::path(VIGIL_SOURCE_DIR) / "hal/sim/scenarios/demo.yaml");
}

constexpr std::size_t kPmd2 = 1;  // demo camera indices
constexpr std::size_t kCol1 = 2;

// Frame k of camera `index` rendered the way vigil-sim renders it: its own world and renderer,
// seed frame_seed(scenario seed, index, k), world time k / fps.
struct Reference {
  std::vector<float> range, amplitude;
  std::vector<std::uint8_t> valid, raw;
  std::vector<std::uint16_t> truth;
};

class ReferenceCamera {
 public:
  ReferenceCamera(World& world, std::size_t index)
      : world_(world), index_(index), model_(world.cameras()[index]) {
    if (model_.type == cam::SensorType::kPmd) {
      depth_.emplace(model_, world.scene(), PmdNoise{});
    } else {
      colour_.emplace(model_, world.scene(), ColourNoise{});
    }
  }

  // scene == nullptr: the world at t = k / fps; seed_index: the frame index of the seed.
  Reference render(std::uint64_t k, const Scene* scene, std::uint64_t seed_index) {
    const int w = model_.intrinsics.width, h = model_.intrinsics.height;
    const std::size_t n = static_cast<std::size_t>(w) * h;
    const double t = static_cast<double>(k) / model_.fps;
    if (scene == nullptr) {
      world_.set_time(t);
      scene = &world_.scene();
    }
    const std::uint64_t seed =
        frame_seed(world_.scenario().seed, static_cast<std::uint32_t>(index_), seed_index);
    Reference r;
    r.truth.resize(n);
    if (depth_) {
      r.range.resize(n);
      r.amplitude.resize(n);
      r.valid.resize(n);
      depth_->render(*scene, seed, {w, h, r.range, r.amplitude, r.valid, r.truth});
    } else {
      r.raw.resize(n);
      colour_->render(*scene, seed, t, {w, h, r.raw, r.truth});
    }
    return r;
  }

 private:
  World& world_;
  std::size_t index_;
  cam::CameraModel model_;
  std::optional<DepthRenderer> depth_;
  std::optional<ColourRenderer> colour_;
};

bool same_bits(std::span<const float> a, std::span<const float> b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

void expect_frame_equals(const hal::Frame& f, const Reference& r,
                         std::span<const std::uint16_t> truth) {
  if (f.kind == hal::FrameKind::kDepth) {
    EXPECT_TRUE(same_bits(f.range_m, r.range));
    EXPECT_TRUE(same_bits(f.amplitude, r.amplitude));
    ASSERT_EQ(f.confidence.size(), r.valid.size());
    for (std::size_t i = 0; i < r.valid.size(); ++i)
      ASSERT_EQ(f.confidence[i], r.valid[i] != 0 ? 255 : 0) << "pixel " << i;
  } else {
    EXPECT_TRUE(std::equal(f.bayer.begin(), f.bayer.end(), r.raw.begin(), r.raw.end()));
  }
  EXPECT_TRUE(std::equal(truth.begin(), truth.end(), r.truth.begin(), r.truth.end()));
}

long count_ids(std::span<const std::uint16_t> truth, std::uint16_t lo) {
  return std::count_if(truth.begin(), truth.end(), [&](std::uint16_t id) { return id >= lo; });
}

TEST(SimFrameSource, UnknownCameraIsNamedWithTheScenariosCameras) {
  World world(demo());
  posix::ManualClock clock;
  try {
    SimFrameSource source(world, "pmd9", clock);
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("no camera 'pmd9'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("(its cameras: pmd1, pmd2, col1, col2)"), std::string::npos) << msg;
  }
}

TEST(SimFrameSource, PmdFramesAreTheSimulatorsFrames) {
  World world(demo());
  World reference(demo());
  ReferenceCamera ref(reference, kPmd2);
  posix::ManualClock clock(5'000'000'000);
  SimSourceOptions o;
  o.pacing = false;
  SimFrameSource source(world, "pmd2", clock, o);
  const hal::SourceInfo& info = source.info();
  EXPECT_EQ(info.kind, hal::FrameKind::kDepth);
  EXPECT_EQ(info.width, 160);
  EXPECT_EQ(info.height, 120);
  EXPECT_EQ(info.fps, 10.0);
  EXPECT_EQ(info.ring_size, 4);
  EXPECT_EQ(info.backend, "sim");
  EXPECT_EQ(source.frame_count(), 200u);  // 20 s at 10 fps, as vigil-sim renders the demo
  EXPECT_EQ(source.camera_index(), kPmd2);
  for (std::uint64_t k = 0; k < 12; ++k) {
    const hal::CaptureResult r = source.dequeue(0);
    ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
    EXPECT_EQ(r.frame->sequence, k);
    EXPECT_EQ(r.frame->capture_ns, 5'000'000'000u + k * 100'000'000u);
    EXPECT_EQ(r.frame->flags, 0u);
    if (k % 5 == 0) {  // every fifth: the robot and the person move in between
      expect_frame_equals(*r.frame, ref.render(k, nullptr, k), source.truth(*r.frame));
      EXPECT_GT(count_ids(source.truth(*r.frame), kTruthRobot), 0);
    }
    source.enqueue(*r.frame);
  }
  EXPECT_EQ(source.stats().captured, 12u);
  EXPECT_EQ(source.stats().dropped, 0u);
  EXPECT_EQ(clock.sleeps(), 0u);  // pacing off
}

TEST(SimFrameSource, ColourFramesAreTheSimulatorsFrames) {
  World world(demo());
  World reference(demo());
  ReferenceCamera ref(reference, kCol1);
  posix::ManualClock clock;
  SimSourceOptions o;
  o.pacing = false;
  o.max_frames = 3;
  o.ring_size = 2;
  SimFrameSource source(world, "col1", clock, o);
  EXPECT_EQ(source.info().kind, hal::FrameKind::kBayer);
  EXPECT_EQ(source.info().width, 640);
  EXPECT_EQ(source.info().fps, 30.0);
  for (std::uint64_t k = 0; k < 3; ++k) {
    const hal::CaptureResult r = source.dequeue(0);
    ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
    EXPECT_EQ(r.frame->pattern, hal::BayerPattern::kRggb);
    EXPECT_EQ(r.frame->capture_ns,
              static_cast<std::uint64_t>(std::llround(static_cast<double>(k) / 30.0 * 1e9)));
    if (k != 1) {
      expect_frame_equals(*r.frame, ref.render(k, nullptr, k), source.truth(*r.frame));
    }
    source.enqueue(*r.frame);
  }
  EXPECT_EQ(source.dequeue(0).status, hal::CaptureStatus::kEnd);  // max_frames
  EXPECT_EQ(source.dequeue(0).status, hal::CaptureStatus::kEnd);
}

TEST(SimFrameSource, PacingWaitsTimesOutAndDrops) {
  World world(demo());
  posix::ManualClock clock(0);
  SimSourceOptions o;
  o.start_ns = 1'000'000'000;
  SimFrameSource source(world, "pmd1", clock, o);
  hal::CaptureResult r = source.dequeue(10'000'000'000);
  ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
  EXPECT_EQ(clock.now_ns(), 1'000'000'000u);  // slept until the exposure
  EXPECT_EQ(r.frame->capture_ns, 1'000'000'000u);
  source.enqueue(*r.frame);

  r = source.dequeue(40'000'000);  // frame 1 is due in 100 ms: 40 ms is not enough
  EXPECT_EQ(r.status, hal::CaptureStatus::kTimeout);
  EXPECT_EQ(r.frame, nullptr);
  EXPECT_EQ(clock.now_ns(), 1'040'000'000u);
  r = source.dequeue(100'000'000);
  ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
  EXPECT_EQ(r.frame->sequence, 1u);
  EXPECT_EQ(clock.now_ns(), 1'100'000'000u);
  source.enqueue(*r.frame);

  // The consumer stalls for half a second: frames 2..6 came and went; 7 is the newest.
  clock.set(source.capture_ns(7) + 1);
  r = source.dequeue(0);
  ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
  EXPECT_EQ(r.frame->sequence, 7u);
  EXPECT_EQ(r.frame->flags, hal::frame_flag::kAfterDrop);
  EXPECT_EQ(source.stats().dropped, 5u);
  source.enqueue(*r.frame);
  r = source.dequeue(1'000'000'000);
  ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
  EXPECT_EQ(r.frame->sequence, 8u);
  EXPECT_EQ(r.frame->flags, 0u);
  EXPECT_EQ(source.stats().captured, 4u);
  source.enqueue(*r.frame);
}

TEST(SimFrameSource, RingRunsOutAndRejectsForeignFrames) {
  World world(demo());
  posix::ManualClock clock;
  SimSourceOptions o;
  o.pacing = false;
  o.ring_size = 2;
  SimFrameSource source(world, "pmd1", clock, o);
  const hal::CaptureResult a = source.dequeue(0);
  const hal::CaptureResult b = source.dequeue(0);
  ASSERT_EQ(a.status, hal::CaptureStatus::kOk);
  ASSERT_EQ(b.status, hal::CaptureStatus::kOk);
  EXPECT_NE(a.frame, b.frame);
  EXPECT_EQ(source.dequeue(0).status, hal::CaptureStatus::kNoBuffer);
  hal::Frame copy = *a.frame;
  source.enqueue(copy);  // not a buffer of the ring
  EXPECT_EQ(source.usage_errors(), 1u);
  EXPECT_TRUE(source.truth(copy).empty());
  EXPECT_EQ(source.dequeue(0).status, hal::CaptureStatus::kNoBuffer);
  source.enqueue(*a.frame);
  source.enqueue(*a.frame);  // twice
  EXPECT_EQ(source.usage_errors(), 2u);
  const hal::CaptureResult c = source.dequeue(0);
  ASSERT_EQ(c.status, hal::CaptureStatus::kOk);
  EXPECT_EQ(c.frame->sequence, 2u);  // kNoBuffer consumed no frame
  EXPECT_EQ(c.frame->flags, 0u);
}

TEST(SimFrameSource, BackgroundFramesShowTheEmptyCell) {
  World world(demo());
  World reference(demo());
  ReferenceCamera ref(reference, 0);
  posix::ManualClock clock;
  SimSourceOptions o;
  o.pacing = false;
  o.background_frames = 3;
  o.max_frames = 1;
  SimFrameSource source(world, "pmd1", clock, o);
  EXPECT_EQ(source.frame_count(), 4u);
  EXPECT_DOUBLE_EQ(source.scenario_time(0), -0.3);
  EXPECT_EQ(source.scenario_time(3), 0.0);
  const Scene empty;
  std::vector<float> first_range;
  for (std::uint64_t k = 0; k < 3; ++k) {
    const hal::CaptureResult r = source.dequeue(0);
    ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
    EXPECT_EQ(r.frame->sequence, k);
    const auto truth = source.truth(*r.frame);
    EXPECT_EQ(count_ids(truth, kTruthRobot), 0) << "no robot, no objects in the empty cell";
    expect_frame_equals(*r.frame, ref.render(k, &empty, kBackgroundSeedBase + k), truth);
    if (k == 0) first_range.assign(r.frame->range_m.begin(), r.frame->range_m.end());
    if (k == 1) {
      EXPECT_FALSE(same_bits(r.frame->range_m, first_range)) << "fresh noise per frame";
    }
    source.enqueue(*r.frame);
  }
  const hal::CaptureResult r = source.dequeue(0);  // the scenario's frame 0
  ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
  EXPECT_EQ(r.frame->sequence, 3u);
  expect_frame_equals(*r.frame, ref.render(0, nullptr, 0), source.truth(*r.frame));
  EXPECT_GT(count_ids(source.truth(*r.frame), kTruthRobot), 0);

  // render_background on a lent frame: the same empty-cell frame as background frame 1.
  ASSERT_TRUE(source.render_background(1, *r.frame));
  expect_frame_equals(*r.frame, ref.render(1, &empty, kBackgroundSeedBase + 1),
                      source.truth(*r.frame));
  EXPECT_EQ(r.frame->sequence, 3u);  // bookkeeping kept
  hal::Frame copy = *r.frame;
  EXPECT_FALSE(source.render_background(0, copy));
  EXPECT_EQ(source.usage_errors(), 1u);
  source.enqueue(*r.frame);
  EXPECT_EQ(source.dequeue(0).status, hal::CaptureStatus::kEnd);
}

TEST(SimFrameSource, TheRobotCanBeDrivenFromOutside) {
  World world(demo());
  World reference(demo());
  ReferenceCamera ref(reference, 0);
  posix::ManualClock clock;
  SimSourceOptions o;
  o.pacing = false;
  SimFrameSource source(world, "pmd1", clock, o);
  ASSERT_EQ(source.robot_dof(), 6);
  std::vector<double> q(6), want(6);
  source.trajectory_joints(6.0, q);
  reference.trajectory_joints(6.0, want);
  EXPECT_EQ(q, want);

  std::vector<double> held = {-1.0, 0.2, 1.5, 0.3, -0.4, 0.0};  // not on the trajectory at t = 0
  ASSERT_TRUE(source.set_robot_joints(held));
  hal::CaptureResult r = source.dequeue(0);
  ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
  reference.set_joint_state(held);
  expect_frame_equals(*r.frame, ref.render(0, nullptr, 0), source.truth(*r.frame));
  source.enqueue(*r.frame);

  std::vector<double> beyond = held;
  beyond[1] = 3.0;  // joint_2 is limited to +-2.4 rad
  EXPECT_FALSE(source.set_robot_joints(beyond));
  EXPECT_NE(source.last_error().find("joint_2"), std::string_view::npos) << source.last_error();
  EXPECT_FALSE(source.set_robot_joints(std::vector<double>(5, 0.0)));
  EXPECT_NE(source.last_error().find("expected 6"), std::string_view::npos) << source.last_error();
  r = source.dequeue(0);  // still the held state
  ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
  expect_frame_equals(*r.frame, ref.render(1, nullptr, 1), source.truth(*r.frame));
  source.enqueue(*r.frame);

  source.follow_trajectory();
  reference.follow_trajectory();
  r = source.dequeue(0);
  ASSERT_EQ(r.status, hal::CaptureStatus::kOk);
  expect_frame_equals(*r.frame, ref.render(2, nullptr, 2), source.truth(*r.frame));
  source.enqueue(*r.frame);
}

// 200 frames through dequeue/enqueue with pacing on a manual clock and the robot driven from
// outside every frame: no heap allocation after construction.
// The colour camera is made 160x120 (an intrinsics override, as a scenario may give): the code
// path is the colour one, at a sixteenth of the debug build's rendering time.
void expect_no_allocations(const char* camera) {
  Scenario sc = demo();
  for (CameraSpec& c : sc.cameras) {
    if (c.type != cam::SensorType::kColour) continue;
    c.intrinsics.width = 160;
    c.intrinsics.height = 120;
    c.intrinsics.fx = c.intrinsics.fy = 80.0;
    c.intrinsics.cx = 79.5;
    c.intrinsics.cy = 59.5;
  }
  World world(std::move(sc));
  posix::ManualClock clock;
  SimSourceOptions o;
  o.background_frames = 2;
  SimFrameSource source(world, camera, clock, o);
  std::vector<double> q(static_cast<std::size_t>(source.robot_dof()));
  long long allocations = 0;
  std::uint64_t frames = 0;
  for (int k = 0; k < 200; ++k) {
    source.trajectory_joints(source.scenario_time(static_cast<std::uint64_t>(k)), q);
    const vigil::test::AllocationScope scope;
    const bool held = source.set_robot_joints(q);
    const hal::CaptureResult r = source.dequeue(1'000'000'000);
    if (r.status == hal::CaptureStatus::kOk) {
      ++frames;
      if (k == 1) source.render_background(5, *r.frame);
      source.enqueue(*r.frame);
    }
    allocations += scope.count();
    ASSERT_TRUE(held);
    ASSERT_EQ(r.status, hal::CaptureStatus::kOk) << camera << " frame " << k;
  }
  EXPECT_EQ(allocations, 0) << camera;
  EXPECT_EQ(source.info().width, 160);
  EXPECT_EQ(frames, 200u);
  // The counter is live: construction allocates.
  const vigil::test::AllocationScope startup;
  const SimFrameSource another(world, camera, clock, o);
  EXPECT_GT(startup.count(), 0);
}

TEST(SimFrameSource, PmdDequeueEnqueueAllocateNothing) {
  expect_no_allocations("pmd1");
}

TEST(SimFrameSource, ColourDequeueEnqueueAllocateNothing) {
  expect_no_allocations("col2");
}

}  // namespace
}  // namespace vigil::sim
