// UdpLink over a connected non-blocking IPv4 UDP socket (see udp_link.hpp for the contract).
// Error texts go into a fixed buffer with snprintf and the GNU strerror_r (which returns a
// static string or fills the caller's buffer): the hot path never touches the heap.
#include "hal/udp/udp_link.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "hal/udp/socket_io.hpp"

namespace vigil::hal {
namespace {

using detail::to_sockaddr;

std::string errno_text(int err) {
  char buf[128];
  return ::strerror_r(err, buf, sizeof buf);
}

}  // namespace

std::unique_ptr<UdpLink> UdpLink::open(const UdpEndpoint& local, const UdpEndpoint& peer,
                                       std::size_t max_datagram, std::string& error) {
  if (max_datagram == 0 || max_datagram > kMaxUdpPayload) {
    error = "udp: max_datagram " + std::to_string(max_datagram) + " out of range 1.." +
            std::to_string(kMaxUdpPayload);
    return nullptr;
  }
  if (peer.port == 0) {
    error = "udp: peer " + to_string(peer) + ": port 0 (a peer needs a port 1..65535)";
    return nullptr;
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    error = "udp: socket: " + errno_text(errno);
    return nullptr;
  }
  auto fail = [&](const std::string& what) -> std::unique_ptr<UdpLink> {
    error = "udp: " + what + ": " + errno_text(errno);
    ::close(fd);
    return nullptr;
  };
  // Drop counting is a diagnostic (the black channel above detects the loss itself), so a
  // kernel or emulator without SO_RXQ_OVFL (qemu-user) does not stop the link.
  const int one = 1;
  const bool counts = ::setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one) == 0;
  const sockaddr_in la = to_sockaddr(local);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&la), sizeof la) != 0) {
    return fail("bind " + to_string(local));
  }
  const sockaddr_in pa = to_sockaddr(peer);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&pa), sizeof pa) != 0) {
    return fail("connect " + to_string(peer));
  }
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len) != 0) {
    return fail("getsockname");
  }
  auto link = std::unique_ptr<UdpLink>(new UdpLink(fd, peer, ntohs(bound.sin_port), max_datagram));
  link->counts_overflows_ = counts;
  return link;
}

UdpLink::UdpLink(int fd, const UdpEndpoint& peer, std::uint16_t local_port,
                 std::size_t max_datagram)
    : fd_(fd), peer_(peer), local_port_(local_port), max_datagram_(max_datagram) {
  const std::string p = to_string(peer);
  std::snprintf(peer_text_, sizeof peer_text_, "%s", p.c_str());
}

UdpLink::~UdpLink() {
  if (fd_ >= 0) ::close(fd_);
}

void UdpLink::set_error(const char* op, int err) {
  char buf[96];
  const char* text = ::strerror_r(err, buf, sizeof buf);
  const int n = std::snprintf(error_, sizeof error_, "%s %s: %s", op, peer_text_, text);
  error_len_ = n < 0 ? 0 : std::min(static_cast<std::size_t>(n), sizeof error_ - 1);
}

LinkResult UdpLink::send(std::span<const std::byte> datagram) {
  if (datagram.size() > max_datagram_) {
    ++stats_.send_dropped;
    const int n = std::snprintf(error_, sizeof error_, "send to %s: %zu bytes > max_datagram %zu",
                                peer_text_, datagram.size(), max_datagram_);
    error_len_ = n < 0 ? 0 : std::min(static_cast<std::size_t>(n), sizeof error_ - 1);
    return {LinkStatus::kTooLarge, 0};
  }
  for (int attempt = 0; attempt < 3; ++attempt) {
    const ssize_t n = ::send(fd_, datagram.data(), datagram.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n >= 0) {
      ++stats_.sent;
      return {LinkStatus::kOk, static_cast<std::size_t>(n)};
    }
    const int err = errno;
    if (err == EINTR) continue;
    ++stats_.send_dropped;
    set_error("send to", err);
    switch (err) {
      case EAGAIN:
      case ENOBUFS:  // a full device queue: like a full socket buffer, the datagram is dropped
        return {LinkStatus::kWouldBlock, 0};
      case ECONNREFUSED:
        return {LinkStatus::kRefused, 0};
      case EMSGSIZE:
        return {LinkStatus::kTooLarge, 0};
      default:
        return {LinkStatus::kError, 0};
    }
  }
  ++stats_.send_dropped;
  set_error("send to", EINTR);
  return {LinkStatus::kError, 0};
}

LinkResult UdpLink::receive(std::span<std::byte> buffer) {
  bool truncated = false;
  const long n = detail::receive_datagram(fd_, buffer, nullptr, overflows_, truncated);
  if (n < 0) {
    const int err = static_cast<int>(-n);
    if (err == EAGAIN) return {LinkStatus::kWouldBlock, 0};
    ++stats_.receive_errors;
    set_error("receive from", err);
    return {err == ECONNREFUSED ? LinkStatus::kRefused : LinkStatus::kError, 0};
  }
  const auto size = static_cast<std::size_t>(n);
  if (truncated) {
    ++stats_.receive_errors;
    const int k = std::snprintf(error_, sizeof error_,
                                "receive from %s: %zu-byte datagram truncated to %zu bytes",
                                peer_text_, size, buffer.size());
    error_len_ = k < 0 ? 0 : std::min(static_cast<std::size_t>(k), sizeof error_ - 1);
    return {LinkStatus::kTooLarge, buffer.size()};
  }
  ++stats_.received;
  return {LinkStatus::kOk, size};
}

bool UdpLink::set_send_buffer(std::size_t bytes, std::string& error) {
  const int v = bytes > 0x7fffffff ? 0x7fffffff : static_cast<int>(bytes);
  if (::setsockopt(fd_, SOL_SOCKET, SO_SNDBUF, &v, sizeof v) != 0) {
    error = "udp: setsockopt SO_SNDBUF " + std::to_string(bytes) + ": " + errno_text(errno);
    return false;
  }
  return true;
}

bool UdpLink::set_receive_buffer(std::size_t bytes, std::string& error) {
  const int v = bytes > 0x7fffffff ? 0x7fffffff : static_cast<int>(bytes);
  if (::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &v, sizeof v) != 0) {
    error = "udp: setsockopt SO_RCVBUF " + std::to_string(bytes) + ": " + errno_text(errno);
    return false;
  }
  return true;
}

std::size_t UdpLink::send_buffer() const {
  int v = 0;
  socklen_t len = sizeof v;
  if (::getsockopt(fd_, SOL_SOCKET, SO_SNDBUF, &v, &len) != 0 || v < 0) return 0;
  return static_cast<std::size_t>(v);
}

std::size_t UdpLink::receive_buffer() const {
  int v = 0;
  socklen_t len = sizeof v;
  if (::getsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &v, &len) != 0 || v < 0) return 0;
  return static_cast<std::size_t>(v);
}

}  // namespace vigil::hal
