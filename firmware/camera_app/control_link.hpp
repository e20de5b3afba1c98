#pragma once
// Gateway -> camera messages (PROTOCOL.md 5.6-5.8): robot state, configuration, time reference.
// Drains the datagram link without blocking, checks every datagram with the black-channel
// receiver (shared/wire/receiver.hpp: corruption, repetition, loss, insertion, order,
// masquerade), decodes accepted messages and keeps the newest of each. No heap after
// construction.
#include <cstdint>
#include <memory>

#include "hal/api/clock.hpp"
#include "hal/api/datagram_link.hpp"
#include "shared/pipeline/camera_pipeline.hpp"
#include "shared/wire/payload_control.hpp"
#include "shared/wire/receiver.hpp"

namespace vigil::firmware {

struct ControlCounters {
  std::uint64_t robot_states = 0;
  std::uint64_t configurations = 0;
  std::uint64_t time_references = 0;
  std::uint64_t decode_errors = 0;     // accepted by the receiver but not decodable (never: the
                                       // receiver validates payloads; counted for defence)
  std::uint64_t bad_joint_count = 0;   // robot state with another number of joints than the model
  std::uint64_t gateway_restarts = 0;  // new gateway sessions taken on a clock that went back
};

class ControlLink {
 public:
  // own_id: this camera's node id; gateway_id: the only source accepted; dof: joints expected.
  ControlLink(std::uint16_t own_id, std::uint16_t gateway_id, std::size_t max_datagram, int dof);
  ~ControlLink();

  // Reads every waiting datagram from link (non-blocking) and handles it. clock: the camera's,
  // read after each datagram is received (a time reference's bound must be taken after it
  // arrived: one reading before the drain would date a reference that arrives during it too
  // early, a bound above the true offset).
  void poll(hal::DatagramLink& link, const hal::Clock& clock);

  // The newest robot state accepted (sequence kNoRobotState before the first).
  const pipeline::RobotJoints& robot() const { return robot_; }
  bool has_robot() const { return robot_.sequence != wire::kNoRobotState; }
  // Local clock time when the newest robot state arrived.
  std::uint64_t robot_received_local_ns() const { return robot_local_ns_; }

  // A configuration not yet taken (take_configuration clears it).
  bool configuration_pending() const { return config_pending_; }
  wire::Configuration take_configuration() {
    config_pending_ = false;
    return config_;
  }

  // Time base: gateway time = local time + offset once a time reference arrived. A reference is
  // read after the gateway sealed it, so its reference time (less its stated uncertainty) minus
  // the local time of reading is a lower bound of the true offset: the transit and the wait until
  // this poll count against it, never for it. The offset kept is the largest such bound, less
  // what the two clocks may have drifted apart since (kClockDriftPpm), so that a capture stamped
  // with it lies at or before the gateway's time of that instant: a frame may look older than it
  // is, never younger (gateway/fusion grows every piece by its age). The newest bound alone would
  // carry the whole wait until the poll: up to a frame period (100 ms at 10 fps) of age on every
  // frame. A new time base id starts over.
  bool synchronised() const { return synchronised_; }
  std::uint64_t to_system_time(std::uint64_t local_ns) const {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(local_ns) + offset_at(local_ns));
  }
  // The offset bound at local time local_ns (O(1)); 0 before the first reference.
  std::int64_t offset_at(std::uint64_t local_ns) const {
    if (!synchronised_) return 0;
    const std::uint64_t dt =
        local_ns > offset_local_ns_ ? local_ns - offset_local_ns_ : offset_local_ns_ - local_ns;
    return offset_ns_ - static_cast<std::int64_t>(dt / (1'000'000 / kClockDriftPpm));
  }
  // Bound of the relative rate of the camera's and the gateway's clocks: two crystals within
  // +-100 ppm each.
  static constexpr std::uint64_t kClockDriftPpm = 200;

  // The reverse mapping at the current bound (system time - offset); for tests and logs.
  std::uint64_t to_local_time(std::uint64_t system_ns) const {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(system_ns) - offset_ns_);
  }

  const wire::LinkStats& wire_stats() const;
  std::uint64_t wire_faults() const { return wire_stats().rejected(); }
  const ControlCounters& counters() const { return counters_; }

 private:
  void handle(const wire::Reception& r, std::uint64_t local_now_ns);

  static constexpr std::size_t kMaxMessage = 4096;  // robot state of 255 joints: 2,100 bytes
  static constexpr std::size_t kMaxFragments = 64;
  std::unique_ptr<wire::FixedEndpoint<kMaxMessage, kMaxFragments>> endpoint_;
  std::unique_ptr<std::byte[]> datagram_;
  std::size_t max_datagram_ = 0;
  int dof_ = 0;
  pipeline::RobotJoints robot_;
  std::uint64_t robot_local_ns_ = 0;
  wire::Configuration config_{};
  bool config_pending_ = false;
  // A gateway restarted on a host that rebooted stamps on a clock that starts again near 0, so
  // the receiver takes its new session for a late message of the old one (wrong order). While
  // the current session has been silent for kGatewaySilenceNs (the gateway sends a time
  // reference every cycle), kRestartEvidence time references of one such session with rising
  // sequence numbers (a live gateway, not stray late messages) make the old session forgotten and
  // retired, and the new one taken, with its time from its first reference.
  static constexpr int kRestartEvidence = 3;
  static constexpr std::uint64_t kGatewaySilenceNs = 500'000'000;
  std::uint64_t accepted_local_ns_ = 0;  // local time of the last accepted message
  std::uint32_t restart_session_ = 0;
  std::uint32_t restart_sequence_ = 0;
  int restart_count_ = 0;
  bool synchronised_ = false;
  std::uint32_t time_base_id_ = 0;
  std::int64_t offset_ns_ = 0;         // the bound at offset_local_ns_
  std::uint64_t offset_local_ns_ = 0;  // local time of the last reference
  ControlCounters counters_;
};

}  // namespace vigil::firmware
