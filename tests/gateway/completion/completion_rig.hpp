#pragma once
// Test rig for gateway completion: one simulated demo camera (hal/sim) with its camera pipeline
// (background learned from frames of the empty cell), the real wire path (LevelEncoder, then the
// shared/wire decoders inside CameraCompleter) and a completer for that camera; plus the ground
// truth helpers (visible object surface points, sampled on the simulator's primitives).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <span>
#include <stdexcept>
#include <vector>

#include "gateway/completion/camera_completer.hpp"
#include "hal/sim/raycast.hpp"
#include "shared/pipeline/camera_pipeline.hpp"
#include "shared/pipeline/cone_hull.hpp"
#include "shared/pipeline/level_payload.hpp"
#include "shared/wire/payload_thresholds.hpp"
#include "tests/shared/pipeline/sim_frames.hpp"

namespace vigil::completion::test {

// An optimised, uninstrumented host build: the simulator runs 10-30x faster than in Debug or
// under the sanitizers (or qemu), so the tests afford more frames.
#if defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__) && !defined(__aarch64__)
inline constexpr bool kFastBuild = true;
#else
inline constexpr bool kFastBuild = false;
#endif

using geo::Vec2;
using geo::Vec3;
using pipeline::test::SimCamera;
using pipeline::test::surface_point;
using pipeline::test::SurfaceSample;
using pipeline::test::TruthRays;
using pipeline::test::visible_object_points;

// pixels_per_object 0: every pixel of the image (no reduced lists).
inline pipeline::PipelineCapacity pipeline_capacity(bool depth, int pixels_per_object = 0) {
  pipeline::PipelineCapacity c;
  c.max_objects = 32;
  c.max_unseen_objects = 32;
  c.max_pixels_per_object = pixels_per_object > 0 ? pixels_per_object : (depth ? 19200 : 65536);
  c.max_hull_vertices = 64;
  return c;
}

inline CompleterCapacity completer_capacity(bool depth) {
  CompleterCapacity c;
  c.pipeline = pipeline_capacity(depth);
  c.max_hull_vertices = static_cast<std::uint32_t>(pipeline::cone_vertex_capacity(64));
  return c;
}

// A type-6 payload of the pipeline's own foreground thresholds (depth, after learning).
inline std::vector<std::byte> thresholds_payload(const pipeline::CameraPipeline& pipe) {
  const auto w = static_cast<std::uint16_t>(pipe.camera().intrinsics.width);
  const auto h = static_cast<std::uint16_t>(pipe.camera().intrinsics.height);
  std::vector<std::byte> buf(wire::thresholds_size(w, h));
  const auto enc = wire::encode_thresholds({pipe.thresholds_generation(), w, h},
                                           pipe.foreground_thresholds(), buf);
  if (!enc.ok()) throw std::runtime_error("thresholds encoding failed");
  buf.resize(enc.value);
  return buf;
}

struct Rig {
  // camera_pixels_per_object: the camera's list capacity (0: unlimited); a smaller one makes it
  // send large objects as their silhouette corners (flag kMerged). scenario: default the demo.
  explicit Rig(std::size_t camera, int level, int camera_pixels_per_object = 0,
               const std::filesystem::path& scenario = pipeline::test::demo_scenario())
      : world(sim::load_scenario(scenario)),
        cam(world, camera),
        model(world.cameras()[camera]),
        encoder(cam.width(), cam.height()) {
    pipeline::PipelineSettings s;
    s.level = level;
    pipe = std::make_unique<pipeline::CameraPipeline>(
        model, world.robot_model(), world.scenario().monitored_volume,
        pipeline_capacity(cam.depth(), camera_pixels_per_object), s);
    completer = std::make_unique<CameraCompleter>(
        static_cast<std::uint16_t>(camera + 1), model, world.robot_model(),
        world.scenario().monitored_volume, completer_capacity(cam.depth()), CompleterSettings{});
    payload.resize(pipeline::max_payload(model.type, cam.width(), cam.height(),
                                         pipeline_capacity(cam.depth())));
    for (int k = 0; !pipe->learning_done(); ++k) {
      render_empty(k);
      if (cam.depth())
        pipe->learn(cam.depth_frame());
      else
        pipe->learn(cam.bayer_frame());
    }
    pipe->finish_learning();
    if (cam.depth()) deliver_thresholds();
  }

  // Depth: the camera's foreground thresholds over the wire to the completer (PROTOCOL.md 5.9),
  // as the camera sends them before its level 1..4 frames.
  void deliver_thresholds() { deliver_thresholds(*completer); }
  void deliver_thresholds(CameraCompleter& c) const {
    const std::vector<std::byte> p = thresholds_payload(*pipe);
    if (!c.set_thresholds(p)) throw std::runtime_error("thresholds refused");
  }

  void render_empty(int k) {
    const sim::Scene empty;
    cam.render(empty, world.scenario().seed,
               pipeline::test::kTrainingFrameBase + static_cast<std::uint64_t>(k), k / cam.fps());
  }

  // The gateway's level-0 background: level-0 payloads of the same empty-cell frames.
  void learn_gateway() {
    const int level = pipe->settings().level;
    set_level(0);
    for (int k = 0; !completer->learning_done(); ++k) {
      render_empty(k);
      const pipeline::FrameResult& r = process_current(static_cast<std::uint64_t>(k));
      const auto enc = encode(r);
      if (!completer->learn(std::span<const std::byte>(payload.data(), enc.size)))
        throw std::runtime_error("learn refused");
    }
    completer->finish_learning();
    set_level(level);
  }

  void set_level(int level) {
    pipeline::PipelineSettings s = pipe->settings();
    s.level = level;
    if (!pipe->configure(s)) throw std::runtime_error("configure");
  }

  // Moves the world to frame k and renders it (t = k / fps).
  void render(std::uint64_t k) {
    (void)pipeline::test::render_frame(world, cam, world.scenario().seed, k, joints);
  }

  // Frame i of n spread evenly from first_s to end_margin_s before the scenario's end, rendered;
  // returns its index.
  std::uint64_t render_spread(int i, int n, double first_s, double end_margin_s) {
    const double span = world.scenario().duration_s - end_margin_s - first_s;
    const double t = first_s + span * i / std::max(1, n - 1);
    const auto k = static_cast<std::uint64_t>(t * cam.fps());
    render(k);
    return k;
  }

  // The robot's collision geometry at the joints of the frame last rendered; false when the
  // kinematics refuse them.
  bool robot_geometry(robot::RobotGeometry& g) const {
    robot::LinkPoses poses;
    const std::span<const double> q(joints.q.data(), static_cast<std::size_t>(joints.dof));
    return robot::forward_kinematics(world.robot_model(), q, poses) &&
           robot::world_geometry(world.robot_model(), poses, g);
  }

  const pipeline::FrameResult& process_current(std::uint64_t k) { return process_with(k, &joints); }
  // The camera's steps with this robot state (nullptr: the camera has none; it then skips B.a at
  // level 4, and level 5 is the safe state).
  const pipeline::FrameResult& process_with(std::uint64_t k, const pipeline::RobotJoints* robot) {
    pipeline::FrameMeta meta;
    meta.frame_number = static_cast<std::uint32_t>(k);
    meta.capture_ns = joints.measured_ns;
    return cam.depth() ? pipe->process(cam.depth_frame(), meta, robot)
                       : pipe->process(cam.bayer_frame(), meta, robot);
  }

  pipeline::EncodedPayload encode(const pipeline::FrameResult& r) {
    const wire::Result<pipeline::EncodedPayload> e =
        cam.depth() ? encoder.encode(r, cam.depth_frame(), payload)
                    : encoder.encode(r, cam.bayer_frame(), wire::BayerPattern::kRggb, payload);
    if (!e.ok()) throw std::runtime_error("encode failed");
    return e.value;
  }

  // Camera side at its level, then the wire, then the gateway.
  const fusion::CameraOccupancy& camera_then_gateway(std::uint64_t k,
                                                     const pipeline::RobotJoints* robot) {
    const pipeline::FrameResult& r = process_current(k);
    const pipeline::EncodedPayload e = encode(r);
    return completer->complete(e.type, std::span<const std::byte>(payload.data(), e.size),
                               joints.measured_ns, robot);
  }

  sim::World world;
  SimCamera cam;
  cam::CameraModel model;
  std::unique_ptr<pipeline::CameraPipeline> pipe;
  std::unique_ptr<CameraCompleter> completer;
  pipeline::LevelEncoder encoder;
  std::vector<std::byte> payload;
  pipeline::RobotJoints joints;
};

// Pieces of the occupancy containing p (within tol), by kind.
struct Cover {
  bool any = false;
  bool unknown_or_unseen = false;
};
inline Cover covering(const fusion::CameraOccupancy& occ, const Vec3& p, double tol = 1e-9) {
  Cover c;
  for (const fusion::Piece& piece : occ.pieces) {
    if (!piece.hull->contains(p, tol)) continue;
    c.any = true;
    if (piece.kind != fusion::PieceKind::kRobotShadow) c.unknown_or_unseen = true;
  }
  return c;
}

}  // namespace vigil::completion::test
