// The gateway's camera network end (see camera_intake.hpp).
#include "gateway/service/camera_intake.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "shared/pipeline/level_payload.hpp"
#include "shared/wire/bytes.hpp"
#include "shared/wire/fragment.hpp"
#include "shared/wire/payload_thresholds.hpp"

namespace vigil::gateway {

struct CameraIntake::Camera {
  std::vector<std::byte> message;
  std::vector<std::uint64_t> bits;
  std::unique_ptr<wire::Endpoint> endpoint;
  std::vector<std::byte> frame;       // copy of the newest frame payload
  std::vector<std::byte> thresholds;  // depth: copy of the newest thresholds payload
};

namespace {

constexpr std::uint64_t kFrameTypes = wire::type_bit(wire::PayloadType::kRawImage) |
                                      wire::type_bit(wire::PayloadType::kSegmentationImage) |
                                      wire::type_bit(wire::PayloadType::kObjectPixels) |
                                      wire::type_bit(wire::PayloadType::kObjectPoints) |
                                      wire::type_bit(wire::PayloadType::kHullVertices) |
                                      wire::type_bit(wire::PayloadType::kMinimumDistance);

bool is_frame(wire::PayloadType t) {
  return (kFrameTypes & wire::type_bit(t)) != 0;
}

// The largest gateway -> camera payload: a robot state of the most joints.
constexpr std::size_t kMaxControlPayload = 16 + 8 * 255;

}  // namespace

CameraIntake::CameraIntake(const GatewayConfig& config, std::uint32_t session,
                           std::uint64_t max_send_age_ns, std::uint64_t repin_after_ns)
    : sender_(config.node_id, session), node_id_(config.node_id), repin_after_ns_(repin_after_ns) {
  std::size_t max_datagram = wire::kDefaultMaxDatagram;
  for (const GatewayCamera& c : config.cameras)
    max_datagram = std::max(max_datagram, c.max_datagram);
  std::string error;
  port_ = hal::UdpPort::open(config.listen, max_datagram, error);
  if (!port_) throw std::runtime_error(config.path + ": listen: " + error);
  // Room for every camera's frames in flight (colour level 0 is ~300 kB per frame).
  if (!port_->set_receive_buffer(16u << 20, error)) throw std::runtime_error(error);
  datagram_.resize(max_datagram + 1);  // +1: a longer datagram shows as truncated
  out_message_.resize(wire::kMessageHeaderSize + kMaxControlPayload);
  out_datagram_.resize(max_datagram);
  for (const GatewayCamera& gc : config.cameras) {
    const cam::CameraModel& m = gc.file.model;
    const std::size_t payload =
        pipeline::max_payload(m.type, m.intrinsics.width, m.intrinsics.height, gc.capacity);
    auto c = std::make_unique<Camera>();
    c->message.resize(wire::kMessageHeaderSize + payload);
    const std::size_t stride = wire::fragment_stride(gc.max_datagram);
    c->bits.resize((c->message.size() / stride + 1 + 63) / 64);
    c->frame.resize(payload);
    const bool depth = m.type == cam::SensorType::kPmd;
    if (depth) {
      c->thresholds.resize(wire::thresholds_size(static_cast<std::uint16_t>(m.intrinsics.width),
                                                 static_cast<std::uint16_t>(m.intrinsics.height)));
    }
    wire::EndpointConfig ec;
    ec.own_id = config.node_id;
    ec.expected_source = gc.file.node_id;
    ec.allowed_types = kFrameTypes | wire::type_bit(wire::PayloadType::kCameraStatus) |
                       (depth ? wire::type_bit(wire::PayloadType::kForegroundThresholds) : 0);
    ec.max_datagram = gc.max_datagram;
    ec.max_send_age_ns = max_send_age_ns;
    ec.max_clock_ahead_ns = max_send_age_ns;
    ec.reassembly_timeout_ns = max_send_age_ns;
    ec.limits.max_width = static_cast<std::uint16_t>(m.intrinsics.width);
    ec.limits.max_height = static_cast<std::uint16_t>(m.intrinsics.height);
    // Counts are bounded by the message buffer anyway; these bounds make a garbage count cost
    // O(1) (every element is at least 4 bytes).
    ec.limits.max_objects = 0xFFFF;
    ec.limits.max_points_per_object = static_cast<std::uint32_t>(payload / 4);
    ec.limits.max_total_points = static_cast<std::uint32_t>(payload / 4);
    ec.limits.max_joints = 255;
    c->endpoint = std::make_unique<wire::Endpoint>(ec, c->message, c->bits);
    cams_.push_back(std::move(c));
    CameraLinkState s;
    s.node_id = gc.file.node_id;
    states_.push_back(s);
  }
}

CameraIntake::~CameraIntake() = default;

std::size_t CameraIntake::route(std::span<const std::byte> datagram) const {
  if (datagram.size() < wire::kFragmentHeaderSize) return wire::Receiver::kUnknownEndpoint;
  // The source id of the fragment header (PROTOCOL.md 4): the endpoint checks everything else.
  const std::uint16_t source = wire::ByteReader(datagram.subspan(6, 2)).u16();
  for (std::size_t i = 0; i < states_.size(); ++i) {
    if (states_[i].node_id == source) return i;
  }
  return wire::Receiver::kUnknownEndpoint;
}

std::size_t CameraIntake::poll(std::uint64_t now_ns, std::size_t max_datagrams) {
  std::size_t n = 0;
  for (; n < max_datagrams; ++n) {
    hal::UdpEndpoint from;
    const hal::LinkResult r = port_->receive_from(datagram_, from);
    if (r.status == hal::LinkStatus::kWouldBlock) break;
    if (r.status != hal::LinkStatus::kOk) continue;  // counted by the port
    const std::span<const std::byte> d(datagram_.data(), r.size);
    const std::size_t i = route(d);
    if (i == wire::Receiver::kUnknownEndpoint) {
      ++unknown_;
      continue;
    }
    CameraLinkState& s = states_[i];
    Camera& c = *cams_[i];
    const bool silent =
        !c.endpoint->has_accepted() || now_ns - c.endpoint->last_accepted_ns() > repin_after_ns_;
    if (s.has_peer && !(from == s.peer) && !silent) {
      ++s.address_masquerades;  // the id of a live camera from another address
      ++s.invalid_streak;
      continue;
    }
    const wire::Reception rx = c.endpoint->receive(d, now_ns);
    if (rx.fault != wire::Fault::kNone) {
      ++s.invalid_streak;
      if (rx.timing_only) {
        s.has_time_peer = true;
        s.time_peer = from;
        s.time_peer_ns = now_ns;
      }
      continue;
    }
    if (!rx.message) continue;  // a fragment stored
    s.has_peer = true;
    s.peer = from;
    s.has_time_peer = false;  // pinned (here) now
    s.lost_messages += rx.lost_before;
    if (rx.session_restart) s.has_status = false;  // the old session's word is not the new one's
    if (rx.header.type == wire::PayloadType::kCameraStatus) {
      s.has_status = wire::decode_camera_status(rx.payload, s.status) == wire::Error::kOk;
      if (s.has_status) {
        s.status_session = rx.header.session;
        s.status_ns = now_ns;
      } else {
        ++s.invalid_streak;  // a layout this gateway does not know: that camera is not verified
      }
      continue;
    }
    if (rx.header.type == wire::PayloadType::kForegroundThresholds) {
      // The receiver's limits bound it by the camera's image size (a smaller one reaches the
      // completer, which refuses it by name).
      if (rx.payload.size() > c.thresholds.size()) continue;
      std::memcpy(c.thresholds.data(), rx.payload.data(), rx.payload.size());
      s.thresholds.session = rx.header.session;
      s.thresholds.payload = std::span<const std::byte>(c.thresholds.data(), rx.payload.size());
      ++s.thresholds.number;
      s.has_thresholds = true;
      continue;
    }
    if (!is_frame(rx.header.type) || rx.payload.size() > c.frame.size()) continue;
    std::memcpy(c.frame.data(), rx.payload.data(), rx.payload.size());
    s.frame.header = rx.header;
    s.frame.payload = std::span<const std::byte>(c.frame.data(), rx.payload.size());
    s.frame.received_ns = now_ns;
    ++s.frame.number;
    s.has_frame = true;
    s.invalid_streak = 0;
  }
  for (auto& c : cams_)
    c->endpoint->poll(now_ns);
  return n;
}

const CameraFrame* CameraIntake::take_frame(std::size_t camera) {
  CameraLinkState& s = states_[camera];
  if (!s.has_frame || s.consumed == s.frame.number) return nullptr;
  s.consumed = s.frame.number;
  return &s.frame;
}

const CameraThresholds* CameraIntake::take_thresholds(std::size_t camera) {
  CameraLinkState& s = states_[camera];
  if (!s.has_thresholds || s.thresholds_consumed == s.thresholds.number) return nullptr;
  s.thresholds_consumed = s.thresholds.number;
  return &s.thresholds;
}

const wire::LinkStats& CameraIntake::stats(std::size_t camera) const {
  return cams_[camera]->endpoint->stats();
}

bool CameraIntake::send(std::size_t camera, wire::PayloadType type, std::size_t payload_size,
                        std::uint64_t now_ns) {
  const CameraLinkState& s = states_[camera];
  // A time reference also goes to where an unsynchronised camera speaks from (time_peer); all
  // else only to the pinned address.
  // It expires as a silent camera's pin does: nothing more of that kind from there.
  const bool to_time_peer = type == wire::PayloadType::kTimeReference && s.has_time_peer &&
                            now_ns - s.time_peer_ns <= repin_after_ns_ &&
                            !(s.has_peer && s.time_peer == s.peer);
  if (!s.has_peer && !to_time_peer) return false;
  const auto sealed = sender_.seal(type, s.node_id, now_ns, now_ns, out_message_, payload_size);
  if (!sealed.ok()) return false;
  const std::span<const std::byte> whole(out_message_.data(), sealed.value);
  const std::size_t count = wire::fragment_count(whole.size(), out_datagram_.size());
  bool all = count > 0;
  for (std::size_t f = 0; f < count; ++f) {
    const auto w = wire::write_fragment(whole, f, out_datagram_.size(), out_datagram_);
    if (!w.ok()) return false;
    const std::span<const std::byte> d(out_datagram_.data(), w.value);
    if (s.has_peer) all = port_->send_to(d, s.peer).status == hal::LinkStatus::kOk && all;
    if (to_time_peer) all = port_->send_to(d, s.time_peer).status == hal::LinkStatus::kOk && all;
  }
  return all;
}

bool CameraIntake::send_robot_state(std::size_t camera, const wire::RobotStateInfo& info,
                                    std::span<const double> joints, std::uint64_t now_ns) {
  const auto n = wire::encode_robot_state(info, joints, wire::payload_area(out_message_));
  return n.ok() && send(camera, wire::PayloadType::kRobotState, n.value, now_ns);
}

bool CameraIntake::send_configuration(std::size_t camera, const wire::Configuration& c,
                                      std::uint64_t now_ns) {
  const auto n = wire::encode_configuration(c, wire::payload_area(out_message_));
  return n.ok() && send(camera, wire::PayloadType::kConfiguration, n.value, now_ns);
}

bool CameraIntake::send_time_reference(std::size_t camera, const wire::TimeReference& t,
                                       std::uint64_t now_ns) {
  const auto n = wire::encode_time_reference(t, wire::payload_area(out_message_));
  return n.ok() && send(camera, wire::PayloadType::kTimeReference, n.value, now_ns);
}

}  // namespace vigil::gateway
