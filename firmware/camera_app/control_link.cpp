#include "firmware/camera_app/control_link.hpp"

#include <algorithm>
#include <array>
#include <span>

namespace vigil::firmware {

namespace {

wire::EndpointConfig endpoint_config(std::uint16_t own_id, std::uint16_t gateway_id,
                                     std::size_t max_datagram, int dof) {
  wire::EndpointConfig c;
  c.own_id = own_id;
  c.expected_source = gateway_id;
  c.allowed_types = wire::type_bit(wire::PayloadType::kRobotState) |
                    wire::type_bit(wire::PayloadType::kConfiguration) |
                    wire::type_bit(wire::PayloadType::kTimeReference);
  c.max_datagram = max_datagram;
  // Delay bounds stay off here: they need the time base that the time reference brings. The
  // age that matters, the robot state's, is checked by the pipeline against capture time.
  c.reassembly_timeout_ns = 100'000'000;
  c.limits.max_joints = static_cast<std::uint32_t>(dof);
  return c;
}

}  // namespace

ControlLink::ControlLink(std::uint16_t own_id, std::uint16_t gateway_id, std::size_t max_datagram,
                         int dof)
    : endpoint_(std::make_unique<wire::FixedEndpoint<kMaxMessage, kMaxFragments>>(
          endpoint_config(own_id, gateway_id, max_datagram, dof))),
      datagram_(std::make_unique<std::byte[]>(max_datagram)),
      max_datagram_(max_datagram),
      dof_(dof) {}

ControlLink::~ControlLink() = default;

const wire::LinkStats& ControlLink::wire_stats() const {
  return endpoint_->stats();
}

void ControlLink::poll(hal::DatagramLink& link, const hal::Clock& clock) {
  const std::span<std::byte> buffer(datagram_.get(), max_datagram_);
  // Bounded: at most this many datagrams per cycle, so a flood cannot stall the pipeline.
  for (int i = 0; i < 256; ++i) {
    const hal::LinkResult r = link.receive(buffer);
    if (r.status == hal::LinkStatus::kWouldBlock || r.status == hal::LinkStatus::kRefused) break;
    if (r.status != hal::LinkStatus::kOk) continue;     // counted by the link
    const std::uint64_t local_now_ns = clock.now_ns();  // after it arrived (see the header)
    handle(endpoint_->receive(buffer.first(r.size), to_system_time(local_now_ns)), local_now_ns);
  }
  endpoint_->poll(to_system_time(clock.now_ns()));
}

void ControlLink::handle(const wire::Reception& r, std::uint64_t local_now_ns) {
  if (r.message) {  // the current session speaks: no restart
    restart_count_ = 0;
    accepted_local_ns_ = local_now_ns;
  }
  if (r.timing_only && r.fault == wire::Fault::kWrongOrder &&
      r.header.type == wire::PayloadType::kTimeReference) {
    // Only while the current session is silent: late or repeated messages of an old session
    // while the gateway lives must not retire the live one.
    // On the local clock: the receiver's time base changes with the first reference.
    const bool silent =
        local_now_ns - std::min(local_now_ns, accepted_local_ns_) > kGatewaySilenceNs;
    const bool same = restart_count_ > 0 && r.header.session == restart_session_ &&
                      r.header.sequence > restart_sequence_;
    restart_count_ = silent ? (same ? restart_count_ + 1 : 1) : 0;
    restart_session_ = r.header.session;
    restart_sequence_ = r.header.sequence;
    if (restart_count_ >= kRestartEvidence) {
      endpoint_->forget_sender(restart_session_);  // its next message is its first
      synchronised_ = false;                       // the offset was one of the old time base
      robot_ = pipeline::RobotJoints{};            // stamped on it too
      restart_count_ = 0;
      ++counters_.gateway_restarts;
    }
    return;
  }
  if (!r.message) return;
  wire::Limits limits;
  limits.max_joints = static_cast<std::uint32_t>(dof_);
  switch (r.header.type) {
    case wire::PayloadType::kRobotState: {
      wire::RobotStateInfo info;
      std::array<double, robot::kMaxJoints> q{};
      if (wire::decode_robot_state(r.payload, limits, info,
                                   std::span<double>(q.data(), static_cast<std::size_t>(dof_))) !=
          wire::Error::kOk) {
        ++counters_.decode_errors;
        return;
      }
      if (info.joint_count != static_cast<std::uint32_t>(dof_)) {
        ++counters_.bad_joint_count;
        return;
      }
      robot_.sequence = info.sequence;
      robot_.measured_ns = info.measured_ns;
      robot_.dof = dof_;
      robot_.q = q;
      robot_local_ns_ = local_now_ns;
      ++counters_.robot_states;
      return;
    }
    case wire::PayloadType::kConfiguration: {
      wire::Configuration c;
      if (wire::decode_configuration(r.payload, c) != wire::Error::kOk) {
        ++counters_.decode_errors;
        return;
      }
      config_ = c;
      config_pending_ = true;
      ++counters_.configurations;
      return;
    }
    case wire::PayloadType::kTimeReference: {
      wire::TimeReference t;
      if (wire::decode_time_reference(r.payload, t) != wire::Error::kOk) {
        ++counters_.decode_errors;
        return;
      }
      // A lower bound of the offset (control_link.hpp); the largest one of this time base.
      const std::int64_t bound = static_cast<std::int64_t>(t.reference_ns) -
                                 static_cast<std::int64_t>(t.uncertainty_ns) -
                                 static_cast<std::int64_t>(local_now_ns);
      const bool same_base = synchronised_ && t.time_base_id == time_base_id_;
      offset_ns_ = same_base ? std::max(offset_at(local_now_ns), bound) : bound;
      offset_local_ns_ = local_now_ns;
      time_base_id_ = t.time_base_id;
      synchronised_ = true;
      ++counters_.time_references;
      return;
    }
    default:
      return;  // not allowed by the endpoint: cannot happen
  }
}

}  // namespace vigil::firmware
