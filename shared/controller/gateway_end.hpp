#pragma once
// The gateway's end of the controller link: GatewayTransmitter protects and encodes what the
// gateway sends (SpeedLimit, ConfigRequest); GatewayReceiver checks (E2E, e2e.hpp) and decodes
// what the controller sends, pairs JointStateA/B into one 6-joint sample, counts frames under
// CAN ids it does not expect as insertions, and reports receive timeouts per message.
// No heap, no clock inside. Not thread-safe.
#include <array>
#include <cstdint>
#include <span>

#include "shared/controller/can_frame.hpp"
#include "shared/controller/e2e.hpp"
#include "shared/controller/messages.hpp"

namespace vigil::ctl {

class GatewayTransmitter {
 public:
  explicit GatewayTransmitter(std::uint8_t link_id = kDefaultLinkId);
  // Encoded, counter stepped, CRC set: ready to send. O(1).
  CanFrame speed_limit(const SpeedLimit& v);
  CanFrame config_request(const ConfigRequest& v);

 private:
  E2ESender speed_limit_;
  E2ESender config_request_;
};

struct GatewayRxConfig {
  std::uint8_t link_id = kDefaultLinkId;
  std::uint8_t max_delta = 3;  // see E2EConfig
  // Receive timeouts (0 disables). Defaults: 3 cycles plus half a cycle. JointStateB pairs with
  // its JointStateA only when it follows within joint_state_timeout_ns.
  std::uint64_t joint_state_timeout_ns = 35'000'000;
  std::uint64_t status_timeout_ns = 175'000'000;
  std::uint64_t heartbeat_timeout_ns = 350'000'000;
  std::span<const std::uint16_t> foreign_data_ids{};  // see E2EConfig; must outlive the receiver
};

struct GatewayRx {
  // What the frame completed: kJointState (both halves of a sample accepted), kControllerStatus,
  // kConfigResponse or kHeartbeat; kNone when nothing new is usable (a fault, or JointStateA
  // waiting for its B).
  enum class Kind : std::uint8_t {
    kNone,
    kJointState,
    kControllerStatus,
    kConfigResponse,
    kHeartbeat
  } kind = Kind::kNone;
  E2EFault fault = E2EFault::kNone;
  E2ECheck check{};  // of this frame (for kInsertion: default)
  JointState joint_state{};
  ControllerStatus status{};
  ConfigResponse config_response{};
  Heartbeat heartbeat{};
};

// Which receive timeouts are running (poll()).
struct GatewayTimeouts {
  bool joint_state = false;
  bool status = false;
  bool heartbeat = false;
  bool any() const { return joint_state || status || heartbeat; }
};

class GatewayReceiver {
 public:
  explicit GatewayReceiver(const GatewayRxConfig& config, std::uint64_t start_ns = 0);

  // Checks and decodes one received frame. O(1) (plus foreign data ids on CRC failures).
  GatewayRx receive(const CanFrame& f, std::uint64_t now_ns);
  // Call once per cycle: receive timeouts (counted in each message's stats). O(1).
  GatewayTimeouts poll(std::uint64_t now_ns);

  // Per message received here (controller -> gateway); all zero for the gateway's own.
  const E2EStats& stats(MessageId m) const;
  std::uint64_t insertions() const { return insertions_; }
  // JointStateB frames accepted without the matching JointStateA (and As superseded unpaired).
  std::uint64_t unpaired_joint_frames() const { return unpaired_; }
  // Total frames rejected: all E2E faults of all messages plus insertions.
  std::uint64_t rejected() const;

 private:
  E2EChecker& checker(MessageId m);

  E2EChecker joint_a_, joint_b_, status_, config_, heartbeat_;
  std::uint64_t insertions_ = 0;
  std::uint64_t unpaired_ = 0;
  std::uint64_t pair_window_ns_;  // B must follow its A within this (joint_state_timeout_ns)
  bool a_pending_ = false;
  std::uint8_t a_counter_ = 0;
  std::uint64_t a_ns_ = 0;
  JointState pending_{};
};

}  // namespace vigil::ctl
