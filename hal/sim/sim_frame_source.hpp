#pragma once
// The simulated workcell as a HAL frame source: one camera of a scenario, rendered frame by
// frame into a ring of buffers allocated at construction, paced against a hal::Clock, so the
// camera firmware runs on the simulator exactly as on a board (the "sim" backend).
//
// Frame k of the scenario shows the world at t = k / fps with the noise of
// frame_seed(scenario seed, camera index, k): the same pixels vigil-sim renders and records.
// Optionally the first background_frames frames show the empty cell (the static background
// only: no robot, no objects), as a camera sees the cell before it is put into operation; the
// pipeline learns its background from them, and the scenario starts after them. PMD frames
// carry range (0 where invalid), amplitude and confidence (0 invalid, 255 valid); colour frames
// the RGGB mosaic. The ground truth of each lent frame is available for tests (truth()).
//
// The robot follows the scenario's trajectory unless set_robot_joints() overrides it (the HIL
// or the gateway drives the robot); trajectory_joints() gives standalone firmware the robot
// state the scenario implies. After construction dequeue(), enqueue(), render_background() and
// a successful set_robot_joints() perform no heap allocation. One thread owns a source.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "hal/api/clock.hpp"
#include "hal/api/frame_source.hpp"
#include "hal/posix/frame_ring.hpp"
#include "hal/sim/render_colour.hpp"
#include "hal/sim/render_depth.hpp"
#include "hal/sim/world.hpp"

namespace vigil::sim {

// Training frames of the empty cell draw their noise from seeds the scenario's frames never
// use (the pipeline tests learn with the same seeds: tests/shared/pipeline/sim_frames.hpp).
inline constexpr std::uint64_t kBackgroundSeedBase = std::uint64_t{1} << 30;

struct SimSourceOptions {
  int ring_size = 4;  // capture buffers (the board's ring_buffers), 1..posix::kMaxRingSize
  // Scenario frames to deliver before kEnd. nullopt: the frames within the scenario's duration
  // (k / fps < duration_s, as vigil-sim renders them); a value: exactly that many (past the
  // duration the world holds its final state, as the trajectory and paths do).
  std::optional<std::uint64_t> max_frames;
  int background_frames = 0;  // empty-cell frames first (sequence 0..N-1), >= 0
  // Sleep until each frame's capture time; a consumer that falls more than a frame behind
  // gets the newest due frame, the skipped ones counted as dropped (hal/posix/frame_pacing.hpp).
  // Off: every frame at once, in order (lockstep runs, tests).
  bool pacing = true;
  // Capture time of sequence 0 on the clock; nullopt: the clock's time at construction.
  std::optional<std::uint64_t> start_ns;
  PmdNoise pmd_noise;  // sensor models: vigil-sim's defaults
  ColourNoise colour_noise;
};

class SimFrameSource final : public hal::FrameSource {
 public:
  // `world` and `clock` must outlive the source. Several sources may share a world: each
  // frame moves the world to its own time before rendering. Throws std::invalid_argument for a
  // camera id the scenario does not have (naming it and listing the scenario's ids) or for
  // options out of range. Allocates the ring and the renderer (start-up).
  SimFrameSource(World& world, std::string_view camera_id, hal::Clock& clock,
                 const SimSourceOptions& options = {});
  SimFrameSource(const SimFrameSource&) = delete;
  SimFrameSource& operator=(const SimFrameSource&) = delete;

  // --- hal::FrameSource ----------------------------------------------------------------------
  const hal::SourceInfo& info() const override { return info_; }
  // kOk: the next frame (sequence = frame number counted from 0 including background frames,
  // capture_ns = start_ns + sequence / fps * 1e9; kAfterDrop after skipped frames); kTimeout
  // (pacing: the next frame is due later than timeout_ns from now); kEnd after the last frame;
  // kNoBuffer when every buffer is lent; kError when rendering failed (last_error()). No heap.
  hal::CaptureResult dequeue(std::uint64_t timeout_ns) override;
  void enqueue(hal::Frame& frame) override;
  hal::SourceStats stats() const override { return stats_; }
  std::string_view last_error() const override { return {error_.data(), error_length_}; }

  // --- simulation ----------------------------------------------------------------------------
  // Overwrites the pixels of a lent frame with training frame k of the empty cell: static
  // background only, noise of seed kBackgroundSeedBase + k (colour: illumination at k / fps).
  // Sequence, capture time and flags stay. Returns false (a usage error, counted) for a frame
  // this source has not lent. No heap.
  bool render_background(std::uint64_t k, hal::Frame& frame);

  // The robot from now on (forwarded to World::set_joint_state). Returns false and keeps the
  // previous robot state for a wrong count, a non-finite value or a value beyond a joint
  // limit; last_error() says which. No heap when the state is accepted.
  bool set_robot_joints(std::span<const double> q);
  // Back to the scenario's trajectory.
  void follow_trajectory() { world_.follow_trajectory(); }
  // The scenario's trajectory at t: the robot state the camera assumes when no gateway
  // answers. q.size() must be robot_dof() (else std::invalid_argument). O(log waypoints).
  void trajectory_joints(double t_s, std::span<double> q) const {
    world_.trajectory_joints(t_s, q);
  }
  int robot_dof() const { return world_.robot_model().dof; }

  // Capture time of a sequence number, and the scenario time it shows (negative for the
  // background frames: the scenario has not started).
  std::uint64_t capture_ns(std::uint64_t sequence) const;
  double scenario_time(std::uint64_t sequence) const;
  // Background frames plus scenario frames.
  std::uint64_t frame_count() const { return total_frames_; }

  // Ground-truth id per pixel (hal/sim/scene.hpp) of a frame this source has lent; empty for
  // any other frame. Tests and evaluation only: the pipeline never reads it.
  std::span<const std::uint16_t> truth(const hal::Frame& frame) const;

  const cam::CameraModel& camera() const { return camera_; }
  std::size_t camera_index() const { return camera_index_; }
  const World& world() const { return world_; }
  // Frames given back that were not lent (foreign, copies, twice) and render_background() on
  // such frames.
  std::uint64_t usage_errors() const { return ring_.usage_errors() + extra_usage_errors_; }

 private:
  void render_into(hal::Frame& frame, int slot, const Scene& scene, std::uint64_t seed, double t_s);
  void set_error(const char* what, const char* detail);

  World& world_;
  hal::Clock& clock_;
  SimSourceOptions options_;
  std::size_t camera_index_ = 0;
  cam::CameraModel camera_;
  std::optional<DepthRenderer> depth_;
  std::optional<ColourRenderer> colour_;
  const Scene empty_;  // the empty cell: the renderers' precomputed static background only
  hal::SourceInfo info_;
  posix::FrameRing ring_;
  std::vector<std::uint16_t> truth_;  // one plane per ring slot
  std::uint64_t start_ns_ = 0;
  std::uint64_t total_frames_ = 0;
  std::uint64_t next_ = 0;  // next sequence to deliver
  std::optional<std::uint64_t> last_delivered_;
  hal::SourceStats stats_;
  std::uint64_t extra_usage_errors_ = 0;
  std::array<char, 512> error_{};
  std::size_t error_length_ = 0;
};

}  // namespace vigil::sim
