// The allocation proof: vigil-cam's cycle (CameraCycle: capture from the simulated
// workcell, pipeline, encode, send, gateway messages) runs 1,200 frames per camera type after
// warm-up under a counting allocator, with the gateway switching the level at run time through
// every level 0..5 (200 frames each), and performs zero heap allocations. The colour camera runs
// at 160x120 here (an intrinsics override) so that the test stays quick in debug and sanitizer
// builds; allocation does not depend on the image size, and the native 640x480 colour camera is
// checked over a shorter run.
#define VIGIL_DEFINE_ALLOC_COUNTER  // the only definition in firmware_tests
#include "tests/support/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <array>
#include <fstream>
#include <sstream>

#include "firmware/camera_app/camera_cycle.hpp"
#include "hal/posix/manual_clock.hpp"
#include "hal/sim/scenario.hpp"
#include "hal/sim/sim_frame_source.hpp"
#include "hal/sim/world.hpp"
#include "hal/udp/memory_link.hpp"
#include "shared/wire/fragment.hpp"
#include "shared/wire/payload_control.hpp"
#include "shared/wire/receiver.hpp"

namespace vigil::firmware {
namespace {

std::string demo_text() {
  std::ifstream in(std::string(VIGIL_SOURCE_DIR) + "/hal/sim/scenarios/demo.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

sim::Scenario scenario(bool small_colour) {
  std::string text = demo_text();
  if (small_colour) {
    const std::string from = "look_at: [0, 0, 0.8], fps: 30, level: 3}";
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos);
    text.replace(at, from.size(),
                 "look_at: [0, 0, 0.8], fps: 30, level: 3, intrinsics: {width: 160, height: 120, "
                 "fx: 80, fy: 80, cx: 79.5, cy: 59.5}}");
  }
  return sim::parse_scenario(text, "demo.yaml",
                             std::string(VIGIL_SOURCE_DIR) + "/hal/sim/scenarios");
}

class TrajectoryRobot final : public RobotStateFallback {
 public:
  explicit TrajectoryRobot(const sim::SimFrameSource& s) : s_(s) {}
  bool joints_at(std::uint64_t capture_ns, pipeline::RobotJoints& out) override {
    out.dof = s_.robot_dof();
    s_.trajectory_joints(static_cast<double>(capture_ns) * 1e-9,
                         std::span<double>(out.q.data(), static_cast<std::size_t>(out.dof)));
    out.measured_ns = capture_ns;
    out.sequence = ++n_;
    return true;
  }

 private:
  const sim::SimFrameSource& s_;
  std::uint32_t n_ = 0;
};

// The gateway's end of the link: switches levels, and drains and checks what the camera sends.
class TestGateway {
 public:
  TestGateway(hal::LoopbackLink& link, std::uint16_t camera)
      : link_(link), camera_(camera), sender_(0, 99) {
    wire::EndpointConfig c;
    c.own_id = 0;
    c.expected_source = camera;
    c.allowed_types = ~std::uint64_t{0};
    c.limits.max_width = 640;
    c.limits.max_height = 480;
    c.limits.max_objects = 4096;
    c.limits.max_points_per_object = 1 << 20;
    c.limits.max_total_points = 1 << 20;
    endpoint_ = std::make_unique<wire::FixedEndpoint<4 << 20, 4096>>(c);
    buffer_.resize(65536);
    message_.resize(4096);
  }
  void configure(int level, std::uint32_t id) {
    wire::Configuration c;
    c.config_id = id;
    c.level = static_cast<std::uint8_t>(level);
    c.min_object_pixels = 5;
    c.depth_noise_factor = 4.0f;
    c.depth_min_margin_m = 0.03f;
    c.colour_threshold = 6.0f;
    const auto n = wire::encode_configuration(c, wire::payload_area(message_));
    ASSERT_TRUE(n.ok());
    const auto m =
        sender_.seal(wire::PayloadType::kConfiguration, camera_, 0, 0, message_, n.value);
    ASSERT_TRUE(m.ok());
    const auto f = wire::write_fragment(std::span(message_).first(m.value), 0, 1472, buffer_);
    ASSERT_TRUE(f.ok());
    ASSERT_EQ(link_.send(std::span(buffer_).first(f.value)).status, hal::LinkStatus::kOk);
  }
  // Receives everything waiting; counts messages per payload type.
  void drain() {
    for (;;) {
      const auto r = link_.receive(buffer_);
      if (r.status != hal::LinkStatus::kOk) break;
      const auto rec = endpoint_->receive(std::span(buffer_).first(r.size), 0);
      if (rec.fault != wire::Fault::kNone) ++faults;
      if (rec.message) ++by_type[static_cast<std::size_t>(rec.header.type) & 63];
    }
  }
  std::array<std::uint64_t, 64> by_type{};
  std::uint64_t faults = 0;

 private:
  hal::LoopbackLink& link_;
  std::uint16_t camera_;
  wire::Sender sender_;
  std::unique_ptr<wire::FixedEndpoint<4 << 20, 4096>> endpoint_;
  std::vector<std::byte> buffer_;
  std::vector<std::byte> message_;
};

void run_cycle(const std::string& camera_id, bool small_colour, int frames_per_level) {
  sim::World world(scenario(small_colour));
  posix::ManualClock clock;
  sim::SimSourceOptions so;
  so.ring_size = 4;
  so.pacing = false;
  so.background_frames = 1;
  so.max_frames = static_cast<std::uint64_t>(6 * frames_per_level + 10);
  sim::SimFrameSource source(world, camera_id, clock, so);
  const auto& model = source.camera();
  pipeline::PipelineCapacity cap;
  cap.max_objects = 64;
  cap.max_unseen_objects = 160;
  cap.max_pixels_per_object = model.intrinsics.width * model.intrinsics.height;
  pipeline::PipelineSettings settings;
  settings.level = 0;
  pipeline::CameraPipeline pipeline(model, world.robot_model(), world.scenario().monitored_volume,
                                    cap, settings);
  // Background from the empty cell (the firmware's start-up).
  const hal::CaptureResult first = source.dequeue(0);
  ASSERT_EQ(first.status, hal::CaptureStatus::kOk);
  for (int k = 0; !pipeline.learning_done(); ++k) {
    ASSERT_TRUE(source.render_background(static_cast<std::uint64_t>(k), *first.frame));
    const hal::Frame& f = *first.frame;
    if (f.kind == hal::FrameKind::kDepth) {
      pipeline.learn(pipeline::DepthFrame{f.width, f.height, f.range_m, f.confidence, f.amplitude});
    } else {
      pipeline.learn(pipeline::BayerFrame{f.width, f.height, f.bayer});
    }
  }
  pipeline.finish_learning();
  source.enqueue(*first.frame);

  hal::LoopbackPair pair(1472, 8192);
  CycleConfig cc;
  cc.camera_id = 7;
  cc.robot_dof = world.robot_model().dof;
  cc.dequeue_timeout_ns = 0;
  TrajectoryRobot robot(source);
  CameraCycle cycle(source, pair.a(), clock, pipeline, cap, cc, &robot, 8192);
  TestGateway gateway(pair.b(), 7);

  // Warm-up: a few frames at level 0.
  for (int i = 0; i < 5; ++i)
    ASSERT_EQ(cycle.run_once(), CycleOutcome::kFrame);
  gateway.drain();
  long long allocations = 0;
  for (int level = 0; level <= 5; ++level) {
    gateway.configure(level, static_cast<std::uint32_t>(100 + level));
    for (int i = 0; i < frames_per_level; ++i) {
      clock.advance(100'000'000);
      const test::AllocationScope scope;
      const CycleOutcome out = cycle.run_once();
      allocations += scope.count();
      ASSERT_EQ(out, CycleOutcome::kFrame) << camera_id << " level " << level << " frame " << i;
      gateway.drain();
    }
    ASSERT_NE(cycle.last_result(), nullptr);
    EXPECT_EQ(cycle.last_result()->level, level);
    EXPECT_EQ(cycle.config_id(), static_cast<std::uint32_t>(100 + level));
    EXPECT_GT(gateway.by_type[static_cast<std::size_t>(level)], 0u) << "level " << level;
  }
  EXPECT_EQ(allocations, 0) << camera_id;
  EXPECT_EQ(cycle.counters().configs_applied, 6u);
  EXPECT_EQ(cycle.counters().rejected_frames, 0u);
  EXPECT_EQ(cycle.counters().encode_errors, 0u);
  EXPECT_EQ(gateway.faults, 0u);
  EXPECT_GT(gateway.by_type[static_cast<std::size_t>(wire::PayloadType::kCameraStatus)],
            static_cast<std::uint64_t>(6 * frames_per_level) - 1);
  // Foreground thresholds (PROTOCOL.md 5.9): a depth camera sends them on entering level 1, then
  // at least once a second (a frame every 0.1 s here) while at levels 1..4; never at 0 or 5.
  const std::uint64_t thresholds =
      gateway.by_type[static_cast<std::size_t>(wire::PayloadType::kForegroundThresholds)];
  EXPECT_EQ(thresholds, cycle.counters().thresholds_sent);
  if (model.type == cam::SensorType::kPmd) {
    const auto periodic = static_cast<std::uint64_t>(4 * frames_per_level / 10);
    EXPECT_GE(thresholds, periodic);
    EXPECT_LE(thresholds, periodic + 4);
  } else {
    EXPECT_EQ(thresholds, 0u);
  }
  for (int level = 0; level <= 5; ++level) {
    EXPECT_EQ(cycle.counters().level_frames[level],
              static_cast<std::uint64_t>(frames_per_level + (level == 0 ? 5 : 0)));
  }
}

TEST(CycleAllocations, PmdEveryLevel1200FramesNoHeap) {
  run_cycle("pmd2", false, 200);
}

TEST(CycleAllocations, ColourEveryLevel1200FramesNoHeap) {
  run_cycle("col1", true, 200);
}

TEST(CycleAllocations, NativeColourEveryLevelNoHeap) {
  run_cycle("col2", false, 4);
}

}  // namespace
}  // namespace vigil::firmware
