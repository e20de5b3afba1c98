#pragma once
// Datagram link: unreliable, message-preserving, non-blocking transport between one camera and
// its gateway (UDP on the camera network). The black-channel checks (shared/wire) sit on top:
// the link only moves bytes.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace vigil::hal {

enum class LinkStatus : std::uint8_t {
  kOk,
  kWouldBlock,  // send: no room in the socket buffer (datagram dropped); receive: nothing waiting
  kRefused,     // the peer is not listening (ICMP port unreachable seen): standalone operation
  kTooLarge,    // send: datagram larger than the link's maximum; receive: truncated datagram
  kError,       // anything else; last_error() says what
};

struct LinkResult {
  LinkStatus status = LinkStatus::kError;
  std::size_t size = 0;  // bytes sent or received
};

struct LinkStats {
  std::uint64_t sent = 0;
  std::uint64_t send_dropped = 0;  // kWouldBlock, kRefused, kTooLarge, kError on send
  std::uint64_t received = 0;
  std::uint64_t receive_errors = 0;  // truncated or failed receives
};

class DatagramLink {
 public:
  virtual ~DatagramLink() = default;
  // Never blocks, never allocates.
  virtual LinkResult send(std::span<const std::byte> datagram) = 0;
  // Never blocks, never allocates; kWouldBlock when nothing is waiting. Only datagrams from the
  // configured peer are delivered.
  virtual LinkResult receive(std::span<std::byte> buffer) = 0;
  virtual std::size_t max_datagram() const = 0;
  virtual const LinkStats& stats() const = 0;
  virtual std::string_view last_error() const = 0;
};

}  // namespace vigil::hal
