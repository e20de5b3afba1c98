#pragma once
// UdpLink: the camera network's DatagramLink over one non-blocking IPv4 UDP socket, bound to a
// local endpoint and connect()ed to its one peer. Connecting does two things the safety case
// relies on: the kernel delivers only the peer's datagrams (a third host's are discarded before
// they reach receive()), and an ICMP port-unreachable from the peer is reported on the next
// send or receive as LinkStatus::kRefused (no gateway listening: standalone operation).
//
// send() and receive() never block (MSG_DONTWAIT) and never allocate: receive uses recvmsg with
// MSG_TRUNC, so a datagram longer than the caller's buffer is detected (kTooLarge, counted) and
// not mistaken for a short one, and SO_RXQ_OVFL, so datagrams the kernel dropped because the
// receive buffer was full are counted (receive_overflows()) rather than lost silently.
// Not thread-safe: one thread owns a link.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "hal/api/datagram_link.hpp"
#include "hal/udp/endpoint.hpp"

namespace vigil::hal {

class UdpLink final : public DatagramLink {
 public:
  // Largest UDP payload over IPv4 (65535 - 20 IP header - 8 UDP header).
  static constexpr std::size_t kMaxUdpPayload = 65507;

  // Opens the socket, binds it to `local` (port 0 = ephemeral; address 0.0.0.0 = any) and
  // connects it to `peer` (port 1..65535). max_datagram: 1..kMaxUdpPayload, the largest datagram
  // send() accepts. On failure returns nullptr and sets `error`, naming the call and endpoint,
  // e.g. "udp: bind 127.0.0.1:5000: Address already in use". Start-up only (allocates).
  static std::unique_ptr<UdpLink> open(const UdpEndpoint& local, const UdpEndpoint& peer,
                                       std::size_t max_datagram, std::string& error);

  ~UdpLink() override;  // closes the socket
  UdpLink(const UdpLink&) = delete;
  UdpLink& operator=(const UdpLink&) = delete;

  // One datagram to the peer. kOk: handed to the kernel whole. kTooLarge: longer than
  // max_datagram() (nothing sent; EMSGSIZE from the kernel maps here too). kWouldBlock: the
  // socket buffer is full (datagram dropped). kRefused: the peer's port was unreachable (ICMP
  // seen since the last call; the datagram may or may not have left). kError: see last_error().
  // Every status but kOk counts in stats().send_dropped. O(size) (one system call).
  LinkResult send(std::span<const std::byte> datagram) override;
  // The next waiting datagram from the peer into `buffer`. kOk: size bytes received.
  // kWouldBlock: nothing waiting. kTooLarge: the datagram was longer than `buffer` (it is
  // consumed; size = bytes stored, the content is unusable). kRefused: ICMP port unreachable
  // from the peer. kError: see last_error(). kTooLarge, kRefused and kError count in
  // stats().receive_errors. O(size) (one system call).
  LinkResult receive(std::span<std::byte> buffer) override;

  std::size_t max_datagram() const override { return max_datagram_; }
  const LinkStats& stats() const override { return stats_; }
  // The last failure of send/receive ("send to 127.0.0.1:5000: ..."); empty before any.
  std::string_view last_error() const override { return {error_, error_len_}; }

  std::uint16_t local_port() const { return local_port_; }
  const UdpEndpoint& peer() const { return peer_; }
  // Datagrams the kernel dropped because the receive buffer was full. The kernel attaches its
  // running count to each datagram when it queues it, so drops show with the next datagram
  // that is queued after them (and received here), not earlier.
  // 0 when !counts_overflows().
  std::uint64_t receive_overflows() const { return overflows_; }
  // Whether the kernel reports receive-buffer drops (SO_RXQ_OVFL; Linux since 2.6.33; not
  // emulated by qemu-user).
  bool counts_overflows() const { return counts_overflows_; }
  // The socket, for poll()/epoll: readable when a datagram or an error (kRefused) waits.
  int native_handle() const { return fd_; }

  // SO_SNDBUF / SO_RCVBUF (start-up). Linux doubles the request for bookkeeping and caps it at
  // net.core.wmem_max / rmem_max; the *_buffer() accessors report what the kernel applied.
  // false + `error` when setsockopt fails.
  bool set_send_buffer(std::size_t bytes, std::string& error);
  bool set_receive_buffer(std::size_t bytes, std::string& error);
  std::size_t send_buffer() const;
  std::size_t receive_buffer() const;

 private:
  UdpLink(int fd, const UdpEndpoint& peer, std::uint16_t local_port, std::size_t max_datagram);
  // Records "<op> <peer>: <strerror(err)>" in the fixed error buffer (no allocation).
  void set_error(const char* op, int err);

  int fd_ = -1;
  UdpEndpoint peer_;
  std::uint16_t local_port_ = 0;
  std::size_t max_datagram_ = 0;
  LinkStats stats_;
  std::uint64_t overflows_ = 0;
  bool counts_overflows_ = false;
  char peer_text_[24] = {};  // "255.255.255.255:65535"
  char error_[160] = {};
  std::size_t error_len_ = 0;
};

}  // namespace vigil::hal
