#include "firmware/camera_app/camera_setup.hpp"

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "hal/replay/replay_frame_source.hpp"
#include "hal/sim/hil/world_bus.hpp"
#include "hal/sim/hil/world_bus_source.hpp"
#include "hal/sim/scenario.hpp"
#include "hal/sim/sim_frame_source.hpp"
#include "hal/sim/world.hpp"
#include "hal/udp/endpoint.hpp"
#include "hal/udp/udp_link.hpp"
#include "shared/camera/calibration_digest.hpp"
#include "shared/camera/camera_file.hpp"
#include "shared/camera/workcell_digest.hpp"
#include "shared/robot/urdf_loader.hpp"

namespace vigil::firmware {

namespace {

// Standalone in simulation: the robot state the scenario's trajectory gives at capture time.
class TrajectoryFallback final : public RobotStateFallback {
 public:
  TrajectoryFallback(const sim::SimFrameSource& source, std::uint64_t start_ns)
      : source_(source), start_ns_(start_ns) {}
  bool joints_at(std::uint64_t capture_ns, pipeline::RobotJoints& out) override {
    const double t =
        capture_ns >= start_ns_ ? static_cast<double>(capture_ns - start_ns_) * 1e-9 : 0.0;
    out.dof = source_.robot_dof();
    source_.trajectory_joints(std::max(t, 0.0),
                              std::span<double>(out.q.data(), static_cast<std::size_t>(out.dof)));
    out.measured_ns = capture_ns;
    out.sequence = static_cast<std::uint32_t>(++count_);
    return true;
  }

 private:
  const sim::SimFrameSource& source_;
  std::uint64_t start_ns_;
  std::uint64_t count_ = 0;
};

std::uint32_t new_session() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  const auto s = static_cast<std::uint32_t>(ts.tv_nsec) ^
                 (static_cast<std::uint32_t>(ts.tv_sec) << 8) ^
                 (static_cast<std::uint32_t>(getpid()) << 20);
  return s == 0 ? 1 : s;
}

pipeline::PipelineSettings settings_for(int level) {
  pipeline::PipelineSettings s;
  s.level = level;
  return s;
}

// Learns the background from frames of the empty cell: in simulation rendered for the purpose
// (render_background: the cell before it is put into operation), otherwise the first frames the
// source delivers, which must show the empty cell (README: commissioning; a recording says how
// many of its first frames do, and set_up_camera() refuses one with too few).
int learn_background(CameraRuntime& rt, std::optional<std::uint64_t> recorded_background) {
  int n = 0;
  std::uint64_t dequeued = 0;
  while (!rt.pipeline->learning_done()) {
    if (recorded_background && dequeued >= *recorded_background) {
      // Unreadable empty-cell frames were skipped: what follows shows the cell in operation.
      throw SetupError("learning the background: only " + std::to_string(n) + " of the " +
                       std::to_string(*recorded_background) +
                       " empty-cell frames of the recording could be read, the pipeline needs " +
                       std::to_string(rt.pipeline->learning_frames()) + ": " +
                       std::string(rt.source->last_error()));
    }
    ++dequeued;
    const hal::CaptureResult cap = rt.source->dequeue(5'000'000'000);
    if (cap.status != hal::CaptureStatus::kOk || cap.frame == nullptr) {
      throw SetupError("learning the background: the " + std::string(rt.source->info().backend) +
                       " source gave no frame after " + std::to_string(n) + " of " +
                       std::to_string(rt.pipeline->learning_frames()) + " frames" +
                       (rt.source->last_error().empty()
                            ? std::string()
                            : ": " + std::string(rt.source->last_error())));
    }
    hal::Frame& f = *cap.frame;
    // The simulator renders every training frame into this one buffer (one background frame).
    const int repeat = rt.sim != nullptr ? rt.pipeline->learning_frames() : 1;
    for (int k = 0; k < repeat && !rt.pipeline->learning_done(); ++k) {
      if (rt.sim != nullptr) rt.sim->render_background(static_cast<std::uint64_t>(k), f);
      if ((f.flags & hal::frame_flag::kCorrupt) != 0) continue;  // not a measurement
      if (f.kind == hal::FrameKind::kDepth) {
        rt.pipeline->learn(
            pipeline::DepthFrame{f.width, f.height, f.range_m, f.confidence, f.amplitude});
      } else {
        rt.pipeline->learn(pipeline::BayerFrame{f.width, f.height, f.bayer});
      }
      ++n;
    }
    rt.source->enqueue(f);
  }
  rt.pipeline->finish_learning();
  return n;
}

}  // namespace

CameraRuntime::CameraRuntime() = default;
CameraRuntime::~CameraRuntime() = default;

std::unique_ptr<CameraRuntime> set_up_camera(const CliOptions& o) {
  auto rt = std::make_unique<CameraRuntime>();
  if (!o.lockstep_file.empty()) {
    // First: time waits for this camera from here on (learning the background included).
    std::string error;
    rt->lockstep = posix::LockstepClock::open(o.lockstep_file, o.lockstep_slot, error);
    if (!rt->lockstep) throw SetupError("--lockstep " + error);
    rt->clock = rt->lockstep.get();
  }
  rt->board = board::load_board(o.board);
  rt->gateway = o.gateway;
  if (const std::string why = board::backend_unavailable_reason(rt->board.backend); !why.empty()) {
    throw SetupError(rt->board.path + ": backend " + board::to_string(rt->board.backend) + ": " +
                     why);
  }

  cam::CameraModel model;
  robot::KinematicModel robot_model;
  geo::Aabb volume;
  std::vector<geo::Aabb> guards;  // the workcell's guarded volumes (level 5 leaves them out)
  std::uint32_t digest = 0;       // of the workcell, for the gateway's check (PROTOCOL.md 5.5.1)
  int level = 0;
  std::optional<std::uint64_t> recorded_background;  // a replayed recording's empty-cell frames
  if (!o.scenario.empty()) {
    if (rt->board.backend != board::Backend::kSim) {
      throw SetupError(rt->board.path + ": backend " +
                       std::string(board::to_string(rt->board.backend)) +
                       " cannot run a scenario (--scenario needs a board with backend: sim)");
    }
    rt->world = std::make_unique<sim::World>(sim::load_scenario(o.scenario));
    const auto& cams = rt->world->scenario().cameras;
    std::size_t index = cams.size();
    for (std::size_t i = 0; i < cams.size(); ++i) {
      if (cams[i].id == o.camera_id) index = i;
    }
    if (index == cams.size()) {
      std::string ids;
      for (const auto& c : cams)
        ids += (ids.empty() ? "" : ", ") + c.id;
      throw SetupError(o.scenario + ": no camera '" + o.camera_id + "' (cameras: " + ids + ")");
    }
    rt->camera_id = o.camera_id;
    rt->node_id = o.node_id.value_or(static_cast<std::uint16_t>(index + 1));
    model = rt->world->cameras()[index];
    robot_model = rt->world->robot_model();
    volume = rt->world->scenario().monitored_volume;
    guards = rt->world->scenario().guarded_volumes;
    level = cams[index].level;
    digest = cam::workcell_digest(sim::workcell_of(rt->world->scenario()));
  } else {
    if (rt->board.backend == board::Backend::kSim) {
      throw SetupError(rt->board.path +
                       ": backend sim needs --scenario FILE --camera-id ID "
                       "(a camera file is replayed with backend: replay)");
    }
    const cam::CameraFile cf = cam::load_camera_file(o.camera_file);
    if (!cf.workcell) {
      throw SetupError(o.camera_file +
                       ": no 'workcell' block: the camera needs the monitored volume and the "
                       "robot (hal/sim/RECORDING.md)");
    }
    rt->camera_id = cf.id;
    rt->node_id = o.node_id.value_or(cf.node_id);
    model = cf.model;
    volume = cf.workcell->monitored_volume;
    guards = cf.workcell->guarded_volumes;
    digest = cam::workcell_digest(*cf.workcell);
    robot_model = robot::load_urdf(cf.workcell->robot_urdf);
    robot_model.base_to_world = cf.workcell->robot_base;
    level = cf.level;
    if (rt->board.backend == board::Backend::kReplay) {
      replay::ReplayOptions ro;
      ro.ring_size = rt->board.ring_buffers;
      ro.pacing = o.pacing;
      rt->source = std::make_unique<replay::ReplayFrameSource>(cf, *rt->clock, ro);
      recorded_background = cf.background_frames;
    } else {
      throw SetupError(rt->board.path + ": backend " +
                       std::string(board::to_string(rt->board.backend)) +
                       " is not built into this vigil-cam");
    }
  }
  if (o.level) level = *o.level;
  rt->capacity = rt->board.capacities(model.type);

  sim::SimSourceOptions so;
  if (rt->world) {
    so.ring_size = rt->board.ring_buffers;
    so.max_frames = o.frames;
    so.background_frames = 1;  // one buffer, re-rendered for every training frame
    so.pacing = o.pacing;
    if (!o.world_bus.empty()) {
      // HIL: learn the background from an unpaced source now; the run's source follows once the
      // runner has set the origin (after learning: see below).
      std::string error;
      rt->world_bus = hil::WorldBus::open(o.world_bus, error);
      if (!rt->world_bus) throw SetupError("--world-bus " + error);
      sim::SimSourceOptions learning = so;
      learning.pacing = false;
      auto sim_source =
          std::make_unique<sim::SimFrameSource>(*rt->world, rt->camera_id, *rt->clock, learning);
      rt->sim = sim_source.get();
      rt->source = std::move(sim_source);
    } else {
      auto sim_source =
          std::make_unique<sim::SimFrameSource>(*rt->world, rt->camera_id, *rt->clock, so);
      rt->sim = sim_source.get();
      // Scenario time 0 is the capture time of the first scenario frame (sequence 1).
      rt->fallback = std::make_unique<TrajectoryFallback>(*rt->sim, rt->sim->capture_ns(1));
      rt->source = std::move(sim_source);
    }
  }

  std::string error;
  const auto peer = hal::parse_endpoint(o.gateway, "--gateway", hal::PortRule::kPeer, error);
  if (!peer) throw SetupError(error);
  auto link = hal::UdpLink::open(hal::UdpEndpoint{}, *peer, rt->board.max_datagram, error);
  if (!link) throw SetupError("--gateway " + o.gateway + ": " + error);
  rt->link = std::move(link);

  rt->pipeline = std::make_unique<pipeline::CameraPipeline>(
      model, robot_model, volume, rt->capacity, settings_for(level), guards);
  // Learning from frames that show objects would make them background, i.e. free space.
  if (recorded_background &&
      *recorded_background < static_cast<std::uint64_t>(rt->pipeline->learning_frames())) {
    throw SetupError(o.camera_file + ": background_frames: the recording shows the empty cell in " +
                     std::to_string(*recorded_background) + " frames, the pipeline learns its " +
                     "background from " + std::to_string(rt->pipeline->learning_frames()) +
                     " (record with vigil-sim --record: hal/sim/RECORDING.md)");
  }
  rt->learned_frames = learn_background(*rt, recorded_background);
  if (rt->world_bus) {
    // HIL: ready; scenario frame 0 (sequence 0: no empty-cell frames, the background is learned)
    // is captured at the run's origin.
    rt->world_bus->mark_ready();
    // On the wall clock: simulated time does not move while this camera waits.
    const std::uint64_t give_up = rt->monotonic.now_ns() + 600'000'000'000ull;
    const std::uint64_t origin =
        rt->world_bus->wait_for_origin([&] { return rt->monotonic.now_ns() < give_up; });
    if (origin == 0) throw SetupError("--world-bus " + o.world_bus + ": no origin within 600 s");
    so.start_ns = origin;
    so.background_frames = 0;
    rt->source.reset();
    auto sim_source =
        std::make_unique<sim::SimFrameSource>(*rt->world, rt->camera_id, *rt->clock, so);
    rt->sim = sim_source.get();
    rt->fallback = std::make_unique<TrajectoryFallback>(*rt->sim, origin);
    rt->source = std::make_unique<hil::WorldBusSource>(*rt->sim, *rt->world_bus, *rt->clock);
    rt->sim_inner = std::move(sim_source);
  }

  CycleConfig cc;
  cc.camera_id = rt->node_id;
  cc.gateway_id = o.gateway_id;
  cc.session = new_session();
  cc.max_datagram = rt->board.max_datagram;
  cc.robot_dof = robot_model.dof;
  cc.workcell_digest = digest;
  cc.calibration_digest = cam::calibration_digest(model);
  const double fps = rt->source->info().fps > 0 ? rt->source->info().fps : model.fps;
  cc.dequeue_timeout_ns = static_cast<std::uint64_t>(std::max(1.0, 10.0 / fps) * 1e9);
  const std::size_t window =
      static_cast<std::size_t>(std::min<std::uint64_t>(o.frames.value_or(100000), 100000));
  rt->cycle = std::make_unique<CameraCycle>(*rt->source, *rt->link, *rt->clock, *rt->pipeline,
                                            rt->capacity, cc, rt->fallback.get(), window);
  if (const std::string why = board::apply_cpu_affinity(rt->board); !why.empty()) {
    throw SetupError(why);
  }
  return rt;
}

}  // namespace vigil::firmware
