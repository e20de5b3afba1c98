#pragma once
// The paper's experiments in simulation (issue 5, "Reproducing the paper"): N simulated depth or
// colour cameras of a scenario, each running the real camera code at one processing level
// (shared/pipeline CameraPipeline, the firmware's LevelEncoder + FrameSender over a real loopback
// UDP link), and the real gateway side (CameraIntake reassembly, CameraCompleter per camera,
// Fusion), all in this process and timed part by part with a steady clock:
//
//   camera    A.a .. the level's cut (CameraPipeline::process), the slowest camera of the cycle
//             (the cameras are separate boards working in parallel, as the paper's slaves)
//   transfer  encode + seal + send of every datagram + receive + reassembly at the gateway,
//             summed over the cameras (one star network, one receiving gateway)
//   gateway   the completion of every camera (the steps the level left) + the fusion (A.e, B.b,
//             C.b, C.c); completion and fusion are also reported apart (Fig. 4)
//
// Rendering the simulated images is the sensor's work and not timed. Frame k is the scene at
// t = (k mod frames-in-scenario) / fps, so runs longer than the scenario loop it, each frame
// with its own noise. Also measured per cycle: the true distance, the fused distance (C.c
// result), each level-5 camera's own distance, and the distance to the true objects' detections
// only (pieces holding a point of a true object: what the paper's Figs. 6 and 7 plot). With
// `silhouette`, a depth camera at level 1 also sends its segmentation with every foreground range
// replaced by "at the camera" (the whole cone of the silhouette, as a colour camera gives it; paper
// Fig. 6) to a second completer, and the same distances are measured from that.
//
// Allocation: everything at construction; run() is the steady cycle of the real code (this rig
// adds only fixed-size bookkeeping). Errors: the constructor throws std::runtime_error naming
// what failed (scenario, socket, learning); run() reports a camera whose frame did not arrive or
// did not complete as missing (counted; the cycle's distances are then those of the rest).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

namespace vigil::paper {

struct RigOptions {
  std::filesystem::path scenario;
  std::size_t cameras = 0;  // the first `cameras` of the scenario (0: all)
  int level = 3;            // 0..5, every camera
  bool silhouette = false;  // level 1 depth cameras only: also the segmentation-only distances
  bool per_camera = false;  // levels 0..4: also each camera's own distance to the objects
};

struct CycleTimes {
  double camera_ms = 0.0;      // slowest camera
  double camera_sum_ms = 0.0;  // all cameras (what one processor would spend)
  double transfer_ms = 0.0;
  double completion_ms = 0.0;
  double fusion_ms = 0.0;
  double gateway_ms() const { return completion_ms + fusion_ms; }
  double cycle_ms() const { return camera_ms + transfer_ms + gateway_ms(); }
};

struct Distances {
  double reported_m = 0.0;  // C.c result: what the gateway would use
  // To the scenario's objects only: the unknown pieces that hold a point of a true object (the
  // unseen space and other detections left out; what the paper's Figs. 6 and 7 plot; not safe).
  double objects_m = 0.0;
};

struct CycleResult {
  double t_s = 0.0;  // scenario time of the frame
  CycleTimes times;
  std::size_t bytes = 0;         // payload bytes of all cameras
  double truth_m = 0.0;          // true minimum distance robot <-> objects
  Distances fused;               // levels 0..4: the fusion of all cameras; level 5: C.c over them
  std::vector<double> level5_m;  // level 5: each camera's own distance (C.b)
  // With RigOptions::per_camera (levels 0..4): each camera alone, to the objects only (the
  // paper's image-based distance on the same detections; not timed).
  std::vector<double> camera_objects_m;
  Distances silhouette;     // with RigOptions::silhouette
  std::size_t missing = 0;  // cameras whose frame did not arrive or complete
  bool overflow = false;    // a fusion or pipeline capacity ran out (conservative)
};

class PaperRig {
 public:
  explicit PaperRig(const RigOptions& options);
  ~PaperRig();
  PaperRig(const PaperRig&) = delete;
  PaperRig& operator=(const PaperRig&) = delete;

  // One surveillance cycle on frame k of every camera. O(cameras x (image + fusion)).
  const CycleResult& run(std::uint64_t k);

  std::size_t cameras() const;
  int level() const;
  // Frames in the scenario (duration x slowest fps): where frame numbers wrap.
  std::uint64_t scenario_frames() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vigil::paper
