#pragma once
// Camera description file: exactly the sidecar camera.yaml that `vigil-sim --record` writes
// (hal/sim/RECORDING.md, "Sidecar camera.yaml"), so a recording's camera.yaml describes a
// camera to the firmware (`vigil-cam --camera FILE`) and to the gateway: id, type, level,
// calibration (intrinsics, OpenCV distortion, camera_to_world), view volume bounds, frame rate,
// and, for a recording, its per-frame file kinds and frames. A live camera's file omits files
// and frames; an `iidc` block (the FireWire camera's GUID and mode) is accepted here and kept
// unparsed for the IIDC backend.
//
// Loading checks everything it can: the shape and ranges of every value, camera_to_world a
// rigid transform (rotation rows orthonormal, det +1, last row 0 0 0 1), camera_matrix equal
// to the intrinsics, the principal point on the sensor, the frame rate within the sensor's
// maximum, file kinds that the camera type records, frames in increasing order, frame_count
// equal to the frames listed. Every problem is a config::Error naming file, line, key and
// reason, e.g.
//   rec/pmd1/camera.yaml:14: camera_to_world: rows 0..2 are not orthonormal (...)
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

// CameraFile holds a YamlNode (the iidc block): copying or assigning a CameraFile needs
// yaml-cpp's inline Node members, which yaml_reader.hpp's <node.h> only declares.
#include <yaml-cpp/node/impl.h>

#include "shared/camera/camera_model.hpp"
#include "shared/config/yaml_reader.hpp"
#include "shared/wire/payload_image.hpp"

namespace vigil::cam {

// The per-frame file kinds of a recording (RECORDING.md, "Layout").
enum class FrameFileKind : std::uint8_t {
  kRangeMm,    // range_mm: PGM uint16, millimetres, 0 = invalid (pmd)
  kValid,      // valid: PGM uint8, 255 valid, 0 invalid (pmd)
  kRangeM,     // range_m: .npy float32, metres, NaN = invalid (pmd)
  kAmplitude,  // amplitude: .npy float32, normalised 0..1 (pmd)
  kBayer,      // bayer: PGM uint8 raw mosaic (colour)
  kTruth,      // truth: PGM uint16 ground-truth ids (either; tests and evaluation only)
};
inline constexpr std::size_t kFrameFileKinds = 6;

// The key of a kind in the file ("range_mm", ...).
const char* to_string(FrameFileKind kind);
// True when a camera of this type records files of this kind.
bool records(SensorType type, FrameFileKind kind);

struct ReplayFrame {
  std::uint64_t index = 0;                         // frame index of the recording (increasing)
  double t_s = 0.0;                                // scenario time of the exposure (increasing)
  std::array<std::string, kFrameFileKinds> files;  // file name per kind; empty: not recorded

  const std::string& file(FrameFileKind kind) const {
    return files[static_cast<std::size_t>(kind)];
  }
};

// The cell as the camera's pipeline needs it.
struct Workcell {
  geo::Aabb monitored_volume;                    // surveilled box, world frame (max > min)
  std::string robot_urdf;                        // resolved against the camera file's folder
  geo::Pose robot_base = geo::Pose::Identity();  // URDF root link -> world (rigid)
  // Optional: boxes no part of a person can enter (a solid pedestal, a space enclosed with ISO
  // 13857 reach distances), inside the monitored volume, at most kMaxGuardedVolumes. Neither the
  // gateway's fusion nor a level-5 camera counts occupied space inside them
  // (shared/pipeline/guarded_distance.hpp, gateway/fusion/FUSION.md); declare the same boxes in
  // the gateway's and the cameras' files.
  std::vector<geo::Aabb> guarded_volumes;
};
inline constexpr std::size_t kMaxGuardedVolumes = 8;

struct CameraFile {
  std::string id;
  std::uint16_t node_id = 1;  // the camera's id on the camera network, 1..65534
  std::string path;           // the file as given (for messages)
  std::string directory;      // its folder, as given ("." for a bare name): frame files are in it
  CameraModel model;          // the type's sensor preset, calibrated by this file
  int level = 0;              // distributed processing level 0..5
  wire::BayerPattern bayer_pattern = wire::BayerPattern::kRggb;  // colour cameras
  std::array<bool, kFrameFileKinds> kinds{};  // kinds declared in `files` (each frame has each)
  std::vector<ReplayFrame> frames;            // empty for a live camera
  bool complete = false;                      // frame_count present: the recording finished
  std::optional<Workcell> workcell;           // absent: the file calibrates a camera only
  std::optional<config::YamlNode> iidc;       // the `iidc` block, for the IIDC backend to read
  // The first background_frames frames show the empty cell, for the background to be learned
  // from (hal/sim/RECORDING.md); the rest are the cell in operation. At most frames.size().
  std::uint64_t background_frames = 0;

  bool has_kind(FrameFileKind kind) const { return kinds[static_cast<std::size_t>(kind)]; }
  // directory / frame.file(kind).
  std::string file_path(const ReplayFrame& frame, FrameFileKind kind) const;
};

// The `workcell` block (also the gateway configuration's): monitored volume, robot URDF
// (relative paths resolved against `directory`, which must hold the file), robot base pose.
// Throws config::Error.
Workcell parse_workcell(const config::YamlNode& n, const std::string& directory);

// A `guarded_volumes` list (the workcell's, also a scenario's): at most kMaxGuardedVolumes
// {min, max} boxes, each inside `monitored`. Throws config::Error naming the item.
std::vector<geo::Aabb> parse_guarded_volumes(const config::YamlNode& list,
                                             const geo::Aabb& monitored);

// Reads and validates a camera file. Throws config::Error.
CameraFile load_camera_file(const std::string& path);
// Same from text (tests): `source_name` stands for the file in messages and `directory` is the
// folder of the frame files.
CameraFile parse_camera_file(const std::string& text, const std::string& source_name,
                             const std::string& directory);

}  // namespace vigil::cam
