#pragma once
// Writes simulated frames to disk in formats that OpenCV (cv::imread) and numpy (np.load) read,
// with a YAML sidecar per camera (calibration, per-frame timestamps and files). The layout is
// documented in hal/sim/RECORDING.md. Recording is not on the hot path: it may allocate.
// Every failure (cannot create a folder, cannot write a file) is a RecordError naming the path.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "hal/sim/frames.hpp"
#include "shared/camera/camera_model.hpp"

namespace vigil::sim {

class RecordError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// --- file formats (also used by tests) -------------------------------------------------------

// Binary PGM (Netpbm P5), 8 bit: maxval 255.
void write_pgm(const std::filesystem::path& path, int width, int height,
               std::span<const std::uint8_t> pixels);
// Binary PGM, 16 bit: maxval 65535, big-endian samples as Netpbm specifies.
void write_pgm(const std::filesystem::path& path, int width, int height,
               std::span<const std::uint16_t> pixels);
// numpy .npy format version 1.0: little-endian float32 ('<f4'), C order, shape (rows, cols).
void write_npy(const std::filesystem::path& path, int rows, int cols, std::span<const float> data);
// The .npy header (magic, version, length, dict, padding to a multiple of 64 bytes).
std::string npy_header_f32(int rows, int cols);

// Radial range in metres -> the 16-bit PGM value: millimetres, rounded; 0 for an invalid pixel;
// a valid pixel never maps to 0 (clamped to 1..65535).
std::uint16_t range_to_mm(float range_m, bool valid);

// --- recorder --------------------------------------------------------------------------------

struct RecordedCamera {
  std::string id;  // folder name (scenario ids are restricted to [A-Za-z0-9_-])
  cam::CameraModel model;
  int level = 0;
  std::uint16_t node_id = 0;  // id on the camera network, written when nonzero
  // The first background_frames frames written show the empty cell (RECORDING.md); written to
  // the sidecar as background_frames when nonzero. The caller writes them first.
  std::uint64_t background_frames = 0;
};

// The cell the cameras watch, written into every sidecar so that a recording's camera.yaml
// describes the camera completely to vigil-cam (shared/camera/camera_file.hpp).
struct RecordedWorkcell {
  geo::Aabb monitored_volume;
  std::filesystem::path robot_urdf;
  geo::Pose robot_base = geo::Pose::Identity();
  std::vector<geo::Aabb> guarded_volumes;  // the scenario's (written only when there are some)
};

struct RecorderOptions {
  bool truth = false;                   // also write the per-pixel truth id image
  std::string scenario;                 // source file, for recording.yaml
  std::uint64_t seed = 0;               // scenario seed, for recording.yaml
  std::vector<std::string> object_ids;  // truth id 3 + k names object_ids[k]
  std::optional<RecordedWorkcell> workcell;
};

class Recorder {
 public:
  // Creates `dir` and one folder per camera, writes recording.yaml and each camera.yaml header.
  Recorder(const std::filesystem::path& dir, std::vector<RecordedCamera> cameras,
           RecorderOptions options = {});
  ~Recorder();  // closes the sidecars (without frame_count if finish() was not called)
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Frame `index` of camera `camera` (index into the constructor's list), taken at t_s.
  // Throws std::invalid_argument when the frame size does not match the camera model.
  void write_depth(std::size_t camera, std::uint64_t index, double t_s, const DepthFrameView& f);
  void write_colour(std::size_t camera, std::uint64_t index, double t_s, const BayerFrameView& f);

  // Appends frame_count to every sidecar (marks the recording complete) and closes them.
  void finish();

  const std::filesystem::path& dir() const { return dir_; }
  std::filesystem::path camera_dir(std::size_t camera) const;

 private:
  struct CameraState;
  void append_frame(CameraState& c, std::uint64_t index, double t_s, const std::string& files);

  std::filesystem::path dir_;
  RecorderOptions options_;
  std::vector<std::unique_ptr<CameraState>> cameras_;
};

}  // namespace vigil::sim
