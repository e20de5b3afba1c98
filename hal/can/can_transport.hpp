#pragma once
// CanTransport: the robot-controller link's frame transport, one interface over SocketCAN and
// SLCAN (and a logging decorator). It only moves frames: end-to-end checks (data id, counter,
// CRC, timeouts) sit on top in shared/controller. Never blocks longer than asked, never
// allocates after construction. Not thread-safe: one thread owns a transport.
#include <cstdint>
#include <string_view>

#include "shared/controller/can_frame.hpp"

namespace vigil::hal {

enum class CanStatus : std::uint8_t {
  kOk,
  kWouldBlock,  // send: no room (frame dropped, counted); receive: nothing within the timeout
  kClosed,      // the other end hung up (socket peer closed, tty hang-up)
  kError,       // anything else; last_error() says what
};
std::string_view to_string(CanStatus s);

struct CanStats {
  std::uint64_t sent = 0;
  std::uint64_t send_dropped = 0;  // kWouldBlock, invalid frame, or write error
  std::uint64_t received = 0;
  std::uint64_t receive_errors = 0;  // malformed input: wrong size, bad SLCAN line, DLC > 8
  std::uint64_t bus_errors = 0;      // SocketCAN error frames; SLCAN BEL (adapter refused)
  // SLCAN only: CR acknowledgements and transmit acks (z/Z), and the other host's set-up
  // commands (O, C, Sn, V, ...) seen when two hosts share a tty line; neither is a frame.
  std::uint64_t acks = 0;
  std::uint64_t peer_commands = 0;
};

class CanTransport {
 public:
  virtual ~CanTransport() = default;
  // Queues one frame; never blocks. kOk: handed on (kernel socket or tty). kWouldBlock: no
  // room, dropped. kError: the frame is not well formed (ctl::well_formed) or the write failed.
  virtual CanStatus send(const ctl::CanFrame& f) = 0;
  // The next frame: waits at most timeout_ms (0: only what is already there). Malformed input
  // and error frames are counted and skipped. After poll() says fd() is readable, call
  // receive(f, 0) until kWouldBlock: one read may bring several frames.
  virtual CanStatus receive(ctl::CanFrame& f, int timeout_ms) = 0;
  // For poll()/epoll: readable when input waits.
  virtual int fd() const = 0;
  virtual const CanStats& stats() const = 0;
  // The last failure, e.g. "slcan /dev/ttyACM0: write: Input/output error"; empty before any.
  virtual std::string_view last_error() const = 0;
  // Interface name for logs ("can0", or the tty's name).
  virtual std::string_view name() const = 0;
};

}  // namespace vigil::hal
