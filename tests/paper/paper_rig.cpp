// The in-process paper rig: see paper_rig.hpp.
#include "tests/paper/paper_rig.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>

#include "firmware/camera_app/frame_sender.hpp"
#include "gateway/completion/camera_completer.hpp"
#include "gateway/fusion/fusion.hpp"
#include "gateway/service/camera_intake.hpp"
#include "gateway/service/gateway_config.hpp"
#include "hal/board/board_config.hpp"
#include "hal/sim/scenario.hpp"
#include "hal/sim/world.hpp"
#include "hal/udp/udp_link.hpp"
#include "shared/pipeline/camera_pipeline.hpp"
#include "shared/pipeline/image.hpp"
#include "shared/pipeline/level_payload.hpp"
#include "shared/pipeline/safety_distance.hpp"
#include "shared/wire/payload_thresholds.hpp"
#include "tests/shared/pipeline/sim_frames.hpp"

namespace vigil::paper {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Gateway time base of the run: frame k is captured at kBaseNs + k / fps.
constexpr std::uint64_t kBaseNs = 1'000'000'000'000;
constexpr std::uint32_t kSession = 0x5A5A0000;
// A foreground pixel "at the camera": its cone is the whole ray inside the view volume.
constexpr float kSilhouetteRange = 1e-3f;
constexpr int kAxisSamples = 9;  // points per object axis (objects-only distance)

std::uint64_t capture_ns(std::uint64_t k, double fps) {
  return kBaseNs + static_cast<std::uint64_t>(std::llround(static_cast<double>(k) * 1e9 / fps));
}

}  // namespace

struct PaperRig::Impl {
  struct Camera {
    Camera(const sim::World& w, std::size_t i, const board::Capacities& cap, int level,
           std::size_t max_datagram, std::uint16_t gateway_port)
        : id(w.scenario().cameras[i].id),
          sim(w, i),
          model(w.cameras()[i]),
          encoder(sim.width(), sim.height()),
          payload_capacity(pipeline::max_payload(model.type, sim.width(), sim.height(), cap)),
          sender(static_cast<std::uint16_t>(i + 1), 0, kSession + static_cast<std::uint32_t>(i),
                 payload_capacity, max_datagram) {
      pipeline::PipelineSettings ps;
      ps.level = level;
      pipe = std::make_unique<pipeline::CameraPipeline>(model, w.robot_model(),
                                                        w.scenario().monitored_volume, cap, ps);
      completion::CompleterCapacity cc;
      cc.pipeline = cap;
      completion::CompleterSettings cs;
      cs.pipeline.level = level;
      const auto node = static_cast<std::uint16_t>(i + 1);
      completer = std::make_unique<completion::CameraCompleter>(
          node, model, w.robot_model(), w.scenario().monitored_volume, cc, cs);
      silhouette_completer = std::make_unique<completion::CameraCompleter>(
          node, model, w.robot_model(), w.scenario().monitored_volume, cc, cs);
      std::string error;
      link = hal::UdpLink::open({{127, 0, 0, 1}, 0}, {{127, 0, 0, 1}, gateway_port}, max_datagram,
                                error);
      if (!link) throw std::runtime_error("camera " + std::to_string(i + 1) + ": " + error);
      silhouette_payload.resize(payload_capacity);
      silhouette_range.resize(static_cast<std::size_t>(sim.width()) * sim.height());
      pieces.reserve(4096);
    }

    std::string id;
    pipeline::test::SimCamera sim;
    cam::CameraModel model;
    std::unique_ptr<pipeline::CameraPipeline> pipe;
    pipeline::LevelEncoder encoder;
    std::size_t payload_capacity;
    firmware::FrameSender sender;
    std::unique_ptr<hal::UdpLink> link;
    std::unique_ptr<completion::CameraCompleter> completer;
    std::unique_ptr<completion::CameraCompleter> silhouette_completer;
    std::vector<std::byte> silhouette_payload;
    std::vector<float> silhouette_range;
    std::vector<fusion::Piece> pieces;  // objects-only copy of the occupancy
  };

  explicit Impl(const RigOptions& o) : options(o), world(sim::load_scenario(o.scenario)) {
    const std::size_t available = world.cameras().size();
    n = o.cameras == 0 ? available : o.cameras;
    if (n > available)
      throw std::runtime_error(o.scenario.string() + ": has " + std::to_string(available) +
                               " cameras, " + std::to_string(n) + " asked");
    if (o.level < 0 || o.level > 5) throw std::runtime_error("level must be 0..5");
    const board::BoardConfig brd =
        board::load_board(std::string(VIGIL_SOURCE_DIR) + "/boards/sim-host/board.yaml");
    gateway::GatewayConfig g;
    g.path = o.scenario.string();
    g.listen = {{127, 0, 0, 1}, 0};
    g.node_id = 0;
    for (std::size_t i = 0; i < n; ++i) {
      gateway::GatewayCamera c;
      c.file.id = world.scenario().cameras[i].id;
      c.file.node_id = static_cast<std::uint16_t>(i + 1);
      c.file.model = world.cameras()[i];
      c.level = o.level;
      c.file.level = o.level;
      c.capacity = brd.capacities(c.file.model.type);
      c.max_datagram = brd.max_datagram;
      g.cameras.push_back(std::move(c));
    }
    intake = std::make_unique<gateway::CameraIntake>(g, 0x4242, 0, 0);
    for (std::size_t i = 0; i < n; ++i) {
      cams.push_back(std::make_unique<Camera>(world, i, g.cameras[i].capacity, o.level,
                                              brd.max_datagram, intake->local_port()));
      learn(*cams.back());
      fps_min = std::min(fps_min, cams.back()->sim.fps());
    }
    fusion::FusionConfig fc;
    fc.monitored_volume = world.scenario().monitored_volume;
    fc.max_cameras = std::max<std::size_t>(1, n);
    fusion = std::make_unique<fusion::Fusion>(fc);
    fc.measure_shadow_volume = false;  // the comparison runs: distances only
    objects_fusion = std::make_unique<fusion::Fusion>(fc);
    occupancies.reserve(n);
    object_occupancies.reserve(n);
    sil_occ.reserve(n);
    sil_objects.reserve(n);
    sil_index.reserve(n);
    distances.reserve(n);
    result.level5_m.reserve(n);
    result.camera_objects_m.reserve(n);
    samples.reserve(world.scenario().objects.size() * kAxisSamples + 1);
  }

  // Start-up: the camera's background from frames of the empty cell; at level 0 also the
  // gateway's (from level-0 payloads of the same frames, as commissioning does).
  void learn(Camera& c) {
    const sim::Scene empty;
    auto render_empty = [&](int k) {
      c.sim.render(empty, world.scenario().seed,
                   pipeline::test::kTrainingFrameBase + static_cast<std::uint64_t>(k),
                   k / c.sim.fps());
    };
    for (int k = 0; !c.pipe->learning_done(); ++k) {
      render_empty(k);
      if (c.sim.depth())
        c.pipe->learn(c.sim.depth_frame());
      else
        c.pipe->learn(c.sim.bayer_frame());
    }
    c.pipe->finish_learning();
    if (c.sim.depth()) deliver_thresholds(c);
    if (options.level != 0) return;
    std::vector<std::byte> payload(c.payload_capacity);
    for (int k = 0; !c.completer->learning_done(); ++k) {
      render_empty(k);
      pipeline::FrameMeta meta;
      meta.frame_number = static_cast<std::uint32_t>(k);
      const pipeline::FrameResult& r = c.sim.depth()
                                           ? c.pipe->process(c.sim.depth_frame(), meta, nullptr)
                                           : c.pipe->process(c.sim.bayer_frame(), meta, nullptr);
      const auto e = encode(c, r, payload);
      if (!e.ok() || !c.completer->learn(std::span<const std::byte>(payload.data(), e.value.size)))
        throw std::runtime_error(c.id + ": gateway background learning refused a frame");
    }
    c.completer->finish_learning();
  }

  // A depth camera's foreground thresholds (PROTOCOL.md 5.9), which it sends before its level
  // 1..4 frames and once a second: handed over at start-up here, outside the timed transfer
  // (amortised, about 77 kB per second per PMD camera).
  static void deliver_thresholds(Camera& c) {
    const auto w = static_cast<std::uint16_t>(c.sim.width());
    const auto h = static_cast<std::uint16_t>(c.sim.height());
    std::vector<std::byte> buf(wire::thresholds_size(w, h));
    const auto enc = wire::encode_thresholds({c.pipe->thresholds_generation(), w, h},
                                             c.pipe->foreground_thresholds(), buf);
    const std::span<const std::byte> p(buf.data(), enc.value);
    if (!enc.ok() || !c.completer->set_thresholds(p) || !c.silhouette_completer->set_thresholds(p))
      throw std::runtime_error(c.id + ": the gateway refused the camera's thresholds");
  }

  static wire::Result<pipeline::EncodedPayload> encode(Camera& c, const pipeline::FrameResult& r,
                                                       std::span<std::byte> out) {
    return c.sim.depth() ? c.encoder.encode(r, c.sim.depth_frame(), out)
                         : c.encoder.encode(r, c.sim.bayer_frame(), wire::BayerPattern::kRggb, out);
  }

  // Points inside the scenario's true objects at the world's time: each object's vertical axis
  // (a cone of an object's pixels contains the part of the axis behind the seen surface).
  void sample_objects() {
    samples.clear();
    const sim::Scenario& sc = world.scenario();
    for (std::size_t k = 0; k < sc.objects.size(); ++k) {
      const sim::ObjectSpec& ob = sc.objects[k];
      const geo::Vec3 p = world.object_position(k, world.time());
      if (ob.shape == sim::ObjectShape::kSphere) {
        samples.push_back(p);
        continue;
      }
      const double h = ob.shape == sim::ObjectShape::kBox ? ob.size.z() : ob.height;
      for (int i = 1; i <= kAxisSamples; ++i)
        samples.push_back(p + geo::Vec3(0, 0, h * i / (kAxisSamples + 1.0)));
    }
  }

  // The objects-only copy of an occupancy: its unknown pieces that hold a point of a true object
  // (what the paper's Figs. 6 and 7 measure: robot <-> that object).
  fusion::CameraOccupancy objects_only(const fusion::CameraOccupancy& o,
                                       std::vector<fusion::Piece>& store) const {
    store.clear();
    for (const fusion::Piece& p : o.pieces) {
      if (p.kind != fusion::PieceKind::kUnknown || store.size() == store.capacity()) continue;
      for (const geo::Vec3& x : samples) {
        if (p.hull->contains(x, 1e-6)) {
          store.push_back(p);
          break;
        }
      }
    }
    fusion::CameraOccupancy r = o;
    r.pieces = store;
    return r;
  }

  Distances fuse(std::span<const fusion::CameraOccupancy> occ,
                 std::span<const fusion::CameraOccupancy> objects,
                 std::span<const fusion::CameraDistance> dist, bool& overflow,
                 double* fusion_ms = nullptr) {
    fusion::FusionInput in;
    in.occupancies = occ;
    in.distances = dist;
    in.zone = &zone;
    in.robot_speed_mps = 2.0;
    Distances d;
    const auto t0 = Clock::now();
    const fusion::FusionReport& r = fusion->run(in);
    if (fusion_ms != nullptr) *fusion_ms = ms_since(t0);
    d.reported_m = r.distance;
    overflow = overflow || r.overflow;
    if (options.level == 5) {
      d.objects_m = d.reported_m;  // a level-5 camera's distance already includes its unseen
      return d;
    }
    in.occupancies = objects;
    d.objects_m = objects_fusion->run(in).distance;
    return d;
  }

  // The segmentation-only message of camera c (level 1): every foreground range at the camera.
  std::size_t silhouette_message(Camera& c, const pipeline::FrameResult& r) {
    const pipeline::DepthFrame f = c.sim.depth_frame();
    std::copy(f.range_m.begin(), f.range_m.end(), c.silhouette_range.begin());
    for (std::size_t p = 0; p < r.classes.pixels.size(); ++p)
      if (r.classes.pixels[p] == pipeline::kForeground) c.silhouette_range[p] = kSilhouetteRange;
    const pipeline::DepthFrame s{f.width, f.height, c.silhouette_range, f.valid, f.amplitude};
    const auto e = c.encoder.encode(r, s, c.silhouette_payload);
    return e.ok() ? e.value.size : 0;
  }

  const CycleResult& run(std::uint64_t k) {
    const std::uint64_t frames = scenario_frames();
    const double t = static_cast<double>(k % frames) / fps_min;
    world.set_time(t);
    result.t_s = t;
    result.truth_m = world.truth().min_distance_m;
    result.times = {};
    result.bytes = 0;
    result.missing = 0;
    result.overflow = false;
    result.level5_m.clear();
    result.camera_objects_m.clear();
    occupancies.clear();
    object_occupancies.clear();
    distances.clear();
    pipeline::build_safety_zone(world.robot_geometry(), 0.0, zone);
    sample_objects();
    joints.sequence = static_cast<std::uint32_t>(k);
    joints.dof = world.robot_model().dof;
    const auto q = world.joint_state();
    std::copy(q.begin(), q.end(), joints.q.begin());

    sil_occ.clear();
    sil_objects.clear();
    sil_index.clear();
    for (std::size_t i = 0; i < n; ++i) {
      Camera& c = *cams[i];
      const std::uint64_t cap_ns = capture_ns(k, c.sim.fps());
      joints.measured_ns = cap_ns;
      c.sim.render(world.scene(), world.scenario().seed, k, t);  // the sensor: not timed
      pipeline::FrameMeta meta;
      meta.frame_number = static_cast<std::uint32_t>(k);
      meta.capture_ns = cap_ns;

      // Camera: A.a .. the level's cut.
      auto t0 = Clock::now();
      const pipeline::FrameResult& r = c.sim.depth()
                                           ? c.pipe->process(c.sim.depth_frame(), meta, &joints)
                                           : c.pipe->process(c.sim.bayer_frame(), meta, &joints);
      const double cam_ms = ms_since(t0);
      result.times.camera_ms = std::max(result.times.camera_ms, cam_ms);
      result.times.camera_sum_ms += cam_ms;
      if ((r.info.flags & wire::frame_flag::kCapacityOverflow) != 0) result.overflow = true;

      // Transfer: encode, seal, send every datagram, receive and reassemble at the gateway.
      t0 = Clock::now();
      const auto e = encode(c, r, c.sender.payload_area());
      const gateway::CameraFrame* frame = nullptr;
      if (e.ok() && c.sender.send(*c.link, e.value.type, e.value.size, cap_ns, cap_ns)) {
        for (int tries = 0; tries < 100000 && frame == nullptr; ++tries) {
          intake->poll(cap_ns);
          frame = intake->take_frame(i);
        }
      }
      result.times.transfer_ms += ms_since(t0);
      if (frame == nullptr) {
        ++result.missing;
        continue;
      }
      result.bytes += frame->payload.size();

      // Gateway: completion of this camera (the steps its level left).
      t0 = Clock::now();
      const fusion::CameraOccupancy& occ =
          c.completer->complete(frame->header.type, frame->payload, cap_ns, &joints);
      result.times.completion_ms += ms_since(t0);
      if (!occ.valid) ++result.missing;
      occupancies.push_back(occ);
      object_occupancies.push_back(objects_only(occ, c.pieces));
      if (options.level == 5) {
        distances.push_back({c.completer->camera_id(), cap_ns, c.completer->distance()});
        result.level5_m.push_back(static_cast<double>(c.completer->distance().distance));
      }
      if (options.silhouette && options.level == 1 && c.sim.depth()) {
        const std::size_t size = silhouette_message(c, r);
        const fusion::CameraOccupancy& so = c.silhouette_completer->complete(
            wire::PayloadType::kSegmentationImage,
            std::span<const std::byte>(c.silhouette_payload.data(), size), cap_ns, &joints);
        sil_occ.push_back(so);
        sil_objects.push_back(so);  // pieces: copied below, after the main fusion
        sil_index.push_back(i);
      }
    }

    // Gateway: the fusion over all cameras (levels 0..4) or C.c over the level-5 cameras.
    // (Only the fusion itself is timed; the objects-only comparison run is not.)
    result.fused =
        fuse(occupancies, object_occupancies, distances, result.overflow, &result.times.fusion_ms);
    if (options.per_camera && options.level <= 4) {
      for (std::size_t i = 0; i < object_occupancies.size(); ++i) {
        fusion::FusionInput in;
        in.occupancies = std::span<const fusion::CameraOccupancy>(&object_occupancies[i], 1);
        in.zone = &zone;
        in.robot_speed_mps = 2.0;
        result.camera_objects_m.push_back(objects_fusion->run(in).distance);
      }
    }
    if (!sil_occ.empty()) {
      for (std::size_t i = 0; i < sil_occ.size(); ++i)
        sil_objects[i] = objects_only(sil_occ[i], cams[sil_index[i]]->pieces);
      bool ignored = false;
      result.silhouette = fuse(sil_occ, sil_objects, {}, ignored);
    }
    return result;
  }

  std::uint64_t scenario_frames() const {
    return std::max<std::uint64_t>(
        1, static_cast<std::uint64_t>(std::floor(world.scenario().duration_s * fps_min)));
  }

  RigOptions options;
  sim::World world;
  std::size_t n = 0;
  double fps_min = std::numeric_limits<double>::infinity();
  std::unique_ptr<gateway::CameraIntake> intake;
  std::vector<std::unique_ptr<Camera>> cams;
  std::unique_ptr<fusion::Fusion> fusion, objects_fusion;
  std::vector<fusion::CameraOccupancy> occupancies, object_occupancies, sil_occ, sil_objects;
  std::vector<std::size_t> sil_index;
  std::vector<fusion::CameraDistance> distances;
  std::vector<geo::Vec3> samples;
  pipeline::SafetyZone zone;
  pipeline::RobotJoints joints;
  CycleResult result;
};

PaperRig::PaperRig(const RigOptions& options) : impl_(std::make_unique<Impl>(options)) {}
PaperRig::~PaperRig() = default;
const CycleResult& PaperRig::run(std::uint64_t k) {
  return impl_->run(k);
}
std::size_t PaperRig::cameras() const {
  return impl_->n;
}
int PaperRig::level() const {
  return impl_->options.level;
}
std::uint64_t PaperRig::scenario_frames() const {
  return impl_->scenario_frames();
}

}  // namespace vigil::paper
