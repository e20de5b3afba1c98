// Controller end of the controller link (see controller_end.hpp).
#include "shared/controller/controller_end.hpp"

#include "shared/controller/rx_config.hpp"

namespace vigil::ctl {
namespace {

E2EConfig make(const ControllerRxConfig& c, MessageId m, std::uint64_t timeout_ns) {
  return rx_config(m, c.link_id, c.max_delta, timeout_ns, c.foreign_data_ids);
}

}  // namespace

ControllerTransmitter::ControllerTransmitter(std::uint8_t link_id)
    : joint_a_(data_id(MessageId::kJointStateA, link_id)),
      joint_b_(data_id(MessageId::kJointStateB, link_id)),
      status_(data_id(MessageId::kControllerStatus, link_id)),
      config_(data_id(MessageId::kConfigResponse, link_id)),
      heartbeat_(data_id(MessageId::kHeartbeat, link_id)) {}

std::array<CanFrame, 2> ControllerTransmitter::joint_state(const JointState& v) {
  std::array<CanFrame, 2> f{encode_joint_state_a(v), encode_joint_state_b(v)};
  joint_a_.protect(f[0]);
  joint_b_.protect(f[1]);
  return f;
}

CanFrame ControllerTransmitter::status(const ControllerStatus& v) {
  CanFrame f = encode_controller_status(v);
  status_.protect(f);
  return f;
}

CanFrame ControllerTransmitter::config_response(const ConfigResponse& v) {
  CanFrame f = encode_config_response(v);
  config_.protect(f);
  return f;
}

CanFrame ControllerTransmitter::heartbeat(const Heartbeat& v) {
  CanFrame f = encode_heartbeat(v);
  heartbeat_.protect(f);
  return f;
}

ControllerReceiver::ControllerReceiver(const ControllerRxConfig& c, std::uint64_t start_ns)
    : speed_limit_(make(c, MessageId::kSpeedLimit, c.speed_limit_timeout_ns), start_ns),
      config_(make(c, MessageId::kConfigRequest, 0), start_ns) {}

const E2EStats& ControllerReceiver::stats(MessageId m) const {
  static const E2EStats kNotReceivedHere{};
  if (m == MessageId::kSpeedLimit) return speed_limit_.stats();
  if (m == MessageId::kConfigRequest) return config_.stats();
  return kNotReceivedHere;
}

std::uint64_t ControllerReceiver::rejected() const {
  return speed_limit_.stats().rejected() + config_.stats().rejected() + insertions_;
}

ControllerRx ControllerReceiver::receive(const CanFrame& f, std::uint64_t now_ns) {
  ControllerRx r;
  if (!f.extended && f.id == can_id(MessageId::kSpeedLimit)) {
    r.check = speed_limit_.check(f, now_ns, decode_speed_limit(f, r.speed_limit));
    if (r.check.ok()) r.kind = ControllerRx::Kind::kSpeedLimit;
  } else if (!f.extended && f.id == can_id(MessageId::kConfigRequest)) {
    r.check = config_.check(f, now_ns, decode_config_request(f, r.config_request));
    if (r.check.ok()) r.kind = ControllerRx::Kind::kConfigRequest;
  } else {  // unknown ids, extended ids, the controller's own messages coming back
    ++insertions_;
    r.fault = E2EFault::kInsertion;
    return r;
  }
  r.fault = r.check.fault;
  return r;
}

bool ControllerReceiver::poll(std::uint64_t now_ns) {
  return speed_limit_.poll(now_ns);
}

}  // namespace vigil::ctl
