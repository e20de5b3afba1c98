// Gateway end of the controller link (see gateway_end.hpp).
#include "shared/controller/gateway_end.hpp"

#include "shared/controller/rx_config.hpp"

namespace vigil::ctl {
namespace {

E2EConfig make(const GatewayRxConfig& c, MessageId m, std::uint64_t timeout_ns) {
  return rx_config(m, c.link_id, c.max_delta, timeout_ns, c.foreign_data_ids);
}

}  // namespace

GatewayTransmitter::GatewayTransmitter(std::uint8_t link_id)
    : speed_limit_(data_id(MessageId::kSpeedLimit, link_id)),
      config_request_(data_id(MessageId::kConfigRequest, link_id)) {}

CanFrame GatewayTransmitter::speed_limit(const SpeedLimit& v) {
  CanFrame f = encode_speed_limit(v);
  speed_limit_.protect(f);
  return f;
}

CanFrame GatewayTransmitter::config_request(const ConfigRequest& v) {
  CanFrame f = encode_config_request(v);
  config_request_.protect(f);
  return f;
}

GatewayReceiver::GatewayReceiver(const GatewayRxConfig& c, std::uint64_t start_ns)
    : joint_a_(make(c, MessageId::kJointStateA, c.joint_state_timeout_ns), start_ns),
      joint_b_(make(c, MessageId::kJointStateB, c.joint_state_timeout_ns), start_ns),
      status_(make(c, MessageId::kControllerStatus, c.status_timeout_ns), start_ns),
      config_(make(c, MessageId::kConfigResponse, 0), start_ns),
      heartbeat_(make(c, MessageId::kHeartbeat, c.heartbeat_timeout_ns), start_ns),
      pair_window_ns_(c.joint_state_timeout_ns) {}

E2EChecker& GatewayReceiver::checker(MessageId m) {
  switch (m) {
    case MessageId::kJointStateA:
      return joint_a_;
    case MessageId::kJointStateB:
      return joint_b_;
    case MessageId::kControllerStatus:
      return status_;
    case MessageId::kConfigResponse:
      return config_;
    default:
      return heartbeat_;
  }
}

const E2EStats& GatewayReceiver::stats(MessageId m) const {
  static const E2EStats kNotReceivedHere{};
  if (info(m).from_gateway) return kNotReceivedHere;
  return const_cast<GatewayReceiver*>(this)->checker(m).stats();
}

std::uint64_t GatewayReceiver::rejected() const {
  return joint_a_.stats().rejected() + joint_b_.stats().rejected() + status_.stats().rejected() +
         config_.stats().rejected() + heartbeat_.stats().rejected() + insertions_;
}

GatewayRx GatewayReceiver::receive(const CanFrame& f, std::uint64_t now_ns) {
  GatewayRx r;
  if (f.extended) {
    ++insertions_;
    r.fault = E2EFault::kInsertion;
    return r;
  }
  switch (f.id) {
    case can_id(MessageId::kJointStateA): {
      JointState q = pending_;
      r.check = joint_a_.check(f, now_ns, decode_joint_state_a(f, q));
      if (r.check.ok()) {
        if (a_pending_) ++unpaired_;  // the previous A never met its B
        a_pending_ = true;
        a_counter_ = r.check.counter;
        a_ns_ = now_ns;
        pending_ = q;
      }
      break;
    }
    case can_id(MessageId::kJointStateB): {
      JointState q = pending_;
      r.check = joint_b_.check(f, now_ns, decode_joint_state_b(f, q));
      if (r.check.ok()) {
        // Same counter, and close in time: a 4-bit counter repeats after 16 samples, so an old
        // A whose B was lost must not pair with a later B.
        const bool recent = pair_window_ns_ == 0 || now_ns - a_ns_ <= pair_window_ns_;
        if (a_pending_ && a_counter_ == r.check.counter && recent) {
          r.kind = GatewayRx::Kind::kJointState;
          r.joint_state = q;
        } else {
          ++unpaired_;
        }
        a_pending_ = false;
      }
      break;
    }
    case can_id(MessageId::kControllerStatus):
      r.check = status_.check(f, now_ns, decode_controller_status(f, r.status));
      if (r.check.ok()) r.kind = GatewayRx::Kind::kControllerStatus;
      break;
    case can_id(MessageId::kConfigResponse):
      r.check = config_.check(f, now_ns, decode_config_response(f, r.config_response));
      if (r.check.ok()) r.kind = GatewayRx::Kind::kConfigResponse;
      break;
    case can_id(MessageId::kHeartbeat):
      r.check = heartbeat_.check(f, now_ns, decode_heartbeat(f, r.heartbeat));
      if (r.check.ok()) r.kind = GatewayRx::Kind::kHeartbeat;
      break;
    default:  // unknown ids, and the gateway's own messages coming back: not from the controller
      ++insertions_;
      r.fault = E2EFault::kInsertion;
      return r;
  }
  r.fault = r.check.fault;
  return r;
}

GatewayTimeouts GatewayReceiver::poll(std::uint64_t now_ns) {
  GatewayTimeouts t;
  const bool a = joint_a_.poll(now_ns);
  const bool b = joint_b_.poll(now_ns);
  t.joint_state = a || b;
  t.status = status_.poll(now_ns);
  t.heartbeat = heartbeat_.poll(now_ns);
  return t;
}

}  // namespace vigil::ctl
