#pragma once
// What one camera contributes to a gateway cycle, whatever its level: the contract between
// gateway/completion (which finishes the steps a camera's level left) and gateway/fusion (A.e,
// B.b, C.b, C.c). Principle 1 of ARCHITECTURE.md: for every camera, the union of its pieces
// contains every unknown object in the monitored volume at capture time, except what may hide
// inside its kRobotShadow pieces (principle 2: the paper's known-object suppression).
#include <cstdint>
#include <span>

#include "shared/geometry/polytope.hpp"
#include "shared/geometry/types.hpp"
#include "shared/wire/payload_status.hpp"

namespace vigil::fusion {

enum class PieceKind : std::uint8_t {
  kUnknown,      // a detected object not explained by the robot: the cone behind its surface
  kUnseen,       // space the camera cannot see: rays with invalid depth, outside its view volume
  kRobotShadow,  // the robot's virtual detection: the cone behind the robot's pixels
};
// "unknown", "unseen", "robot_shadow" (the names in cycles.jsonl).
inline const char* to_string(PieceKind k) {
  switch (k) {
    case PieceKind::kUnknown:
      return "unknown";
    case PieceKind::kUnseen:
      return "unseen";
    case PieceKind::kRobotShadow:
      return "robot_shadow";
  }
  return "invalid";
}

struct Piece {
  const geo::Polytope* hull = nullptr;  // convex, world frame, metres; never empty
  PieceKind kind = PieceKind::kUnknown;
  geo::Aabb bounds;  // of hull (pruning)
};

// One camera, one frame, completed to hulls (levels 0..4 at the camera; the gateway did the
// rest), or the virtual part only (level 5: robot shadow and the space outside the view volume,
// for the plausibility check of principle 2).
struct CameraOccupancy {
  std::uint16_t camera_id = 0;
  int level = 0;                     // level the camera sent at
  std::uint64_t capture_ns = 0;      // capture time on the gateway's clock
  std::uint32_t robot_sequence = 0;  // robot state the robot pieces were rendered at
  std::span<const Piece> pieces;     // valid until the producer's next call
  bool degraded = false;             // a capacity overflowed: pieces merged (supersets)
  bool valid = false;                // false: nothing usable; the camera sees nothing
};

// A level-5 camera's own result (C.c input), with the time it was captured.
struct CameraDistance {
  std::uint16_t camera_id = 0;
  std::uint64_t capture_ns = 0;
  wire::MinimumDistance distance;
};

}  // namespace vigil::fusion
