#pragma once
// Simulated cameras for the fusion tests: each scenario camera runs the shared CameraPipeline at
// level 5 on simulator frames (hal/sim), and its result is turned into what gateway/completion
// would hand the fusion (occupancy.hpp): every hull with its kind (kDetected -> kUnknown,
// kUnseen -> kUnseen, kRobot -> kRobotShadow) plus the outside-view-volume pieces, or for a
// level-5 camera its distance and its virtual part only (robot shadow + outside pieces).
#include <algorithm>
#include <filesystem>
#include <memory>
#include <vector>

#include "gateway/fusion/fusion.hpp"
#include "gateway/fusion/occupancy.hpp"
#include "hal/sim/scenario.hpp"
#include "hal/sim/world.hpp"
#include "shared/pipeline/camera_pipeline.hpp"
#include "tests/shared/pipeline/sim_frames.hpp"

namespace vigil::fusion::test {

inline std::filesystem::path source_path(const char* rel) {
  return std::filesystem::path(VIGIL_SOURCE_DIR) / rel;
}

class SimRig {
 public:
  // settings.level is forced to 5 (the fusion tests take every output of that level).
  explicit SimRig(const std::filesystem::path& scenario,
                  const pipeline::PipelineSettings& settings = {})
      : world_(sim::load_scenario(scenario)) {
    for (std::size_t c = 0; c < world_.cameras().size(); ++c)
      cams_.push_back(std::make_unique<Cam>(world_, c, settings));
  }

  sim::World& world() { return world_; }
  std::size_t cameras() const { return cams_.size(); }
  bool depth(std::size_t c) const { return cams_[c]->sim.depth(); }

  // Renders and processes camera c at time t (world set to t; the true robot state).
  void capture(std::size_t c, double t) {
    Cam& cam = *cams_[c];
    world_.set_time(t);
    const auto k = static_cast<std::uint64_t>(std::llround(t * cam.sim.fps()));
    cam.sim.render(world_.scene(), world_.scenario().seed, k, t);
    pipeline::RobotJoints j;
    j.sequence = static_cast<std::uint32_t>(k);
    j.measured_ns = static_cast<std::uint64_t>(std::llround(t * 1e9));
    j.dof = world_.robot_model().dof;
    const auto q = world_.joint_state();
    std::copy(q.begin(), q.end(), j.q.begin());
    pipeline::FrameMeta meta;
    meta.frame_number = static_cast<std::uint32_t>(k);
    meta.capture_ns = j.measured_ns;
    const pipeline::FrameResult& r = cam.sim.depth()
                                         ? cam.pipe->process(cam.sim.depth_frame(), meta, &j)
                                         : cam.pipe->process(cam.sim.bayer_frame(), meta, &j);
    cam.ok = r.ok;
    cam.distance = r.distance;
    cam.capture_ns = meta.capture_ns;
    const pipeline::Occupancy& o = cam.pipe->occupancy();
    cam.all.clear();
    cam.virt.clear();
    for (std::size_t i = 0; o.ok && i < o.hulls.size(); ++i) {
      Piece p;
      p.hull = o.hulls[i];
      p.bounds = p.hull->bounds();
      p.kind = o.kinds[i] == wire::ObjectKind::kDetected ? PieceKind::kUnknown
               : o.kinds[i] == wire::ObjectKind::kUnseen ? PieceKind::kUnseen
                                                         : PieceKind::kRobotShadow;
      cam.all.push_back(p);
      if (p.kind == PieceKind::kRobotShadow || i >= o.outside_first) cam.virt.push_back(p);
    }
    cam.degraded = (o.info.flags & wire::frame_flag::kDegraded) != 0;
    cam.valid = o.ok;
  }

  // Camera c as a level 0..4 camera (complete occupancy).
  CameraOccupancy full(std::size_t c, int level = 4) const {
    const Cam& cam = *cams_[c];
    CameraOccupancy o;
    o.camera_id = static_cast<std::uint16_t>(c + 1);
    o.level = level;
    o.capture_ns = cam.capture_ns;
    o.pieces = cam.all;
    o.degraded = cam.degraded;
    o.valid = cam.valid;
    return o;
  }
  // Camera c as a level-5 camera: its virtual part.
  CameraOccupancy virtual_part(std::size_t c) const {
    CameraOccupancy o = full(c, 5);
    o.pieces = cams_[c]->virt;
    return o;
  }
  CameraDistance distance(std::size_t c) const {
    CameraDistance d;
    d.camera_id = static_cast<std::uint16_t>(c + 1);
    d.capture_ns = cams_[c]->capture_ns;
    d.distance = cams_[c]->distance;
    return d;
  }
  double level5_distance(std::size_t c) const {
    return static_cast<double>(cams_[c]->distance.distance);
  }
  std::size_t pieces(std::size_t c) const { return cams_[c]->all.size(); }

  // The safety zone (margin 0: the robot's collision primitives, as the truth uses) at the
  // world's current time.
  pipeline::SafetyZone zone() const {
    pipeline::SafetyZone z;
    pipeline::build_safety_zone(world_.robot_geometry(), 0.0, z);
    return z;
  }

 private:
  struct Cam {
    Cam(const sim::World& w, std::size_t c, pipeline::PipelineSettings s) : sim(w, c) {
      pipeline::PipelineCapacity cap;
      cap.max_objects = 32;
      cap.max_unseen_objects = 32;
      cap.max_pixels_per_object = sim.depth() ? 19200 : 65536;
      cap.max_hull_vertices = 64;
      s.level = 5;
      pipe = std::make_unique<pipeline::CameraPipeline>(w.cameras()[c], w.robot_model(),
                                                        w.scenario().monitored_volume, cap, s);
      const sim::Scene empty;
      for (int k = 0; !pipe->learning_done(); ++k) {
        sim.render(empty, w.scenario().seed,
                   pipeline::test::kTrainingFrameBase + static_cast<std::uint64_t>(k),
                   k / sim.fps());
        if (sim.depth()) {
          pipe->learn(sim.depth_frame());
        } else {
          pipe->learn(sim.bayer_frame());
        }
      }
      pipe->finish_learning();
      all.reserve(8192);
      virt.reserve(8192);
    }
    pipeline::test::SimCamera sim;
    std::unique_ptr<pipeline::CameraPipeline> pipe;
    std::vector<Piece> all, virt;
    wire::MinimumDistance distance;
    std::uint64_t capture_ns = 0;
    bool ok = false, valid = false, degraded = false;
  };

  sim::World world_;
  std::vector<std::unique_ptr<Cam>> cams_;
};

inline FusionConfig sim_config(const sim::World& w) {
  FusionConfig c;
  c.monitored_volume = w.scenario().monitored_volume;
  c.max_cameras = 4;
  c.max_pieces_per_camera = 1024;
  return c;
}

}  // namespace vigil::fusion::test
