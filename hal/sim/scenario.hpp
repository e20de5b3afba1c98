#pragma once
// A simulated workcell scenario, read from YAML (schema: hal/sim/SCENARIO.md). SI units: metres,
// seconds, radians. Loading validates everything (ranges, counts, joint limits and speeds against
// the robot's URDF, unique ids, sensor frame-rate limits) so that a World built from a Scenario
// never meets bad input; every problem is a config::Error naming file, line, key and reason.
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "shared/camera/camera_file.hpp"
#include "shared/camera/camera_model.hpp"
#include "shared/config/error.hpp"
#include "shared/geometry/types.hpp"
#include "shared/robot/kinematic_model.hpp"

namespace vigil::sim {

// Frame-rate limits of the paper's sensors (PMD vision 19k, FireWire colour camera).
inline constexpr double kPmdMaxFps = 10.0;
inline constexpr double kColourMaxFps = 30.0;
// The renderers draw at most 128 dynamic primitives (raycast.hpp), the robot takes up to
// robot::kMaxPrimitives of them; far more objects than any cell needs.
inline constexpr std::size_t kMaxObjects = 112;
// The fixed size of the simulated human (issue 2): a cylinder.
inline constexpr double kHumanRadius = 0.25;
inline constexpr double kHumanHeight = 1.8;

// Surface properties the renderers use. albedo: linear RGB 0..255; reflectivity: 0..1 in the
// PMD's near infrared.
struct Material {
  std::array<std::uint8_t, 3> albedo{128, 128, 128};
  float reflectivity = 0.5f;
  bool textured = false;  // checker texture (floor, walls)
};

// Static axis-aligned box of the background (floor, wall, table).
struct BackgroundBox {
  std::string id;
  geo::Aabb box;
  Material material;
};

struct JointWaypoint {
  double t = 0.0;                             // s
  std::array<double, robot::kMaxJoints> q{};  // rad or m; first `dof` entries used
};

struct RobotSpec {
  std::filesystem::path urdf;  // resolved against the scenario file's folder
  geo::Pose base_to_world = geo::Pose::Identity();
  std::vector<JointWaypoint> trajectory;  // >= 1, times strictly increasing
  Material material;
  robot::KinematicModel model;  // loaded from `urdf`, base_to_world applied
};

// Optional overrides of a camera preset's intrinsics (unset fields keep the preset's value).
struct IntrinsicsOverride {
  std::optional<int> width, height;
  std::optional<double> fx, fy, cx, cy;
  std::optional<double> k1, k2, p1, p2, k3;
  void apply(cam::Intrinsics& in) const;
};

struct CameraSpec {
  std::string id;  // unique; [A-Za-z0-9][A-Za-z0-9_-]*, also a folder name in recordings
  cam::SensorType type = cam::SensorType::kPmd;
  geo::Vec3 position = geo::Vec3::Zero();
  std::optional<geo::Vec3> look_at;  // exactly one of look_at and rpy
  std::optional<geo::Vec3> rpy;      // camera (OpenCV axes) -> world rotation, URDF convention
  IntrinsicsOverride intrinsics;
  double fps = 0.0;  // (0, sensor max]
  int level = 0;     // processing level 0..5 (paper, Table I)
};

enum class ObjectShape : std::uint8_t { kBox, kCylinder, kSphere, kHuman };

struct PathWaypoint {
  double t = 0.0;                     // s
  geo::Vec3 xyz = geo::Vec3::Zero();  // bottom centre (box, cylinder, human) or centre (sphere)
};

struct ObjectSpec {
  std::string id;  // unique among objects
  ObjectShape shape = ObjectShape::kBox;
  geo::Vec3 size = geo::Vec3::Zero();  // box: full size x, y, z
  double radius = 0.0;                 // cylinder, sphere, human
  double height = 0.0;                 // cylinder, human
  std::vector<PathWaypoint> path;      // >= 1, times strictly increasing
  Material material;
};

struct Scenario {
  std::string source;              // file name as given (for messages)
  std::filesystem::path base_dir;  // folder that relative paths are resolved against
  double duration_s = 0.0;
  std::uint64_t seed = 0;
  geo::Aabb monitored_volume;
  // Optional: boxes no part of a person can enter, handed to the gateway as its
  // workcell.guarded_volumes (gateway/fusion/FUSION.md). The simulator does not enforce them: a
  // scenario whose objects enter one breaks the assumption (and the HIL truth check will say so).
  std::vector<geo::Aabb> guarded_volumes;
  std::vector<BackgroundBox> background;
  RobotSpec robot;
  std::vector<CameraSpec> cameras;  // >= 1
  std::vector<ObjectSpec> objects;
};

const char* to_string(cam::SensorType type);
const char* to_string(ObjectShape shape);
double max_fps(cam::SensorType type);

// Pose from a position and roll-pitch-yaw angles in the URDF convention (fixed axes X, Y, Z:
// R = Rz(yaw) Ry(pitch) Rx(roll)).
geo::Pose pose_from_xyz_rpy(const geo::Vec3& xyz, const geo::Vec3& rpy);

// Reads and validates a scenario file; relative paths in it are resolved against its folder.
// Throws config::Error.
Scenario load_scenario(const std::filesystem::path& path);
// Same from text (tests); `source_name` stands for the file in messages, `base_dir` resolves
// relative paths.
Scenario parse_scenario(const std::string& text, const std::string& source_name,
                        const std::filesystem::path& base_dir);

// The scenario's workcell as a camera of it runs it (vigil-cam --scenario): monitored volume, robot
// URDF and base, guarded volumes; what its workcell digest is taken of (PROTOCOL.md 5.5.1).
cam::Workcell workcell_of(const Scenario& s);

}  // namespace vigil::sim
