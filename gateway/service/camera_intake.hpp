#pragma once
// The gateway's end of the camera network: one UDP port every camera sends to, one black-channel
// endpoint per configured camera (shared/wire: CRC, sequence, session, delay, masquerade), and
// per camera the newest accepted frame message (its level's payload) and status. It also sends
// the gateway -> camera messages: robot state, configuration (level, thresholds), time reference.
//
// Routing: a datagram goes to the endpoint of the camera whose node id its fragment header
// names (an unknown id is an insertion). A camera is pinned to the UDP address of its first
// accepted message; an accepted-looking datagram for it from another address is a masquerade
// (counted, dropped) unless the camera has been silent for longer than `repin_after_ns` (a
// restarted camera gets a new port).
//
// All memory is taken in the constructor; poll() and the send_* calls never allocate.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "gateway/service/gateway_config.hpp"
#include "hal/udp/udp_port.hpp"
#include "shared/wire/message.hpp"
#include "shared/wire/payload_control.hpp"
#include "shared/wire/payload_status.hpp"
#include "shared/wire/receiver.hpp"

namespace vigil::gateway {

// The newest accepted frame message of one camera (a copy: the endpoint's buffer is reused).
struct CameraFrame {
  wire::MessageHeader header{};
  std::span<const std::byte> payload;  // into the intake's per-camera buffer
  std::uint64_t received_ns = 0;       // gateway clock
  std::uint64_t number = 0;            // frames accepted so far (1 = the first)
};

// The newest accepted foreground thresholds of a depth camera (type 6, PROTOCOL.md 5.9).
struct CameraThresholds {
  std::uint32_t session = 0;           // the sender session of their message
  std::span<const std::byte> payload;  // into the intake's per-camera buffer
  std::uint64_t number = 0;            // thresholds messages accepted so far
};

struct CameraLinkState {
  std::uint16_t node_id = 0;
  bool has_peer = false;
  hal::UdpEndpoint peer;
  // Where the camera's newest message that was valid but for its time came from: a
  // camera without a time reference stamps with its own clock, so none of its messages is
  // accepted (and it is never pinned) until it is told the time. Time references go there too,
  // nothing else (PROTOCOL.md 5.8).
  bool has_time_peer = false;
  hal::UdpEndpoint time_peer;
  std::uint64_t time_peer_ns = 0;  // when; used for repin_after_ns (then no more references)
  bool has_frame = false;
  CameraFrame frame;
  std::uint64_t consumed = 0;  // frame.number the cycle last took
  bool has_thresholds = false;
  CameraThresholds thresholds;
  std::uint64_t thresholds_consumed = 0;
  // The newest status of the camera's current session (cleared when a new session starts, or
  // when a status of it does not decode): what it says holds for that session's frames only.
  bool has_status = false;
  wire::CameraStatus status{};
  std::uint32_t status_session = 0;
  std::uint64_t status_ns = 0;
  std::uint32_t invalid_streak = 0;  // rejected messages since the last accepted frame
  std::uint64_t address_masquerades = 0;
  std::uint64_t lost_messages = 0;
};

class CameraIntake {
 public:
  // Opens the port (config.listen). Throws std::runtime_error naming the endpoint when it cannot
  // be bound. max_send_age_ns: the delay bound of the black channel (0: off).
  CameraIntake(const GatewayConfig& config, std::uint32_t session, std::uint64_t max_send_age_ns,
               std::uint64_t repin_after_ns);
  ~CameraIntake();
  CameraIntake(const CameraIntake&) = delete;
  CameraIntake& operator=(const CameraIntake&) = delete;

  // Drains every waiting datagram (at most max_datagrams). O(bytes received). No heap.
  std::size_t poll(std::uint64_t now_ns, std::size_t max_datagrams = 100000);

  std::size_t cameras() const { return states_.size(); }
  const CameraLinkState& state(std::size_t camera) const { return states_[camera]; }
  // The frame the cycle has not taken yet, or null. Marks it taken.
  const CameraFrame* take_frame(std::size_t camera);
  // Thresholds the cycle has not taken yet (depth cameras), or null. Marks them taken.
  const CameraThresholds* take_thresholds(std::size_t camera);
  const wire::LinkStats& stats(std::size_t camera) const;
  std::uint64_t unknown_source_datagrams() const { return unknown_; }
  const hal::UdpPort& port() const { return *port_; }
  std::uint16_t local_port() const { return port_->local_port(); }

  // Gateway -> camera. Sent only to cameras with a pinned address; false when nothing left or a
  // datagram was dropped. No heap.
  bool send_robot_state(std::size_t camera, const wire::RobotStateInfo& info,
                        std::span<const double> joints, std::uint64_t now_ns);
  bool send_configuration(std::size_t camera, const wire::Configuration& c, std::uint64_t now_ns);
  bool send_time_reference(std::size_t camera, const wire::TimeReference& t, std::uint64_t now_ns);

 private:
  struct Camera;
  bool send(std::size_t camera, wire::PayloadType type, std::size_t payload_size,
            std::uint64_t now_ns);
  std::size_t route(std::span<const std::byte> datagram) const;

  std::unique_ptr<hal::UdpPort> port_;
  std::vector<std::unique_ptr<Camera>> cams_;
  std::vector<CameraLinkState> states_;
  std::vector<std::byte> datagram_;
  std::vector<std::byte> out_message_;
  std::vector<std::byte> out_datagram_;
  wire::Sender sender_;
  std::uint16_t node_id_;
  std::uint64_t repin_after_ns_;
  std::uint64_t unknown_ = 0;
};

}  // namespace vigil::gateway
