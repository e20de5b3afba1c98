#pragma once
// The camera's cycle: dequeue a frame, run the pipeline to the level in effect, send the
// level's message and the status heartbeat, take what the gateway sent (robot state,
// configuration, time reference), give the buffer back. Everything is sized at construction;
// run_once() performs no heap allocation, and its only blocking call is the frame dequeue.
#include <cstddef>
#include <cstdint>
#include <memory>

#include "firmware/camera_app/control_link.hpp"
#include "firmware/camera_app/frame_sender.hpp"
#include "firmware/camera_app/stage_stats.hpp"
#include "hal/api/clock.hpp"
#include "hal/api/datagram_link.hpp"
#include "hal/api/frame_source.hpp"
#include "shared/pipeline/camera_pipeline.hpp"
#include "shared/pipeline/level_payload.hpp"

namespace vigil::firmware {

// Robot state when no gateway provides one (standalone; in the simulator: the scenario's
// trajectory at the capture time).
class RobotStateFallback {
 public:
  virtual ~RobotStateFallback() = default;
  virtual bool joints_at(std::uint64_t capture_ns, pipeline::RobotJoints& out) = 0;
};

struct CycleConfig {
  std::uint16_t camera_id = 1;   // node id on the camera network
  std::uint16_t gateway_id = 0;  // the gateway's node id
  std::uint32_t session = 1;     // new at every start (non-zero)
  std::size_t max_datagram = 1472;
  std::uint64_t dequeue_timeout_ns = 1'000'000'000;
  int robot_dof = 0;  // joints in a robot state (the robot model's dof)
  // Depth cameras at levels 1..4 repeat their foreground thresholds at least this often
  // (PROTOCOL.md 5.9), besides sending them on every change and on entering levels 1..4.
  std::uint64_t thresholds_period_ns = 1'000'000'000;
  // The digest of the workcell this camera runs, sent in every status (PROTOCOL.md 5.5.1) for
  // the gateway to check against its own; 0 sends none.
  std::uint32_t workcell_digest = 0;
  // The digest of this camera's calibration (PROTOCOL.md 5.5.2), sent after the workcell's; 0
  // sends none (nor does a status without a workcell digest).
  std::uint32_t calibration_digest = 0;
};

enum class CycleOutcome : std::uint8_t { kFrame, kTimeout, kEnd, kError };

// Timing stages of the summary: capture wait, the pipeline's stages, encode, send, whole cycle.
enum class CycleStage : std::size_t { kCaptureWait = 0, kPipelineFirst = 1 };
inline constexpr std::size_t kPipelineStages = static_cast<std::size_t>(pipeline::Stage::kCount);
inline constexpr std::size_t kEncodeStage = 1 + kPipelineStages;
inline constexpr std::size_t kSendStage = kEncodeStage + 1;
inline constexpr std::size_t kCycleStage = kSendStage + 1;
inline constexpr std::size_t kStageCount = kCycleStage + 1;

struct CycleCounters {
  std::uint64_t frames = 0;
  std::uint64_t timeouts = 0;
  std::uint64_t capture_errors = 0;
  std::uint64_t corrupt_frames = 0;
  std::uint64_t rejected_frames = 0;  // pipeline refused the frame (wrong shape)
  std::uint64_t encode_errors = 0;
  std::uint64_t overflow_frames = 0;
  std::uint64_t configs_applied = 0;
  std::uint64_t configs_rejected = 0;
  std::uint64_t fallback_robot_frames = 0;  // robot state from the fallback (standalone)
  std::uint64_t thresholds_sent = 0;        // type-6 messages (depth, levels 1..4)
  std::uint64_t level_frames[6] = {};
};

class CameraCycle {
 public:
  // All references must outlive the cycle. fallback may be null. Throws std::invalid_argument
  // when the source's frames do not match the pipeline's camera.
  CameraCycle(hal::FrameSource& source, hal::DatagramLink& link, hal::Clock& clock,
              pipeline::CameraPipeline& pipeline, const pipeline::PipelineCapacity& capacity,
              const CycleConfig& config, RobotStateFallback* fallback, std::size_t stats_window);

  CycleOutcome run_once();

  const CycleCounters& counters() const { return counters_; }
  const StageStats& stage_stats() const { return stats_; }
  const ControlLink& control() const { return control_; }
  const FrameSender& sender() const { return sender_; }
  const pipeline::FrameResult* last_result() const { return last_; }
  std::uint32_t config_id() const { return config_id_; }

 private:
  void apply_configuration();
  const pipeline::RobotJoints* robot_for(std::uint64_t capture_system_ns);
  bool send_level(const hal::Frame& frame, const pipeline::FrameResult& r,
                  std::uint64_t capture_system_ns);
  void send_status(const pipeline::FrameResult* r, std::uint64_t capture_system_ns,
                   std::uint64_t cycle_ns);
  // Depth, levels 1..4: the thresholds the frame was segmented with, when new to the gateway or
  // due again (PROTOCOL.md 5.9).
  void send_thresholds_if_due(const pipeline::FrameResult& r, std::uint64_t capture_system_ns);

  hal::FrameSource& source_;
  hal::DatagramLink& link_;
  hal::Clock& clock_;
  pipeline::CameraPipeline& pipeline_;
  CycleConfig config_;
  RobotStateFallback* fallback_;
  bool depth_ = true;
  pipeline::LevelEncoder encoder_;
  FrameSender sender_;
  ControlLink control_;
  StageStats stats_;
  CycleCounters counters_;
  pipeline::RobotJoints fallback_joints_;
  const pipeline::FrameResult* last_ = nullptr;
  std::uint32_t config_id_ = 0;
  bool config_rejected_ = false;
  bool capture_error_ = false;
  std::uint8_t thresholds_sent_generation_ = 0;  // 0: none sent, or the level left 1..4
  std::uint64_t thresholds_sent_ns_ = 0;
};

// Stage names for StageStats, in CycleStage order.
std::vector<std::string> cycle_stage_names();

}  // namespace vigil::firmware
