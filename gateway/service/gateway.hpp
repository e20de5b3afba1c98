#pragma once
// The master of the paper, one cycle at a time: camera intake -> completion of each camera's
// level (gateway/completion) -> fusion and distance (gateway/fusion) -> ISO/TS 15066 speed
// limit (gateway/ssm) -> fail-safe gate -> speed-limit frame to the controller; robot state,
// configuration and time reference back to the cameras. Everything is allocated in the
// constructor; cycle() allocates nothing (the log lines of state changes are the caller's).
//
// Time: the distance refers to t_ref, the newest capture fused; the SSM's reaction time adds the
// measured latency t_send - t_ref (so S_h and S_r cover what happens meanwhile), and the report
// also gives the distance aged to t_send (human at v_h, robot at its fastest point's speed)
// for the proof that the reported distance never exceeds the truth when the limit is sent.
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "gateway/completion/camera_completer.hpp"
#include "gateway/fusion/fusion.hpp"
#include "gateway/service/camera_intake.hpp"
#include "gateway/service/fail_safe.hpp"
#include "gateway/service/gateway_config.hpp"
#include "gateway/service/joint_history.hpp"
#include "gateway/ssm/speed_limit.hpp"
#include "hal/api/clock.hpp"
#include "hal/can/can_transport.hpp"
#include "shared/controller/gateway_end.hpp"
#include "shared/robot/kinematic_model.hpp"

namespace vigil::gateway {

struct CameraCycleStatus {
  std::uint16_t node_id = 0;
  int level = 0;         // the level of the frame used (or asked for, before any)
  bool seen = false;     // a frame has been accepted since start
  bool fresh = false;    // a new frame was completed in this cycle
  bool silent = false;   // beyond camera_silence_periods frame periods
  bool invalid = false;  // invalid frames beyond max_invalid_frames
  bool occupancy_valid = false;
  std::uint64_t age_ns = 0;  // now - capture of the frame in use
  fusion::CameraUse use = fusion::CameraUse::kInvalid;
  bool has_closest = false;  // closest_kind: what the camera has at the closest point (fusion)
  fusion::PieceKind closest_kind = fusion::PieceKind::kUnknown;
  completion::CompletionError error = completion::CompletionError::kOk;
  std::uint64_t rejected = 0;  // black-channel rejections so far (+ address masquerades)
  std::uint64_t lost = 0;      // messages lost (sequence gaps)
  // The workcell digest of the camera's newest status of the session whose frames are used (0:
  // none yet, or a camera that sends none) and whether it is the gateway's (PROTOCOL.md 5.5.1):
  // until it is, the camera's workcell is not known to be this one and the gateway stays in
  // protective stop (fault::kCameraWorkcell).
  std::uint32_t workcell_digest = 0;
  bool workcell_same = false;
  // Likewise the digest of the camera's calibration (PROTOCOL.md 5.5.2) against the one of the
  // gateway's copy of its camera file (fault::kCameraCalibration until it is).
  std::uint32_t calibration_digest = 0;
  bool calibration_same = false;
};

// One word for logs, cycles.jsonl and the web view: waiting, silent, invalid, unverified (no
// workcell or calibration digest yet), other_workcell, other_calibration, unsynchronised (its frame
// was captured before its first time reference), unusable (no valid occupancy this cycle) or ok.
const char* camera_state(const CameraCycleStatus& c);

enum class CycleStep : std::uint8_t { kIntake, kCompletion, kFusion, kSsm, kSend, kCount };
inline constexpr const char* kCycleStepNames[] = {"intake", "completion", "fusion", "ssm", "send"};

struct CycleReport {
  std::uint64_t cycle = 0;
  std::uint64_t t_ns = 0;           // when the limit was sent
  std::uint64_t capture_ns = 0;     // t_ref: newest capture fused (0: none)
  double distance_m = 0.0;          // at t_ref; +inf: nothing occupied
  double distance_at_send_m = 0.0;  // aged to t_ns (human v_h, robot's fastest point)
  bool has_distance = false;        // false: no usable distance (stop)
  geo::Vec3 robot_point = geo::Vec3::Zero();
  geo::Vec3 object_point = geo::Vec3::Zero();
  fusion::Source source = fusion::Source::kNone;
  std::uint16_t source_camera = fusion::kNoCamera;
  double shadow_beyond_robot_m3 = 0.0;
  ssm::SpeedLimit ssm;       // what SSM allows
  double speed_limit = 0.0;  // sent: 0 unless monitoring
  double max_tool_speed_mps = 0.0;
  SafetyState state = SafetyState::kProtectiveStop;
  std::uint32_t faults = 0;
  std::uint32_t latched = 0;
  std::uint64_t latency_ns = 0;    // t_ns - capture_ns
  std::uint64_t joint_age_ns = 0;  // t_ns - the joint state of the distance's robot zone
  bool controller_ok = false;
  ctl::ControllerStatus controller{};
  std::array<std::uint64_t, static_cast<std::size_t>(CycleStep::kCount)> step_ns{};
  std::uint64_t cycle_ns = 0;
  std::span<const CameraCycleStatus> cameras;
  const fusion::FusionReport* fusion = nullptr;  // this cycle's (null before the first run)
};

class Gateway {
 public:
  // Throws std::runtime_error (port, URDF) or std::invalid_argument (capacities) naming what.
  Gateway(const GatewayConfig& config, hal::CanTransport& controller, hal::Clock& clock,
          std::uint32_t session);
  ~Gateway();
  Gateway(const Gateway&) = delete;
  Gateway& operator=(const Gateway&) = delete;

  // One cycle at clock.now_ns(). The report is valid until the next call. No heap.
  const CycleReport& cycle();
  // The last frame of a stopping service: override 0, reason shutdown. No heap.
  void send_stop();
  // From now on asks camera `camera` (configuration index) for processing level `level`: the
  // configuration is re-sent at once and until the camera reports it in effect (vigil-gateway
  // does this on SIGHUP for levels changed in its file). False for an index or level out of
  // range. No heap.
  bool set_camera_level(std::size_t camera, int level);

  const CameraIntake& intake() const { return *intake_; }
  // The calibration digest camera i must send (of the gateway's copy of its file, 5.5.2).
  std::uint32_t expected_calibration_digest(std::size_t i) const { return calibration_digests_[i]; }
  std::uint16_t local_port() const { return intake_->local_port(); }
  const ctl::GatewayReceiver& controller_receiver() const { return receiver_; }
  const GatewayConfig& config() const { return config_; }
  // Each camera's newest completed occupancy (index = configured camera), for views and tests.
  std::span<const fusion::CameraOccupancy> occupancies() const { return occupancies_; }
  const completion::CameraCompleter& completer(std::size_t camera) const {
    return *completers_[camera];
  }
  // The robot's safety zone (margin 0: the robot itself) the last fusion ran against; null when
  // it had none. Valid until the next cycle(), for views.
  const pipeline::SafetyZone* fused_zone() const { return fused_have_zone_ ? &zone_ : nullptr; }

 private:
  void receive_controller(std::uint64_t now);
  void talk_to_cameras(std::uint64_t now);
  void complete_cameras(std::uint64_t now);
  void send_limit(double override_fraction, double tool_speed, ctl::LimitReason reason);

  GatewayConfig config_;
  hal::CanTransport& can_;
  hal::Clock& clock_;
  robot::KinematicModel robot_;
  std::unique_ptr<CameraIntake> intake_;
  std::vector<std::unique_ptr<completion::CameraCompleter>> completers_;
  std::vector<CameraCycleStatus> status_;
  std::vector<fusion::CameraOccupancy> occupancies_;
  std::vector<std::uint32_t> thresholds_session_;  // per camera: session of the kept thresholds
  std::vector<fusion::CameraDistance> distances_;
  std::vector<std::uint32_t> config_acked_;         // config id each camera reported in effect
  std::vector<std::uint32_t> calibration_digests_;  // of each camera file's model (5.5.2)
  std::unique_ptr<fusion::Fusion> fusion_;
  ctl::GatewayReceiver receiver_;
  ctl::GatewayTransmitter transmitter_;
  JointHistory joints_;
  std::uint32_t joint_sequence_ = 0;
  std::uint32_t joints_sent_ = 0;
  bool controller_seen_ = false;
  ctl::ControllerStatus controller_status_{};
  FailSafe fail_safe_;
  robot::LinkPoses poses_;
  robot::RobotGeometry geometry_;
  pipeline::SafetyZone zone_;
  CycleReport report_;
  std::uint64_t cycle_count_ = 0;
  std::uint64_t last_tref_ns_ = 0;
  std::uint64_t last_config_ns_ = 0;
  std::uint64_t last_cycle_end_ns_ = 0;
  // Tool speeds allowed in the last cycles (S_r: the robot may still move at the highest).
  std::array<double, 128> allowed_{};
  std::size_t allowed_head_ = 0;
  // The last fusion: reused while no camera input changed (the robot's motion since its zone
  // was built is then accounted as distance, at the robot's fastest point).
  const fusion::FusionReport* last_fusion_ = nullptr;
  std::uint64_t fused_set_ = 0;         // cameras that entered it (bit per configured camera)
  std::uint64_t zone_measured_ns_ = 0;  // joint state its zone was built from
  bool fused_have_zone_ = false;
  std::size_t fused_n_occ_ = 0;
  std::uint32_t config_id_ = 1;
  std::uint32_t time_base_id_ = 1;  // this process's session: cameras start their time over
};

}  // namespace vigil::gateway
