#pragma once
// The 3D scene of one gateway cycle for people (the web view, the HTML report): the fused unknown
// objects (convex polytopes), the robot's primitives at the joint state the fusion ran against,
// and the minimum-distance line, as one JSON object (format: gateway/web/WEB.md). SnapshotLog
// writes a bounded selection of them as JSON Lines (--snapshots-jsonl).
//
// Fused objects are recomputed here for display only (the Fusion does not enumerate them: it
// prunes by distance): a depth-first intersection over the fused cameras' pieces, cut to the
// monitored volume, keeping tuples with at least one detected (kUnknown) piece; space seen by no
// camera (unseen-only tuples) and suppressed robot shadow are not drawn. Pieces are shown
// without the fusion's growth by v_h * age. The search has a clip budget and an object cap;
// when either runs out, objects_complete is false in the JSON (never silently).
//
// Memory: every buffer is sized in the constructor; build() allocates nothing. Not thread-safe.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "gateway/service/gateway.hpp"
#include "shared/geometry/clip.hpp"
#include "shared/geometry/polytope.hpp"

namespace vigil::gateway {

struct SnapshotOptions {
  std::size_t max_objects = 48;           // fused objects written
  std::size_t max_clips = 600;            // polytope intersections per build (bounds its time)
  std::size_t buffer_bytes = 192 * 1024;  // one JSON object
};

class SnapshotBuilder {
 public:
  // Sizes every buffer. Throws std::invalid_argument for a zero option.
  SnapshotBuilder(const GatewayConfig& config, SnapshotOptions options = {});
  ~SnapshotBuilder();
  SnapshotBuilder(const SnapshotBuilder&) = delete;
  SnapshotBuilder& operator=(const SnapshotBuilder&) = delete;

  // The scene of gw's last cycle r (r = gw's last report), `reason` saying why it was taken;
  // t in seconds since origin_ns (as format_cycle_json's, so t matches cycles.jsonl). Returns the
  // JSON text (no newline), valid until the next call; empty when even the scene without objects
  // does not fit the buffer (counted in failures()). No heap. Time: at most max_clips
  // intersections, O(pieces * cameras) bounding-box tests, O(output) formatting.
  std::string_view build(const Gateway& gw, const CycleReport& r, std::string_view reason,
                         std::uint64_t origin_ns = 0);

  std::uint64_t builds() const { return builds_; }
  std::uint64_t incomplete() const { return incomplete_; }  // objects_complete was false
  std::uint64_t failures() const { return failures_; }

 private:
  void fuse(const Gateway& gw, const CycleReport& r);
  void descend(std::size_t depth, bool has_unknown);

  geo::Aabb volume_;
  std::vector<geo::Aabb> guards_;  // the workcell's guarded volumes, drawn as they are
  SnapshotOptions options_;
  std::vector<char> buffer_;
  geo::ClipScratch scratch_;
  std::vector<std::unique_ptr<geo::FixedPolytope<256, 128>>> stack_;  // partial intersections
  std::vector<const fusion::CameraOccupancy*> order_;                 // fused cameras
  std::vector<geo::Vec3> object_vertices_;                            // all objects, in order
  std::vector<std::size_t> object_end_;                               // end index per object
  std::size_t objects_ = 0;
  std::size_t clips_ = 0;
  bool complete_ = true;
  std::uint64_t builds_ = 0;
  std::uint64_t incomplete_ = 0;
  std::uint64_t failures_ = 0;
};

// Which cycles are worth a snapshot: every Nth, each new minimum of the distance (by at least
// min_step_m below the previous one, so a slow approach does not write every cycle), each state
// change. O(1), no heap.
class SnapshotSelector {
 public:
  SnapshotSelector(std::uint64_t every_n, double min_step_m = 0.01)
      : every_(every_n == 0 ? 1 : every_n), step_(min_step_m) {}
  // The reason to take one ("first", "every", "minimum", "state") or nullptr.
  const char* select(const CycleReport& r);

 private:
  std::uint64_t every_;
  double step_;
  std::uint64_t seen_ = 0;
  bool have_state_ = false;
  SafetyState state_ = SafetyState::kProtectiveStop;
  double minimum_ = 0.0;
  bool have_minimum_ = false;
};

class SnapshotLog {
 public:
  // Creates or truncates path. nullptr and `error` naming the path on failure. Start-up.
  static std::unique_ptr<SnapshotLog> open(const std::string& path, const GatewayConfig& config,
                                           std::uint64_t every_n, std::uint64_t origin_ns,
                                           std::string& error);
  ~SnapshotLog();
  SnapshotLog(const SnapshotLog&) = delete;
  SnapshotLog& operator=(const SnapshotLog&) = delete;
  // Writes a line when the selector picks r. A failure is counted and the log goes on. No heap.
  void offer(const Gateway& gw, const CycleReport& r);
  void flush();
  std::uint64_t lines() const { return lines_; }
  std::uint64_t errors() const { return errors_; }
  const SnapshotBuilder& builder() const { return builder_; }

 private:
  SnapshotLog(std::FILE* f, const GatewayConfig& config, std::uint64_t every_n,
              std::uint64_t origin_ns)
      : file_(f), origin_ns_(origin_ns), builder_(config), selector_(every_n) {}
  std::FILE* file_;
  std::uint64_t origin_ns_;
  SnapshotBuilder builder_;
  SnapshotSelector selector_;
  std::uint64_t lines_ = 0;
  std::uint64_t errors_ = 0;
};

}  // namespace vigil::gateway
