// One gateway cycle (see gateway.hpp).
#include "gateway/service/gateway.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "gateway/ssm/arm_extension.hpp"
#include "shared/camera/calibration_digest.hpp"
#include "shared/robot/urdf_loader.hpp"
#include "shared/timing/steady_ns.hpp"

namespace vigil::gateway {
namespace {

using timing::steady_ns;

constexpr std::uint64_t kSecond = 1'000'000'000;

std::uint64_t seconds_to_ns(double s) {
  return static_cast<std::uint64_t>(std::llround(s * 1e9));
}

// The delay bound of the camera black channel (PROTOCOL.md 6): a message sealed longer ago, or
// stamped ahead of the gateway's clock by more, is rejected as delayed.
constexpr std::uint64_t kMaxSendAgeNs = kSecond;

ctl::LimitReason reason_for(std::uint32_t faults, SafetyState state) {
  if (faults & fault::kShutdown) return ctl::LimitReason::kShutdown;
  if (faults & (fault::kControllerLost | fault::kControllerFault)) {
    return ctl::LimitReason::kControllerLink;
  }
  if (faults & fault::kCameraSilent) return ctl::LimitReason::kCameraTimeout;
  if (faults & (fault::kCameraInvalid | fault::kCameraDegraded | fault::kCameraUnsynchronised)) {
    return ctl::LimitReason::kCameraInvalid;
  }
  if (faults & fault::kOverrun) return ctl::LimitReason::kOverrun;
  if (faults & (fault::kNoDistance | fault::kCameraWorkcell | fault::kCameraCalibration)) {
    return ctl::LimitReason::kConfiguration;
  }
  if (faults != 0 || state != SafetyState::kMonitoring) return ctl::LimitReason::kStartup;
  return ctl::LimitReason::kSeparation;
}

}  // namespace

Gateway::Gateway(const GatewayConfig& config, hal::CanTransport& controller, hal::Clock& clock,
                 std::uint32_t session)
    : config_(config),
      can_(controller),
      clock_(clock),
      receiver_(
          [&] {
            ctl::GatewayRxConfig rx;
            const std::uint64_t t = seconds_to_ns(config.controller.receive_timeout_s);
            rx.joint_state_timeout_ns = t;
            rx.status_timeout_ns = std::max(t, seconds_to_ns(0.175));
            rx.heartbeat_timeout_ns = std::max(t, seconds_to_ns(0.35));
            return rx;
          }(),
          clock.now_ns()),
      fail_safe_(seconds_to_ns(config.fail_safe.recovery_s)),
      time_base_id_(session) {
  robot_ = robot::load_urdf(config.workcell.robot_urdf);
  robot_.base_to_world = config.workcell.robot_base;
  std::uint64_t slowest_period = 0;
  for (const GatewayCamera& c : config.cameras) {
    slowest_period = std::max(slowest_period, seconds_to_ns(1.0 / c.file.model.fps));
  }
  intake_ = std::make_unique<CameraIntake>(
      config, session, kMaxSendAgeNs,
      static_cast<std::uint64_t>(config.fail_safe.camera_silence_periods *
                                 static_cast<double>(slowest_period)));
  for (const GatewayCamera& c : config.cameras) {
    completion::CompleterCapacity cap;
    cap.pipeline = c.capacity;
    completion::CompleterSettings s;
    s.pipeline.level = c.level;
    completers_.push_back(std::make_unique<completion::CameraCompleter>(
        c.file.node_id, c.file.model, robot_, config.workcell.monitored_volume, cap, s));
    calibration_digests_.push_back(cam::calibration_digest(c.file.model));
    CameraCycleStatus st;
    st.node_id = c.file.node_id;
    st.level = c.level;
    status_.push_back(st);
  }
  occupancies_.resize(config.cameras.size());
  thresholds_session_.assign(config.cameras.size(), 0);
  distances_.resize(config.cameras.size());
  config_acked_.assign(config.cameras.size(), 0);
  fusion::FusionConfig fc;
  fc.monitored_volume = config.workcell.monitored_volume;
  fc.human_speed_mps = config.ssm.human_speed_mps;
  fc.max_cameras = std::max<std::size_t>(1, config.cameras.size());
  static_assert(cam::kMaxGuardedVolumes <= fusion::kMaxGuardedVolumes);
  fc.guarded_volumes = config.workcell.guarded_volumes;
  fusion_ = std::make_unique<fusion::Fusion>(fc);
}

Gateway::~Gateway() = default;

void Gateway::receive_controller(std::uint64_t now) {
  ctl::CanFrame f;
  for (int i = 0; i < 256 && can_.receive(f, 0) == hal::CanStatus::kOk; ++i) {
    const ctl::GatewayRx rx = receiver_.receive(f, now);
    switch (rx.kind) {
      case ctl::GatewayRx::Kind::kJointState: {
        pipeline::RobotJoints j;
        j.sequence = ++joint_sequence_;
        j.measured_ns = now;  // the controller sends no time: its arrival bounds it
        j.dof = static_cast<int>(ctl::kJoints);
        for (std::size_t k = 0; k < ctl::kJoints; ++k)
          j.q[k] = rx.joint_state.q[k];
        joints_.push(j);
        controller_seen_ = true;
        break;
      }
      case ctl::GatewayRx::Kind::kControllerStatus:
        controller_status_ = rx.status;
        break;
      default:
        break;
    }
  }
}

const char* camera_state(const CameraCycleStatus& c) {
  if (!c.seen) return "waiting";
  if (c.silent) return "silent";
  if (c.invalid) return "invalid";
  if (c.workcell_digest == 0 || c.calibration_digest == 0) return "unverified";
  if (!c.workcell_same) return "other_workcell";
  if (!c.calibration_same) return "other_calibration";
  if (c.error == completion::CompletionError::kNotSynchronised) return "unsynchronised";
  if (!c.occupancy_valid) return "unusable";
  return "ok";
}

bool Gateway::set_camera_level(std::size_t camera, int level) {
  if (camera >= config_.cameras.size() || level < 0 || level > 5) return false;
  config_.cameras[camera].level = level;
  ++config_id_;         // a new configuration id: the camera's ack of the old one no longer counts
  last_config_ns_ = 0;  // send it in this cycle
  return true;
}

void Gateway::talk_to_cameras(std::uint64_t now) {
  const bool new_joints = !joints_.empty() && joints_.newest().sequence != joints_sent_;
  const bool resend_config = now - last_config_ns_ >= kSecond / 4 || last_config_ns_ == 0;
  for (std::size_t i = 0; i < completers_.size(); ++i) {
    const CameraLinkState& s = intake_->state(i);
    if (!s.has_peer && !s.has_time_peer) continue;
    if (new_joints) {
      const pipeline::RobotJoints& j = joints_.newest();
      wire::RobotStateInfo info{j.measured_ns, j.sequence, static_cast<std::uint32_t>(j.dof)};
      intake_->send_robot_state(
          i, info, std::span<const double>(j.q.data(), static_cast<std::size_t>(j.dof)), now);
    }
    // Every cycle: a camera keeps the tightest of the lower bounds its references give
    // (firmware/camera_app/control_link.hpp), and the freshest one it reads at a frame is at
    // most a cycle old. One 92-byte datagram per camera and cycle.
    intake_->send_time_reference(i, {now, time_base_id_, 1000}, now);
    const std::uint32_t id = (config_id_ << 8) | static_cast<std::uint32_t>(i + 1);
    const bool acked = s.has_status && s.status.config_id == id;
    if (!acked && resend_config) {
      const pipeline::PipelineSettings d;
      wire::Configuration c;
      c.config_id = id;
      c.level = static_cast<std::uint8_t>(config_.cameras[i].level);
      c.depth_noise_factor = d.depth_k_sigma;
      c.depth_min_margin_m = d.depth_min_margin_m;
      c.colour_threshold = d.colour_min_margin_dn;
      c.min_object_pixels = static_cast<std::uint32_t>(std::max(1, d.min_object_pixels));
      c.safety_margin_m = static_cast<float>(d.safety_margin_m);
      intake_->send_configuration(i, c, now);
    }
  }
  if (new_joints) joints_sent_ = joints_.newest().sequence;
  if (resend_config) last_config_ns_ = now;
}

void Gateway::complete_cameras(std::uint64_t now) {
  for (std::size_t i = 0; i < completers_.size(); ++i) {
    CameraCycleStatus& st = status_[i];
    const CameraLinkState& ls = intake_->state(i);
    st.fresh = false;
    completion::CameraCompleter& c = *completers_[i];
    // A depth camera's foreground thresholds (PROTOCOL.md 5.9), before the frame that names them.
    if (const CameraThresholds* t = intake_->take_thresholds(i)) {
      if (c.set_thresholds(t->payload)) thresholds_session_[i] = t->session;
    }
    if (const CameraFrame* f = intake_->take_frame(i)) {
      const std::uint64_t capture = f->header.capture_ns;
      const pipeline::RobotJoints* robot = joints_.nearest(capture);
      // Thresholds of an earlier session of the camera (it restarted) are not this session's.
      if (c.thresholds_generation() != 0 && f->header.session != thresholds_session_[i]) {
        c.forget_thresholds();
      }
      // Commissioning (gateway_config.hpp): the first raw frames of an empty cell.
      if (f->header.type == wire::PayloadType::kRawImage &&
          config_.cameras[i].learn_background_at_start && !c.background_learned()) {
        if (c.learn(f->payload) && c.learning_done()) c.finish_learning();
      }
      occupancies_[i] = c.complete(f->header.type, f->payload, capture, robot);
      st.level = static_cast<int>(f->header.type);
      st.error = c.last_error();
      st.occupancy_valid = occupancies_[i].valid;
      if (f->header.type == wire::PayloadType::kMinimumDistance) {
        distances_[i] = {st.node_id, capture, c.distance()};
      }
      st.fresh = true;
      st.seen = true;
    }
    const double period_s = 1.0 / config_.cameras[i].file.model.fps;
    const std::uint64_t period_ns = seconds_to_ns(period_s);
    const std::uint64_t bound = seconds_to_ns(config_.fail_safe.camera_silence_periods * period_s);
    const std::uint64_t capture = st.seen ? occupancies_[i].capture_ns : 0;
    st.age_ns = st.seen && now >= capture ? now - capture : 0;
    // Silent: no frame received within the bound, or the newest frame's capture is older.
    st.silent = !st.seen || now - ls.frame.received_ns > bound || st.age_ns > bound + period_ns;
    st.invalid =
        ls.invalid_streak > static_cast<std::uint32_t>(config_.fail_safe.max_invalid_frames);
    // The digest of the session whose frames are used: a restarted camera's old status says
    // nothing about the file it runs now.
    const bool status_of_frames =
        ls.has_status && ls.has_frame && ls.status_session == ls.frame.header.session;
    st.workcell_digest = status_of_frames ? ls.status.workcell_digest : 0;
    st.workcell_same = st.workcell_digest != 0 && st.workcell_digest == config_.workcell_digest;
    st.calibration_digest = status_of_frames ? ls.status.calibration_digest : 0;
    st.calibration_same =
        st.calibration_digest != 0 && st.calibration_digest == calibration_digests_[i];
    st.rejected = intake_->stats(i).rejected() + ls.address_masquerades;
    st.lost = intake_->stats(i).lost_messages;
  }
}

void Gateway::send_limit(double override_fraction, double tool_speed, ctl::LimitReason reason) {
  ctl::SpeedLimit l;
  l.override_fraction = std::clamp(override_fraction, 0.0, 1.0);
  l.max_tool_speed_mps = std::max(0.0, tool_speed);
  l.reason = reason;
  (void)can_.send(transmitter_.speed_limit(l));  // a dropped frame: the controller's watchdog
}

const CycleReport& Gateway::cycle() {
  const std::uint64_t now = clock_.now_ns();
  CycleReport& r = report_;
  r = CycleReport{};
  r.cycle = ++cycle_count_;
  // Processing times come from the steady clock, not clock_: under the HIL runner's lockstep
  // clock simulated time stands still during a cycle, and the report's step times would read 0.
  const std::uint64_t cycle_start = steady_ns();
  std::uint64_t t = cycle_start;
  auto step = [&](CycleStep s) {
    const std::uint64_t n = steady_ns();
    r.step_ns[static_cast<std::size_t>(s)] = n - t;
    t = n;
  };
  std::uint32_t faults = 0;
  // A missed cycle (the previous one ended more than one period ago): overrun.
  const std::uint64_t period = seconds_to_ns(config_.cycle_s);
  if (last_cycle_end_ns_ != 0 && now - last_cycle_end_ns_ > 2 * period) faults |= fault::kOverrun;

  intake_->poll(now);
  receive_controller(now);
  const ctl::GatewayTimeouts timeouts = receiver_.poll(now);
  talk_to_cameras(now);
  step(CycleStep::kIntake);

  complete_cameras(now);
  std::size_t n_occ = 0;
  std::size_t n_dist = 0;
  std::array<fusion::CameraOccupancy, 64> occ_in{};
  std::array<fusion::CameraDistance, 64> dist_in{};
  std::uint64_t set = 0;
  bool fresh = false;
  for (std::size_t i = 0; i < status_.size() && i < occ_in.size(); ++i) {
    const CameraCycleStatus& st = status_[i];
    if (!st.seen) {
      faults |= fault::kStartup;
      continue;
    }
    if (st.silent) faults |= fault::kCameraSilent;
    if (st.invalid) faults |= fault::kCameraInvalid;
    if (!st.workcell_same) faults |= fault::kCameraWorkcell;
    if (!st.calibration_same) faults |= fault::kCameraCalibration;
    if (st.error == completion::CompletionError::kNotSynchronised) {
      faults |= fault::kCameraUnsynchronised;
    }
    if (st.silent) continue;  // left out: the intersection without it is a superset
    occ_in[n_occ++] = occupancies_[i];
    if (st.level == 5) dist_in[n_dist++] = distances_[i];
    set |= std::uint64_t{1} << i;
    fresh = fresh || st.fresh;
  }
  step(CycleStep::kCompletion);

  if (!controller_seen_) faults |= fault::kStartup;
  if (controller_seen_ && timeouts.joint_state) faults |= fault::kControllerLost;
  if (controller_status_.mode == ctl::ControllerMode::kFault) faults |= fault::kControllerFault;
  // Fusion runs when a camera brought a new frame or the set of cameras changed; otherwise the
  // last result stands, aged below by the robot's motion since its zone's joint state.
  if (fresh || last_fusion_ == nullptr || set != fused_set_) {
    bool have_zone = false;
    if (!joints_.empty()) {
      const pipeline::RobotJoints& j = joints_.newest();
      have_zone = robot::forward_kinematics(
                      robot_, std::span<const double>(j.q.data(), static_cast<std::size_t>(j.dof)),
                      poses_) &&
                  robot::world_geometry(robot_, poses_, geometry_) &&
                  pipeline::build_safety_zone(geometry_, 0.0, zone_);
      zone_measured_ns_ = j.measured_ns;
    }
    fusion::FusionInput in;
    in.occupancies = std::span<const fusion::CameraOccupancy>(occ_in.data(), n_occ);
    in.distances = std::span<const fusion::CameraDistance>(dist_in.data(), n_dist);
    in.zone = have_zone ? &zone_ : nullptr;
    in.robot_speed_mps = config_.ssm.max_tool_speed_mps;
    last_fusion_ = &fusion_->run(in);
    fused_set_ = set;
    fused_have_zone_ = have_zone;
    fused_n_occ_ = n_occ;
  }
  const bool have_zone = fused_have_zone_;
  const fusion::FusionReport& fr = *last_fusion_;
  r.joint_age_ns = have_zone && now >= zone_measured_ns_ ? now - zone_measured_ns_ : 0;
  r.fusion = &fr;
  // A camera the fusion was not given this cycle (silent, nothing usable) was not used.
  for (CameraCycleStatus& st : status_) {
    st.use = fusion::CameraUse::kAbsent;
    st.has_closest = false;
  }
  for (const fusion::CameraReport& c : fr.cameras) {
    for (CameraCycleStatus& st : status_) {
      if (st.node_id != c.camera_id) continue;
      st.use = c.use;
      st.has_closest = c.has_closest;
      st.closest_kind = c.closest_kind;
    }
  }
  step(CycleStep::kFusion);

  r.has_distance = have_zone && !fr.no_candidate && fused_n_occ_ > 0 && n_occ > 0;
  r.distance_m = r.has_distance ? fr.distance : 0.0;
  r.capture_ns = fr.t_ref_ns;
  r.robot_point = fr.robot_point;
  r.object_point = fr.object_point;
  r.source = fr.source;
  r.source_camera = fr.camera_id;
  r.shadow_beyond_robot_m3 = fr.shadow_beyond_robot_m3;
  if (!r.has_distance && faults == 0) faults |= fault::kNoDistance;
  r.latency_ns = r.capture_ns != 0 && now >= r.capture_ns ? now - r.capture_ns : 0;
  const double latency_s = static_cast<double>(r.latency_ns) * 1e-9;
  const double joint_age_s = static_cast<double>(r.joint_age_ns) * 1e-9;
  // Aged to the send time: the person may have come v_h closer since capture, the robot's
  // fastest point max_tool_speed closer since its newest joint state.
  r.distance_at_send_m = std::max(0.0, r.distance_m - config_.ssm.human_speed_mps * latency_s -
                                           config_.ssm.max_tool_speed_mps * joint_age_s);
  const double extension = have_zone ? ssm::arm_extension(robot_, geometry_, config_.ssm.reach_m)
                                     : std::numeric_limits<double>::quiet_NaN();
  ssm::SsmInput si{r.distance_m, latency_s + joint_age_s, extension};
  si.current_speed_mps = *std::max_element(allowed_.begin(), allowed_.end());
  r.ssm = ssm::compute_speed_limit(config_.ssm, si);
  step(CycleStep::kSsm);

  r.state = fail_safe_.update(faults, now);
  r.faults = faults;
  r.latched = fail_safe_.latched();
  const bool go = r.state == SafetyState::kMonitoring && r.has_distance;
  r.speed_limit = go ? r.ssm.override_fraction : 0.0;
  r.max_tool_speed_mps = go ? r.ssm.max_tool_speed_mps : 0.0;
  allowed_[allowed_head_] = r.max_tool_speed_mps;
  allowed_head_ = (allowed_head_ + 1) % allowed_.size();
  send_limit(r.speed_limit, r.max_tool_speed_mps, reason_for(faults, r.state));
  r.t_ns = clock_.now_ns();
  step(CycleStep::kSend);
  r.controller_ok = controller_seen_ && !timeouts.joint_state;
  r.controller = controller_status_;
  r.cameras = status_;
  r.cycle_ns = t - cycle_start;
  last_cycle_end_ns_ = r.t_ns;
  return r;
}

void Gateway::send_stop() {
  send_limit(0.0, 0.0, ctl::LimitReason::kShutdown);
}

}  // namespace vigil::gateway
