#pragma once
// An in-process workcell for the gateway's truth tests: the simulated world (hal/sim), one
// real camera firmware cycle per scenario camera (firmware/camera_app CameraCycle on the sim
// frame source, at the scenario's level) sending over real loopback UDP to the real Gateway,
// and the controller's end of the link (shared/controller) over a socketpair carrying
// struct can_frame. One manual clock drives everything in lockstep: each step the controller
// sends the trajectory's joints, every camera processes the frames due, the gateway runs one
// cycle. A second world gives the ground truth at the time the limit was sent.
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "firmware/camera_app/camera_cycle.hpp"
#include "gateway/service/gateway.hpp"
#include "hal/board/board_config.hpp"
#include "hal/can/socketcan_transport.hpp"
#include "hal/posix/manual_clock.hpp"
#include "hal/sim/sim_frame_source.hpp"
#include "hal/sim/world.hpp"
#include "hal/udp/udp_link.hpp"
#include "shared/camera/calibration_digest.hpp"
#include "shared/camera/workcell_digest.hpp"
#include "shared/controller/controller_end.hpp"
#include "shared/pipeline/camera_pipeline.hpp"
#include "shared/wire/fragment.hpp"
#include "shared/wire/message.hpp"

namespace vigil::gateway::test {

inline ssm::SsmParameters test_ssm() {
  ssm::SsmParameters p;
  p.max_tool_speed_mps = 2.0;
  p.reach_m = 2.0;
  p.stopping[0] = {0.5, 0.4, 0.45};
  p.stopping[1] = {1.0, 0.5, 0.6};
  p.stopping_count = 2;
  return p;
}

struct SimCamera {
  std::unique_ptr<sim::SimFrameSource> source;
  std::unique_ptr<pipeline::CameraPipeline> pipeline;
  std::unique_ptr<hal::UdpLink> link;
  std::unique_ptr<firmware::CameraCycle> cycle;
  firmware::CycleConfig config;
  pipeline::PipelineCapacity capacity;
};

// Whether datagram d is a valid fragment, and the first fragment (which holds the message header,
// with its type) of a message of payload type t; h: its fragment header.
inline bool first_fragment_of(std::span<const std::byte> d, wire::PayloadType t,
                              wire::FragmentHeader& h) {
  std::span<const std::byte> slice;
  return wire::parse_fragment(d, h, slice) == wire::Error::kOk && h.index == 0 &&
         slice.size() > wire::msg_layout::kType &&
         std::to_integer<unsigned>(slice[wire::msg_layout::kType]) == static_cast<unsigned>(t);
}

// Forwards every datagram of a camera's link except the fragments of messages of one payload type
// while `drop` is set (the message header, with its type, is at the start of fragment 0, which
// the sender sends first): lost on the network, as far as the camera knows.
class MessageDropper final : public hal::DatagramLink {
 public:
  MessageDropper(hal::DatagramLink& inner, wire::PayloadType type) : inner_(inner), type_(type) {}
  hal::LinkResult send(std::span<const std::byte> d) override {
    wire::FragmentHeader h;
    std::span<const std::byte> slice;
    if (drop && wire::parse_fragment(d, h, slice) == wire::Error::kOk) {
      if (first_fragment_of(d, type_, h)) dropping_.insert(h.sequence);
      if (dropping_.count(h.sequence) != 0) {
        ++dropped;
        return {hal::LinkStatus::kOk, d.size()};
      }
    }
    return inner_.send(d);
  }
  hal::LinkResult receive(std::span<std::byte> buffer) override { return inner_.receive(buffer); }
  std::size_t max_datagram() const override { return inner_.max_datagram(); }
  const hal::LinkStats& stats() const override { return inner_.stats(); }
  std::string_view last_error() const override { return inner_.last_error(); }

  bool drop = true;
  long dropped = 0;

 private:
  hal::DatagramLink& inner_;
  wire::PayloadType type_;
  std::set<std::uint32_t> dropping_;
};

class GatewayWorkcell {
 public:
  static constexpr std::uint64_t kStartNs = 100'000'000'000;  // room for frames before t = 0

  // levels: overrides the scenario's camera levels (empty: the scenario's).
  explicit GatewayWorkcell(const std::string& scenario_path, std::vector<int> levels = {})
      : scenario_path_(scenario_path),
        world_(sim::load_scenario(scenario_path)),
        truth_world_(sim::load_scenario(scenario_path)),
        clock_(kStartNs - preroll_ns(world_)) {
    const sim::Scenario& sc = world_.scenario();
    const board::BoardConfig brd =
        board::load_board(std::string(VIGIL_SOURCE_DIR) + "/boards/sim-host/board.yaml");
    GatewayConfig g;
    g.path = scenario_path;
    g.listen = {{127, 0, 0, 1}, 0};
    g.cycle_s = 0.01;
    g.workcell = sim::workcell_of(sc);
    g.workcell_digest = cam::workcell_digest(g.workcell);
    g.ssm = test_ssm();
    g.controller.transport = Transport::kSocketCan;
    g.controller.device = "test-can";
    g.controller.receive_timeout_s = 0.035;
    g.fail_safe.recovery_s = 0.0;
    for (std::size_t i = 0; i < sc.cameras.size(); ++i) {
      GatewayCamera c;
      c.file.id = sc.cameras[i].id;
      c.file.node_id = static_cast<std::uint16_t>(i + 1);
      c.file.model = world_.cameras()[i];
      c.level = i < levels.size() ? levels[i] : sc.cameras[i].level;
      c.file.level = c.level;
      c.capacity = brd.capacities(c.file.model.type);
      c.max_datagram = brd.max_datagram;
      // Level 0: the gateway learns the background from the camera's first raw frames, which
      // show the empty cell (commissioning; the sim source renders them before t = 0).
      c.learn_background_at_start = c.level == 0;
      g.cameras.push_back(std::move(c));
    }
    int sv[2];
    EXPECT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK, 0, sv), 0);
    gateway_can_ = hal::SocketCanTransport::from_fd(sv[0], "test-can");
    controller_can_ = hal::SocketCanTransport::from_fd(sv[1], "test-ctl");
    gateway_ = std::make_unique<Gateway>(g, *gateway_can_, clock_, 0x4242);
    for (std::size_t i = 0; i < sc.cameras.size(); ++i)
      add_camera(i, g.cameras[i], brd);
  }

  // Level-0 cameras first send empty-cell frames for the gateway to learn from, one per frame
  // period before t = 0 (scenario time 0 is kStartNs): the clock starts that much earlier.
  static std::uint64_t preroll_ns(const sim::World& w) {
    std::uint64_t longest = 0;
    for (std::size_t i = 0; i < w.scenario().cameras.size(); ++i) {
      if (w.scenario().cameras[i].level != 0) continue;
      const cam::CameraModel& m = w.cameras()[i];
      pipeline::CameraPipeline probe(m, w.robot_model(), w.scenario().monitored_volume,
                                     pipeline::PipelineCapacity{}, {});
      longest = std::max(longest, static_cast<std::uint64_t>(
                                      std::llround((probe.learning_frames() + 1) * 1e9 / m.fps)));
    }
    return longest;
  }

  // One gateway period: the controller speaks, cameras process due frames, the gateway cycles.
  const CycleReport& step() {
    clock_.advance(10'000'000);
    send_joints();
    for (SimCamera& c : cameras_) {
      for (int k = 0; k < 8; ++k) {
        if (c.cycle->run_once() != firmware::CycleOutcome::kFrame) break;
      }
    }
    const CycleReport& r = gateway_->cycle();
    drain_controller();
    return r;
  }

  // The true minimum distance robot <-> objects at clock time t.
  double truth_at(std::uint64_t t_ns) {
    truth_world_.set_time(scenario_time(t_ns));
    return truth_world_.truth().min_distance_m;
  }
  // Seconds since scenario time 0 (negative during the pre-roll).
  double scenario_time(std::uint64_t t_ns) const {
    return (static_cast<double>(t_ns) - static_cast<double>(kStartNs)) * 1e-9;
  }
  std::uint64_t now() const { return clock_.now_ns(); }
  // Camera i's link to the gateway (to wrap it).
  hal::DatagramLink& camera_link(std::size_t i) { return *cameras_[i].link; }
  // Camera i's firmware restarts: a new cycle with a new session (its background stays learned),
  // sending through `via` (null: its own link), with `workcell_digest` and `calibration_digest`
  // in its status (nullopt: the one it had).
  void restart_camera(std::size_t i, hal::DatagramLink* via,
                      std::optional<std::uint32_t> workcell_digest = std::nullopt,
                      std::optional<std::uint32_t> calibration_digest = std::nullopt) {
    SimCamera& c = cameras_[i];
    firmware::CycleConfig cc = c.config;
    cc.session += 1000;
    if (workcell_digest) cc.workcell_digest = *workcell_digest;
    if (calibration_digest) cc.calibration_digest = *calibration_digest;
    c.config = cc;
    c.cycle.reset();
    c.cycle = std::make_unique<firmware::CameraCycle>(*c.source, via ? *via : *c.link, clock_,
                                                      *c.pipeline, c.capacity, cc, nullptr, 4096);
  }
  // Camera i's firmware restarts on a board of its own: frames from `source`, time from `clock`
  // (both wrapping the camera's own), sending through `link` (another address than before;
  // tests/gateway/service/test_gateway_unsynchronised.cpp).
  void restart_camera_on(std::size_t i, hal::FrameSource& source, hal::Clock& clock,
                         hal::DatagramLink& link) {
    SimCamera& c = cameras_[i];
    c.config.session += 1000;
    c.cycle.reset();
    c.cycle = std::make_unique<firmware::CameraCycle>(source, link, clock, *c.pipeline, c.capacity,
                                                      c.config, nullptr, 4096);
  }
  std::uint16_t gateway_port() const { return gateway_->local_port(); }
  hal::FrameSource& camera_source(std::size_t i) { return *cameras_[i].source; }
  hal::Clock& clock() { return clock_; }
  const sim::Scenario& scenario() const { return world_.scenario(); }
  Gateway& gateway() { return *gateway_; }
  std::size_t speed_limits_received() const { return limits_; }
  double last_override() const { return last_override_; }

 private:
  void add_camera(std::size_t i, const GatewayCamera& gc, const board::BoardConfig& brd) {
    SimCamera c;
    sim::SimSourceOptions so;
    so.pacing = true;
    so.start_ns = kStartNs;
    so.ring_size = brd.ring_buffers;
    // Every camera sends empty-cell frames through the pre-roll (level-0 cameras' backgrounds
    // are learned from them at the gateway); scenario time 0 stays at kStartNs.
    const std::uint64_t preroll = kStartNs - clock_.now_ns();
    if (preroll > 0) {
      so.background_frames =
          static_cast<int>(std::ceil(static_cast<double>(preroll) * 1e-9 * gc.file.model.fps));
      so.start_ns = kStartNs - static_cast<std::uint64_t>(
                                   std::llround(so.background_frames * 1e9 / gc.file.model.fps));
    }
    c.source = std::make_unique<sim::SimFrameSource>(world_, gc.file.id, clock_, so);
    pipeline::PipelineSettings ps;
    ps.level = gc.level;
    c.pipeline = std::make_unique<pipeline::CameraPipeline>(
        c.source->camera(), world_.robot_model(), world_.scenario().monitored_volume, gc.capacity,
        ps);
    // The firmware's start-up: the background from frames of the empty cell.
    hal::CaptureResult first = c.source->dequeue(0);
    EXPECT_EQ(first.status, hal::CaptureStatus::kOk);
    for (int k = 0; !c.pipeline->learning_done(); ++k) {
      EXPECT_TRUE(c.source->render_background(static_cast<std::uint64_t>(k), *first.frame));
      const hal::Frame& f = *first.frame;
      if (f.kind == hal::FrameKind::kDepth) {
        c.pipeline->learn(
            pipeline::DepthFrame{f.width, f.height, f.range_m, f.confidence, f.amplitude});
      } else {
        c.pipeline->learn(pipeline::BayerFrame{f.width, f.height, f.bayer});
      }
    }
    c.pipeline->finish_learning();
    c.source->enqueue(*first.frame);
    std::string error;
    c.link = hal::UdpLink::open({{127, 0, 0, 1}, 0}, {{127, 0, 0, 1}, gateway_->local_port()},
                                brd.max_datagram, error);
    EXPECT_TRUE(c.link) << error;
    firmware::CycleConfig cc;
    cc.camera_id = gc.file.node_id;
    cc.gateway_id = 0;
    cc.session = static_cast<std::uint32_t>(100 + i);
    cc.max_datagram = brd.max_datagram;
    cc.dequeue_timeout_ns = 0;
    cc.robot_dof = world_.robot_model().dof;
    cc.workcell_digest = gateway_->config().workcell_digest;  // the same cell as the gateway's
    cc.calibration_digest = cam::calibration_digest(c.source->camera());  // and calibration
    c.cycle = std::make_unique<firmware::CameraCycle>(*c.source, *c.link, clock_, *c.pipeline,
                                                      gc.capacity, cc, nullptr, 4096);
    c.config = cc;
    c.capacity = gc.capacity;
    cameras_.push_back(std::move(c));
  }

  void send_joints() {
    ctl::JointState js;
    std::array<double, robot::kMaxJoints> q{};
    const auto dof = static_cast<std::size_t>(world_.robot_model().dof);
    world_.trajectory_joints(std::max(0.0, scenario_time(clock_.now_ns())),
                             std::span<double>(q.data(), dof));
    for (std::size_t k = 0; k < ctl::kJoints && k < dof; ++k)
      js.q[k] = q[k];
    for (const ctl::CanFrame& f : controller_tx_.joint_state(js))
      controller_can_->send(f);
    ctl::ControllerStatus st;
    st.mode = ctl::ControllerMode::kRunning;
    controller_can_->send(controller_tx_.status(st));
  }

  void drain_controller() {
    ctl::CanFrame f;
    while (controller_can_->receive(f, 0) == hal::CanStatus::kOk) {
      const ctl::ControllerRx rx = controller_rx_.receive(f, clock_.now_ns());
      if (rx.kind == ctl::ControllerRx::Kind::kSpeedLimit) {
        ++limits_;
        last_override_ = rx.speed_limit.override_fraction;
      }
    }
  }

  std::string scenario_path_;
  sim::World world_;
  sim::World truth_world_;
  posix::ManualClock clock_;
  std::unique_ptr<hal::SocketCanTransport> gateway_can_;
  std::unique_ptr<hal::SocketCanTransport> controller_can_;
  std::unique_ptr<Gateway> gateway_;
  std::vector<SimCamera> cameras_;
  ctl::ControllerTransmitter controller_tx_;
  ctl::ControllerReceiver controller_rx_{ctl::ControllerRxConfig{}, kStartNs};
  std::size_t limits_ = 0;
  double last_override_ = -1.0;
};

}  // namespace vigil::gateway::test
