#pragma once
// SocketCanTransport: CanTransport over a Linux SocketCAN raw socket (AF_CAN, SOCK_RAW, CAN_RAW)
// bound to one interface, or over any message-preserving socket that carries `struct can_frame`
// (tests use socketpair(AF_UNIX, SOCK_SEQPACKET): the same frame path without an AF_CAN kernel).
// Classic CAN frames only: CAN FD frames (72 bytes) are counted as receive errors; error frames
// (CAN_ERR_FLAG) are counted as bus errors and not delivered.
#include <memory>
#include <string>
#include <string_view>

#include "hal/can/can_transport.hpp"

namespace vigil::hal {

class SocketCanTransport final : public CanTransport {
 public:
  // Opens a raw CAN socket on interface `iface` (e.g. "can0", "vcan0"): socket(), ioctl
  // SIOCGIFINDEX, bind(); error frames are subscribed to. On failure nullptr and `error`, naming
  // the interface and the call, e.g. "socketcan can0: socket(AF_CAN): Address family not
  // supported by protocol (kernel without SocketCAN?)". Start-up only (allocates).
  static std::unique_ptr<SocketCanTransport> open(std::string_view iface, std::string& error);
  // Adopts a connected socket carrying struct can_frame (closed by the destructor; set
  // non-blocking here). name: for logs and messages.
  static std::unique_ptr<SocketCanTransport> from_fd(int fd, std::string_view name);

  ~SocketCanTransport() override;
  SocketCanTransport(const SocketCanTransport&) = delete;
  SocketCanTransport& operator=(const SocketCanTransport&) = delete;

  // One send() of a struct can_frame, MSG_DONTWAIT. O(1), no heap.
  CanStatus send(const ctl::CanFrame& f) override;
  // poll() for at most timeout_ms, then recv(); loops over skipped (error / malformed) frames
  // while more are waiting. O(frames skipped), no heap.
  CanStatus receive(ctl::CanFrame& f, int timeout_ms) override;
  int fd() const override { return fd_; }
  const CanStats& stats() const override { return stats_; }
  std::string_view last_error() const override { return {error_, error_len_}; }
  std::string_view name() const override { return {name_, name_len_}; }

 private:
  SocketCanTransport(int fd, std::string_view name);
  void set_error(const char* op, int err);

  int fd_ = -1;
  CanStats stats_;
  char name_[32] = {};
  std::size_t name_len_ = 0;
  char error_[160] = {};
  std::size_t error_len_ = 0;
};

}  // namespace vigil::hal
