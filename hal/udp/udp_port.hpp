#pragma once
// UdpPort: the gateway's side of the camera network, one non-blocking IPv4 UDP socket bound to
// a local endpoint and not connected, so that every camera sends to the same port. Each
// datagram comes with its source address; the black channel above (shared/wire) decides whom
// it belongs to and pins each camera to the address it first spoke from (masquerade).
// Like UdpLink: never blocks, never allocates after open(), MSG_TRUNC detects oversize
// datagrams, SO_RXQ_OVFL counts kernel drops. Not thread-safe.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "hal/api/datagram_link.hpp"
#include "hal/udp/endpoint.hpp"

namespace vigil::hal {

class UdpPort {
 public:
  // Opens and binds to `local` (port 0: ephemeral). max_datagram as for UdpLink. nullptr and
  // `error` ("udp: bind 127.0.0.1:7700: Address already in use") on failure. Allocates.
  static std::unique_ptr<UdpPort> open(const UdpEndpoint& local, std::size_t max_datagram,
                                       std::string& error);
  ~UdpPort();
  UdpPort(const UdpPort&) = delete;
  UdpPort& operator=(const UdpPort&) = delete;

  // The next waiting datagram and its source. Statuses as UdpLink::receive. O(size).
  LinkResult receive_from(std::span<std::byte> buffer, UdpEndpoint& from);
  // One datagram to `to`. Statuses as UdpLink::send. O(size).
  LinkResult send_to(std::span<const std::byte> datagram, const UdpEndpoint& to);

  std::uint16_t local_port() const { return local_port_; }
  std::size_t max_datagram() const { return max_datagram_; }
  const LinkStats& stats() const { return stats_; }
  std::uint64_t receive_overflows() const { return overflows_; }
  std::string_view last_error() const { return {error_, error_len_}; }
  int native_handle() const { return fd_; }
  bool set_receive_buffer(std::size_t bytes, std::string& error);

 private:
  UdpPort(int fd, std::uint16_t local_port, std::size_t max_datagram)
      : fd_(fd), local_port_(local_port), max_datagram_(max_datagram) {}
  void set_error(const char* op, const UdpEndpoint& peer, int err);

  int fd_ = -1;
  std::uint16_t local_port_ = 0;
  std::size_t max_datagram_ = 0;
  LinkStats stats_;
  std::uint64_t overflows_ = 0;
  char error_[160] = {};
  std::size_t error_len_ = 0;
};

}  // namespace vigil::hal
