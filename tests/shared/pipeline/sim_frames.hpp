#pragma once
// Simulator frames for the pipeline tests and benchmarks: the demo workcell (hal/sim), one
// renderer per camera, backgrounds learned from frames of the empty cell (static scene only:
// the cell as installed, as the paper learns it from the workcell's CAD model), and the ground
// truth coverage measure of issue 3's proof.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <span>
#include <vector>

#include "hal/sim/raycast.hpp"
#include "hal/sim/render_colour.hpp"
#include "hal/sim/render_depth.hpp"
#include "hal/sim/rng.hpp"
#include "hal/sim/scenario.hpp"
#include "hal/sim/world.hpp"
#include "shared/pipeline/camera_pipeline.hpp"
#include "shared/pipeline/colour_background.hpp"
#include "shared/pipeline/depth_background.hpp"
#include "shared/pipeline/image.hpp"
#include "shared/pipeline/labelling.hpp"

namespace vigil::pipeline::test {

inline std::filesystem::path demo_scenario() {
  return std::filesystem::path(VIGIL_SOURCE_DIR) / "hal/sim/scenarios/demo.yaml";
}

// One camera of a World with its renderer and frame buffers (allocated once).
class SimCamera {
 public:
  SimCamera(const sim::World& world, std::size_t index)
      : index_(index), model_(world.cameras()[index]) {
    width_ = model_.intrinsics.width;
    height_ = model_.intrinsics.height;
    const std::size_t n = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
    truth_.resize(n);
    if (depth()) {
      depth_ = std::make_unique<sim::DepthRenderer>(model_, world.scene(), sim::PmdNoise{});
      range_.resize(n);
      amplitude_.resize(n);
      valid_.resize(n);
    } else {
      colour_ = std::make_unique<sim::ColourRenderer>(model_, world.scene(), sim::ColourNoise{});
      raw_.resize(n);
    }
  }

  bool depth() const { return model_.type == cam::SensorType::kPmd; }

  // Depth cameras: also render the noise-free centre-ray frame (ideal range and amplitude, no
  // flying pixels) with every render(), for tests that need the true surface range.
  void enable_ideal(const sim::World& world) {
    if (!depth()) return;
    sim::PmdNoise quiet;
    quiet.range_sigma_m = 0.0;
    quiet.flying_pixel_probability = 0.0;
    ideal_ = std::make_unique<sim::DepthRenderer>(model_, world.scene(), quiet);
    ideal_range_.resize(range_.size());
    ideal_amplitude_.resize(range_.size());
    ideal_valid_.resize(range_.size());
    ideal_truth_.resize(range_.size());
  }
  std::span<const float> ideal_range() const { return ideal_range_; }
  std::span<const float> ideal_amplitude() const { return ideal_amplitude_; }
  std::span<const std::uint8_t> ideal_valid() const { return ideal_valid_; }
  int width() const { return width_; }
  int height() const { return height_; }
  double fps() const { return model_.fps; }

  // Renders frame k of the scene (seed as vigil-sim derives it). No heap allocation.
  void render(const sim::Scene& scene, std::uint64_t scenario_seed, std::uint64_t k, double t_s) {
    const std::uint64_t seed =
        sim::frame_seed(scenario_seed, static_cast<std::uint32_t>(index_), k);
    if (colour_) {
      colour_->render(scene, seed, t_s, {width_, height_, raw_, truth_});
      return;
    }
    depth_->render(scene, seed, {width_, height_, range_, amplitude_, valid_, truth_});
    if (ideal_)
      ideal_->render(scene, seed,
                     {width_, height_, ideal_range_, ideal_amplitude_, ideal_valid_, ideal_truth_});
  }

  DepthFrame depth_frame() const { return {width_, height_, range_, valid_, amplitude_}; }
  std::span<float> amplitude() { return amplitude_; }
  BayerFrame bayer_frame() const { return {width_, height_, raw_}; }
  std::span<const std::uint16_t> truth() const { return truth_; }
  std::span<float> range() { return range_; }
  std::span<std::uint8_t> valid() { return valid_; }
  std::span<std::uint8_t> raw() { return raw_; }
  double gain(std::uint64_t scenario_seed, std::uint64_t k, double t_s) const {
    return colour_ ? colour_->illumination_gain(
                         sim::frame_seed(scenario_seed, static_cast<std::uint32_t>(index_), k), t_s)
                   : 1.0;
  }

 private:
  std::size_t index_;
  cam::CameraModel model_;
  int width_ = 0;
  int height_ = 0;
  std::unique_ptr<sim::DepthRenderer> depth_;
  std::unique_ptr<sim::ColourRenderer> colour_;
  std::unique_ptr<sim::DepthRenderer> ideal_;
  std::vector<float> range_, amplitude_, ideal_range_, ideal_amplitude_;
  std::vector<std::uint8_t> ideal_valid_;
  std::vector<std::uint16_t> ideal_truth_;
  std::vector<std::uint8_t> valid_, raw_;
  std::vector<std::uint16_t> truth_;
};

// Frame k of the scenario (t = k / fps): the world at its time, the camera's image rendered, and
// the true robot state of that time in `joints`. Returns the frame's meta (captured at t).
inline FrameMeta render_frame(sim::World& world, SimCamera& cam, std::uint64_t seed,
                              std::uint64_t k, RobotJoints& joints) {
  const double t = static_cast<double>(k) / cam.fps();
  world.set_time(t);
  cam.render(world.scene(), seed, k, t);
  joints.sequence = static_cast<std::uint32_t>(k);
  joints.measured_ns = static_cast<std::uint64_t>(t * 1e9);
  joints.dof = world.robot_model().dof;
  const auto q = world.joint_state();
  std::copy(q.begin(), q.end(), joints.q.begin());
  FrameMeta meta;
  meta.frame_number = static_cast<std::uint32_t>(k);
  meta.capture_ns = joints.measured_ns;
  return meta;
}

// render_frame(), then the camera's pipeline on it with the true robot state.
inline const FrameResult& render_and_process(sim::World& world, SimCamera& cam,
                                             CameraPipeline& pipe, std::uint64_t seed,
                                             std::uint64_t k, RobotJoints& joints) {
  const FrameMeta meta = render_frame(world, cam, seed, k, joints);
  return cam.depth() ? pipe.process(cam.depth_frame(), meta, &joints)
                     : pipe.process(cam.bayer_frame(), meta, &joints);
}

// Random point on the surface of a box, cylinder or sphere primitive (capsules: false), for
// ground-truth samples.
inline bool surface_point(const sim::ScenePrimitive& p, std::mt19937& rng, geo::Vec3& out) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  switch (p.kind) {
    case sim::ShapeKind::kBox: {
      const geo::Vec3 h = p.box.half_extents;
      geo::Vec3 q(h.x() * (2 * u(rng) - 1), h.y() * (2 * u(rng) - 1), h.z() * (2 * u(rng) - 1));
      const int axis = static_cast<int>(u(rng) * 3) % 3;
      q[axis] = u(rng) < 0.5 ? -h[axis] : h[axis];
      out = p.box.pose * q;
      return true;
    }
    case sim::ShapeKind::kCylinder: {
      const double r = p.cylinder.radius, hh = p.cylinder.half_height;
      const double a = 6.283185307179586 * u(rng);
      geo::Vec3 q;
      if (u(rng) < 0.8) {
        q = geo::Vec3(r * std::cos(a), r * std::sin(a), hh * (2 * u(rng) - 1));
      } else {
        const double s = r * std::sqrt(u(rng));
        q = geo::Vec3(s * std::cos(a), s * std::sin(a), u(rng) < 0.5 ? -hh : hh);
      }
      out = p.cylinder.pose * q;
      return true;
    }
    case sim::ShapeKind::kSphere: {
      geo::Vec3 d(2 * u(rng) - 1, 2 * u(rng) - 1, 2 * u(rng) - 1);
      if (d.norm() < 1e-3) d = geo::Vec3::UnitZ();
      out = p.sphere.center + p.sphere.radius * d.normalized();
      return true;
    }
    case sim::ShapeKind::kCapsule:
      return false;
  }
  return false;
}

// Ground truth of a frame: the scene's primitives prepared for rays from the camera's focal
// point (first surface along a ray, as the renderer sees it).
class TruthRays {
 public:
  TruthRays(const sim::Scene& scene, const cam::CameraModel& model) : origin_(model.focal_point()) {
    for (const sim::ScenePrimitive& p : scene.static_primitives)
      prims_.push_back(sim::prepare(p, origin_));
    for (const sim::ScenePrimitive& p : scene.dynamic_primitives)
      prims_.push_back(sim::prepare(p, origin_));
  }
  // First surface along the unit direction: its truth id and distance.
  std::uint16_t first_hit(const geo::Vec3& dir, double& t_hit) const {
    t_hit = std::numeric_limits<double>::infinity();
    std::uint16_t id = sim::kTruthNone;
    for (const sim::PreparedPrimitive& p : prims_) {
      const double th = sim::hit_distance(p, dir);
      if (th < t_hit) {
        t_hit = th;
        id = p.truth_id;
      }
    }
    return id;
  }
  // p (on the surface of primitive truth_id) is the first surface along its ray: the camera
  // sees it, unless its pixel is outside the image.
  bool visible(const geo::Vec3& p, std::uint16_t truth_id) const {
    const geo::Vec3 d = p - origin_;
    const double dist = d.norm();
    double t_hit = 0.0;
    return dist > 0.0 && first_hit(d / dist, t_hit) == truth_id && std::abs(t_hit - dist) <= 1e-6;
  }
  const geo::Vec3& origin() const { return origin_; }

 private:
  geo::Vec3 origin_;
  std::vector<sim::PreparedPrimitive> prims_;
};

// A visible object surface point with the pixel it falls in.
struct SurfaceSample {
  geo::Vec3 p;
  int x = 0, y = 0;
};

// Up to per_primitive samples per unknown-object primitive, visible from the camera (the first
// hit along the ray is that point) and inside the image.
inline std::vector<SurfaceSample> visible_object_points(const sim::Scene& scene,
                                                        const cam::CameraModel& model,
                                                        std::mt19937& rng, int per_primitive) {
  const TruthRays rays(scene, model);
  std::vector<SurfaceSample> out;
  const int w = model.intrinsics.width, h = model.intrinsics.height;
  for (const sim::ScenePrimitive& prim : scene.dynamic_primitives) {
    if (prim.truth_id < sim::kTruthFirstObject) continue;
    for (int i = 0; i < per_primitive; ++i) {
      geo::Vec3 p;
      if (!surface_point(prim, rng, p)) break;
      if (!rays.visible(p, prim.truth_id)) continue;
      const std::optional<geo::Vec2> px = model.project(p);
      if (!px || !model.in_image(*px)) continue;
      SurfaceSample s;
      s.p = p;
      s.x = std::clamp(static_cast<int>(std::lround(px->x())), 0, w - 1);
      s.y = std::clamp(static_cast<int>(std::lround(px->y())), 0, h - 1);
      out.push_back(s);
    }
  }
  return out;
}

// Training frames are drawn from a seed stream the run never uses.
inline constexpr std::uint64_t kTrainingFrameBase = 1u << 30;

inline DepthBackgroundModel learn_depth(SimCamera& cam, std::uint64_t seed,
                                        const DepthLearnParams& p = {}) {
  DepthBackgroundLearner learner(cam.width(), cam.height(), p);
  const sim::Scene empty;  // the renderer's background is the static cell
  for (int k = 0; k < p.frames; ++k) {
    cam.render(empty, seed, kTrainingFrameBase + static_cast<std::uint64_t>(k), 0.0);
    learner.add(cam.depth_frame());
  }
  return learner.finish();
}

inline ColourBackgroundModel learn_colour(SimCamera& cam, std::uint64_t seed,
                                          const ColourLearnParams& p = {}) {
  ColourBackgroundLearner learner(cam.width(), cam.height(), p);
  const sim::Scene empty;
  for (int k = 0; k < p.frames; ++k) {  // the first second of the run's illumination drift
    cam.render(empty, seed, kTrainingFrameBase + static_cast<std::uint64_t>(k),
               static_cast<double>(k) / cam.fps());
    learner.add(cam.bayer_frame());
  }
  return learner.finish();
}

// Issue 3's completeness measure for one frame: an object (truth id >= kTruthFirstObject)
// "counts" when its visible pixels contain a full 3x3 block; it is covered when every one of
// its visible pixels lies inside some detected silhouette (or, for depth, is kInvalid: such a
// ray counts as occupied downstream, when invalid_counts is set). Pixels with exempt[i] != 0 are
// not required (an empty span: none exempt).
struct Coverage {
  int objects = 0;          // counting objects in the frame
  int covered_objects = 0;  // of which every pixel is covered
  long object_pixels = 0;   // pixels of counting objects
  long uncovered_pixels = 0;
  long foreground_pixels = 0;  // object pixels classified foreground
};

inline Coverage measure_coverage(std::span<const std::uint16_t> truth,
                                 ImageView<const std::uint8_t> classes,
                                 const LabellingResult& labels, bool invalid_counts,
                                 std::span<const std::uint8_t> exempt = {}) {
  Coverage cov;
  const int w = classes.width, h = classes.height;
  auto id_at = [&](int x, int y) { return truth[static_cast<std::size_t>(y) * w + x]; };
  std::vector<std::uint16_t> ids;
  for (int y = 1; y + 1 < h; ++y) {
    for (int x = 1; x + 1 < w; ++x) {
      const std::uint16_t id = id_at(x, y);
      if (id < sim::kTruthFirstObject) continue;
      if (std::find(ids.begin(), ids.end(), id) != ids.end()) continue;
      bool block = true;
      for (int dy = -1; dy <= 1 && block; ++dy)
        for (int dx = -1; dx <= 1 && block; ++dx)
          block = id_at(x + dx, y + dy) == id;
      if (block) ids.push_back(id);
    }
  }
  for (const std::uint16_t id : ids) {
    ++cov.objects;
    long uncovered = 0;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        if (id_at(x, y) != id) continue;
        ++cov.object_pixels;
        const std::uint8_t c = classes.at(x, y);
        cov.foreground_pixels += c == kForeground;
        if (!exempt.empty() && exempt[static_cast<std::size_t>(y) * w + x] != 0) continue;
        if (invalid_counts && c == kInvalid) continue;
        bool inside = false;
        for (const Component& k : labels.components) {
          if (x < k.box.x0 || x > k.box.x1 || y < k.box.y0 || y > k.box.y1) continue;
          if (inside_silhouette(k.silhouette, x, y)) {
            inside = true;
            break;
          }
        }
        uncovered += !inside;
      }
    }
    cov.uncovered_pixels += uncovered;
    cov.covered_objects += uncovered == 0;
  }
  return cov;
}

}  // namespace vigil::pipeline::test
