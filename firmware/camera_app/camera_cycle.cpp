#include "firmware/camera_app/camera_cycle.hpp"

#include <algorithm>
#include <stdexcept>

#include "shared/timing/steady_ns.hpp"
#include "shared/wire/payload_status.hpp"
#include "shared/wire/payload_thresholds.hpp"

namespace vigil::firmware {

namespace {

using timing::steady_ns;

pipeline::PipelineSettings settings_from(const wire::Configuration& c,
                                         pipeline::PipelineSettings s) {
  s.level = c.level;
  s.depth_k_sigma = c.depth_noise_factor;
  s.depth_min_margin_m = c.depth_min_margin_m;
  s.colour_min_margin_dn = c.colour_threshold;
  s.min_object_pixels = static_cast<int>(std::min<std::uint32_t>(c.min_object_pixels, 1u << 20));
  s.safety_margin_m = c.safety_margin_m;
  return s;
}

}  // namespace

std::vector<std::string> cycle_stage_names() {
  std::vector<std::string> names{"capture wait"};
  for (const char* n : pipeline::kStageNames)
    names.emplace_back(n);
  names.emplace_back("encode");
  names.emplace_back("send");
  names.emplace_back("cycle (no wait)");
  return names;
}

CameraCycle::CameraCycle(hal::FrameSource& source, hal::DatagramLink& link, hal::Clock& clock,
                         pipeline::CameraPipeline& pipeline,
                         const pipeline::PipelineCapacity& capacity, const CycleConfig& config,
                         RobotStateFallback* fallback, std::size_t stats_window)
    : source_(source),
      link_(link),
      clock_(clock),
      pipeline_(pipeline),
      config_(config),
      fallback_(fallback),
      depth_(pipeline.camera().type == cam::SensorType::kPmd),
      encoder_(pipeline.camera().intrinsics.width, pipeline.camera().intrinsics.height),
      sender_(config.camera_id, config.gateway_id, config.session,
              pipeline::max_payload(pipeline.camera().type, pipeline.camera().intrinsics.width,
                                    pipeline.camera().intrinsics.height, capacity),
              std::min(config.max_datagram, link.max_datagram())),
      control_(config.camera_id, config.gateway_id,
               std::min(config.max_datagram, link.max_datagram()), config.robot_dof),
      stats_(cycle_stage_names(), stats_window) {
  const hal::SourceInfo& info = source.info();
  const auto& in = pipeline.camera().intrinsics;
  if (info.width != in.width || info.height != in.height ||
      (info.kind == hal::FrameKind::kDepth) != depth_) {
    throw std::invalid_argument("camera cycle: the frame source delivers " +
                                std::to_string(info.width) + "x" + std::to_string(info.height) +
                                (info.kind == hal::FrameKind::kDepth ? " depth" : " colour") +
                                " frames, the camera model expects " + std::to_string(in.width) +
                                "x" + std::to_string(in.height) + (depth_ ? " depth" : " colour"));
  }
  if (depth_ && sender_.payload_area().size() <
                    wire::thresholds_size(static_cast<std::uint16_t>(in.width),
                                          static_cast<std::uint16_t>(in.height))) {
    throw std::invalid_argument("camera cycle: no room for the foreground thresholds message");
  }
}

void CameraCycle::apply_configuration() {
  if (!control_.configuration_pending()) return;
  const wire::Configuration c = control_.take_configuration();
  if (pipeline_.configure(settings_from(c, pipeline_.settings()))) {
    config_id_ = c.config_id;
    config_rejected_ = false;
    ++counters_.configs_applied;
  } else {
    config_rejected_ = true;
    ++counters_.configs_rejected;
  }
}

const pipeline::RobotJoints* CameraCycle::robot_for(std::uint64_t capture_system_ns) {
  const std::uint64_t max_age = pipeline_.settings().max_robot_state_age_ns;
  if (control_.has_robot()) {
    const auto& r = control_.robot();
    const bool fresh = r.measured_ns <= capture_system_ns + max_age &&
                       capture_system_ns <= r.measured_ns + max_age;
    if (fresh || fallback_ == nullptr) return &r;
  }
  if (fallback_ != nullptr && fallback_->joints_at(capture_system_ns, fallback_joints_)) {
    ++counters_.fallback_robot_frames;
    return &fallback_joints_;
  }
  return control_.has_robot() ? &control_.robot() : nullptr;
}

bool CameraCycle::send_level(const hal::Frame& frame, const pipeline::FrameResult& r,
                             std::uint64_t capture_system_ns) {
  const std::span<std::byte> out = sender_.payload_area();
  wire::Result<pipeline::EncodedPayload> enc;
  const std::uint64_t t0 = steady_ns();
  if (depth_) {
    const pipeline::DepthFrame df{frame.width, frame.height, frame.range_m, frame.confidence,
                                  frame.amplitude};
    enc = encoder_.encode(r, df, out);
  } else {
    const pipeline::BayerFrame bf{frame.width, frame.height, frame.bayer};
    enc = encoder_.encode(r, bf, static_cast<wire::BayerPattern>(frame.pattern), out);
  }
  const std::uint64_t t1 = steady_ns();
  stats_.record(kEncodeStage, t1 - t0);
  if (!enc.ok()) {
    ++counters_.encode_errors;
    return false;
  }
  const bool sent =
      sender_.send(link_, enc.value.type, enc.value.size, capture_system_ns,
                   std::max(capture_system_ns, control_.to_system_time(clock_.now_ns())));
  stats_.record(kSendStage, steady_ns() - t1);
  return sent;
}

void CameraCycle::send_thresholds_if_due(const pipeline::FrameResult& r,
                                         std::uint64_t capture_system_ns) {
  const bool segmented_here = depth_ && r.level >= 1 && r.level <= 4;
  if (!segmented_here || r.info.thresholds == 0) {
    thresholds_sent_generation_ = 0;  // back to levels 1..4 later: send before the first frame
    return;
  }
  // Time going back: the last ones were sent on another time base (before the first time
  // reference, or the gateway's previous one), so the gateway refused them as delayed.
  const bool due = r.info.thresholds != thresholds_sent_generation_ ||
                   capture_system_ns < thresholds_sent_ns_ ||
                   capture_system_ns >= thresholds_sent_ns_ + config_.thresholds_period_ns;
  if (!due) return;
  const std::uint64_t now = std::max(capture_system_ns, control_.to_system_time(clock_.now_ns()));
  const auto& in = pipeline_.camera().intrinsics;
  const wire::ThresholdsInfo info{r.info.thresholds, static_cast<std::uint16_t>(in.width),
                                  static_cast<std::uint16_t>(in.height)};
  const auto enc =
      wire::encode_thresholds(info, pipeline_.foreground_thresholds(), sender_.payload_area());
  if (!enc.ok()) {
    ++counters_.encode_errors;
    return;
  }
  // The gateway refuses this generation's frames until it has the message: one the link refused
  // is tried again with the next frame, one lost on the network within the period.
  if (!sender_.send(link_, wire::PayloadType::kForegroundThresholds, enc.value, now, now)) return;
  thresholds_sent_generation_ = r.info.thresholds;
  thresholds_sent_ns_ = capture_system_ns;
  ++counters_.thresholds_sent;
}

void CameraCycle::send_status(const pipeline::FrameResult* r, std::uint64_t capture_system_ns,
                              std::uint64_t cycle_ns) {
  wire::CameraStatus s;
  s.level = static_cast<std::uint8_t>(pipeline_.settings().level);
  s.camera = depth_ ? wire::CameraKind::kDepth : wire::CameraKind::kColour;
  if (r != nullptr && (r->info.flags & wire::frame_flag::kDegraded) != 0) {
    s.flags |= wire::status_flag::kDegraded;
  }
  if (capture_error_) s.flags |= wire::status_flag::kCaptureError;
  if (r != nullptr && (r->info.flags & wire::frame_flag::kRobotStateStale) != 0) {
    s.flags |= wire::status_flag::kRobotStateStale;
  }
  if (config_rejected_) s.flags |= wire::status_flag::kConfigRejected;
  if (!control_.synchronised()) s.flags |= wire::status_flag::kNotSynchronised;
  s.config_id = config_id_;
  s.workcell_digest = config_.workcell_digest;
  s.calibration_digest = config_.workcell_digest != 0 ? config_.calibration_digest : 0;
  const hal::SourceStats src = source_.stats();
  s.frames_captured = static_cast<std::uint32_t>(src.captured);
  s.frames_dropped = static_cast<std::uint32_t>(src.dropped);
  s.overflow_count = static_cast<std::uint32_t>(pipeline_.counters().overflow_frames);
  s.robot_state_sequence = control_.has_robot() ? control_.robot().sequence : wire::kNoRobotState;
  s.wire_faults = static_cast<std::uint32_t>(control_.wire_faults());
  s.cycle_time_us =
      static_cast<std::uint32_t>(std::min<std::uint64_t>(cycle_ns / 1000, 0xFFFFFFFFu));
  const auto enc = wire::encode_camera_status(s, sender_.payload_area());
  if (!enc.ok()) {
    ++counters_.encode_errors;
    return;
  }
  sender_.send(link_, wire::PayloadType::kCameraStatus, enc.value, capture_system_ns,
               std::max(capture_system_ns, control_.to_system_time(clock_.now_ns())));
}

CycleOutcome CameraCycle::run_once() {
  const std::uint64_t wait0 = steady_ns();
  const hal::CaptureResult cap = source_.dequeue(config_.dequeue_timeout_ns);
  const std::uint64_t start = steady_ns();
  stats_.record(static_cast<std::size_t>(CycleStage::kCaptureWait), start - wait0);
  control_.poll(link_, clock_);
  apply_configuration();
  if (cap.status == hal::CaptureStatus::kTimeout) {
    ++counters_.timeouts;
    return CycleOutcome::kTimeout;
  }
  if (cap.status == hal::CaptureStatus::kEnd) return CycleOutcome::kEnd;
  if (cap.status != hal::CaptureStatus::kOk || cap.frame == nullptr) {
    ++counters_.capture_errors;
    capture_error_ = true;
    send_status(nullptr, control_.to_system_time(clock_.now_ns()), 0);
    return CycleOutcome::kError;
  }
  capture_error_ = false;
  hal::Frame& frame = *cap.frame;
  const std::uint64_t capture_sys = control_.to_system_time(frame.capture_ns);
  pipeline::FrameMeta meta;
  meta.frame_number = static_cast<std::uint32_t>(frame.sequence);
  meta.capture_ns = capture_sys;
  meta.corrupt = (frame.flags & hal::frame_flag::kCorrupt) != 0;
  meta.unsynchronised = !control_.synchronised();
  if (meta.corrupt) ++counters_.corrupt_frames;
  const pipeline::RobotJoints* robot = robot_for(capture_sys);

  const pipeline::FrameResult* r = nullptr;
  if (depth_) {
    const pipeline::DepthFrame df{frame.width, frame.height, frame.range_m, frame.confidence,
                                  frame.amplitude};
    r = &pipeline_.process(df, meta, robot);
  } else {
    const pipeline::BayerFrame bf{frame.width, frame.height, frame.bayer};
    r = &pipeline_.process(bf, meta, robot);
  }
  last_ = r;
  for (std::size_t s = 0; s < kPipelineStages; ++s) {
    if (r->stage_ns[s] != 0) stats_.record(1 + s, r->stage_ns[s]);
  }
  if (!r->ok) {
    ++counters_.rejected_frames;
  } else {
    if ((r->info.flags & wire::frame_flag::kCapacityOverflow) != 0) ++counters_.overflow_frames;
    ++counters_.level_frames[std::clamp(r->level, 0, 5)];
    send_thresholds_if_due(*r, capture_sys);
    send_level(frame, *r, capture_sys);
  }
  source_.enqueue(frame);
  const std::uint64_t cycle = steady_ns() - start;
  send_status(r, capture_sys, cycle);
  stats_.record(kCycleStage, cycle);
  ++counters_.frames;
  return CycleOutcome::kFrame;
}

}  // namespace vigil::firmware
