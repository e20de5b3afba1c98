#pragma once
// Gateway -> camera messages (PROTOCOL.md 5.6-5.8): robot state, configuration, time reference.
// Drains the datagram link without blocking, checks every datagram with the black-channel
// receiver (shared/wire/receiver.hpp: corruption, repetition, loss, insertion, order,
// masquerade), decodes accepted messages and keeps the newest of each. No heap after
// construction.
#include <cstdint>
#include <memory>

#include "hal/api/datagram_link.hpp"
#include "shared/pipeline/camera_pipeline.hpp"
#include "shared/wire/payload_control.hpp"
#include "shared/wire/receiver.hpp"

namespace vigil::firmware {

struct ControlCounters {
  std::uint64_t robot_states = 0;
  std::uint64_t configurations = 0;
  std::uint64_t time_references = 0;
  std::uint64_t decode_errors = 0;    // accepted by the receiver but not decodable (never: the
                                      // receiver validates payloads; counted for defence)
  std::uint64_t bad_joint_count = 0;  // robot state with another number of joints than the model
};

class ControlLink {
 public:
  // own_id: this camera's node id; gateway_id: the only source accepted; dof: joints expected.
  ControlLink(std::uint16_t own_id, std::uint16_t gateway_id, std::size_t max_datagram, int dof);
  ~ControlLink();

  // Reads every waiting datagram from link (non-blocking) and handles it. local_now_ns: the
  // camera's clock.
  void poll(hal::DatagramLink& link, std::uint64_t local_now_ns);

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

  // Time base: gateway time = local time + offset once a time reference arrived.
  bool synchronised() const { return synchronised_; }
  std::uint64_t to_system_time(std::uint64_t local_ns) const {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(local_ns) + offset_ns_);
  }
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
  bool synchronised_ = false;
  std::int64_t offset_ns_ = 0;
  ControlCounters counters_;
};

}  // namespace vigil::firmware
