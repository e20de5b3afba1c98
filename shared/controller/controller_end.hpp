#pragma once
// The robot controller's end of the controller link: ControllerTransmitter protects and encodes
// what the controller sends (JointStateA/B, ControllerStatus, ConfigResponse, Heartbeat);
// ControllerReceiver checks (E2E, e2e.hpp) and decodes what the gateway sends, counts frames
// under CAN ids it does not expect as insertions, and runs the speed limit's receive timeout.
// No heap, no clock inside. Not thread-safe.
#include <array>
#include <cstdint>
#include <span>

#include "shared/controller/can_frame.hpp"
#include "shared/controller/e2e.hpp"
#include "shared/controller/messages.hpp"

namespace vigil::ctl {

class ControllerTransmitter {
 public:
  explicit ControllerTransmitter(std::uint8_t link_id = kDefaultLinkId);
  // JointStateA then JointStateB, with the same alive counter. O(1).
  std::array<CanFrame, 2> joint_state(const JointState& v);
  CanFrame status(const ControllerStatus& v);
  CanFrame config_response(const ConfigResponse& v);
  CanFrame heartbeat(const Heartbeat& v);

 private:
  E2ESender joint_a_, joint_b_, status_, config_, heartbeat_;
};

struct ControllerRxConfig {
  std::uint8_t link_id = kDefaultLinkId;
  std::uint8_t max_delta = 3;  // see E2EConfig
  // No accepted SpeedLimit for longer than this: timeout (0 disables). Default: 3 cycles.
  std::uint64_t speed_limit_timeout_ns = 30'000'000;
  std::span<const std::uint16_t> foreign_data_ids{};  // see E2EConfig; must outlive the receiver
};

struct ControllerRx {
  enum class Kind : std::uint8_t { kNone, kSpeedLimit, kConfigRequest } kind = Kind::kNone;
  E2EFault fault = E2EFault::kNone;
  E2ECheck check{};
  SpeedLimit speed_limit{};
  ConfigRequest config_request{};
};

class ControllerReceiver {
 public:
  explicit ControllerReceiver(const ControllerRxConfig& config, std::uint64_t start_ns = 0);

  // Checks and decodes one received frame. O(1) (plus foreign data ids on CRC failures).
  ControllerRx receive(const CanFrame& f, std::uint64_t now_ns);
  // Call once per cycle: true while the speed limit's receive timeout runs. O(1).
  bool poll(std::uint64_t now_ns);

  // SpeedLimit or ConfigRequest; all zero for the controller's own messages.
  const E2EStats& stats(MessageId m) const;
  std::uint64_t insertions() const { return insertions_; }
  std::uint64_t rejected() const;
  const E2EChecker& speed_limit_checker() const { return speed_limit_; }

 private:
  E2EChecker speed_limit_, config_;
  std::uint64_t insertions_ = 0;
};

}  // namespace vigil::ctl
