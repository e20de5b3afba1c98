// UdpPort over an unconnected non-blocking IPv4 UDP socket (see udp_port.hpp).
#include "hal/udp/udp_port.hpp"

#include <fcntl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "hal/udp/socket_io.hpp"
#include "hal/udp/udp_link.hpp"

namespace vigil::hal {
namespace {

std::string errno_text(int err) {
  char buf[128];
  return ::strerror_r(err, buf, sizeof buf);
}

}  // namespace

std::unique_ptr<UdpPort> UdpPort::open(const UdpEndpoint& local, std::size_t max_datagram,
                                       std::string& error) {
  if (max_datagram == 0 || max_datagram > UdpLink::kMaxUdpPayload) {
    error = "udp: max_datagram " + std::to_string(max_datagram) + " out of range 1.." +
            std::to_string(UdpLink::kMaxUdpPayload);
    return nullptr;
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    error = "udp: socket: " + errno_text(errno);
    return nullptr;
  }
  const int one = 1;
  (void)::setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one);  // diagnostic only
  const sockaddr_in la = detail::to_sockaddr(local);
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&la), sizeof la) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len) != 0) {
    error = "udp: bind " + to_string(local) + ": " + errno_text(errno);
    ::close(fd);
    return nullptr;
  }
  return std::unique_ptr<UdpPort>(new UdpPort(fd, ntohs(bound.sin_port), max_datagram));
}

UdpPort::~UdpPort() {
  if (fd_ >= 0) ::close(fd_);
}

void UdpPort::set_error(const char* op, const UdpEndpoint& peer, int err) {
  char buf[96];
  const char* text = ::strerror_r(err, buf, sizeof buf);
  const auto& a = peer.address;
  const int n = std::snprintf(error_, sizeof error_, "%s %u.%u.%u.%u:%u: %s", op, a[0], a[1], a[2],
                              a[3], peer.port, text);
  error_len_ = n < 0 ? 0 : std::min(static_cast<std::size_t>(n), sizeof error_ - 1);
}

LinkResult UdpPort::receive_from(std::span<std::byte> buffer, UdpEndpoint& from) {
  sockaddr_in src{};
  bool truncated = false;
  const long n = detail::receive_datagram(fd_, buffer, &src, overflows_, truncated);
  if (n < 0) {
    if (-n == EAGAIN) return {LinkStatus::kWouldBlock, 0};
    ++stats_.receive_errors;
    set_error("receive on", {}, static_cast<int>(-n));
    return {LinkStatus::kError, 0};
  }
  from = detail::from_sockaddr(src);
  if (truncated) {
    ++stats_.receive_errors;
    return {LinkStatus::kTooLarge, buffer.size()};
  }
  ++stats_.received;
  return {LinkStatus::kOk, static_cast<std::size_t>(n)};
}

LinkResult UdpPort::send_to(std::span<const std::byte> datagram, const UdpEndpoint& to) {
  if (datagram.size() > max_datagram_) {
    ++stats_.send_dropped;
    return {LinkStatus::kTooLarge, 0};
  }
  const sockaddr_in a = detail::to_sockaddr(to);
  for (int attempt = 0; attempt < 3; ++attempt) {
    const ssize_t n = ::sendto(fd_, datagram.data(), datagram.size(), MSG_DONTWAIT | MSG_NOSIGNAL,
                               reinterpret_cast<const sockaddr*>(&a), sizeof a);
    if (n >= 0) {
      ++stats_.sent;
      return {LinkStatus::kOk, static_cast<std::size_t>(n)};
    }
    const int err = errno;
    if (err == EINTR) continue;
    ++stats_.send_dropped;
    set_error("send to", to, err);
    if (err == EAGAIN || err == ENOBUFS) return {LinkStatus::kWouldBlock, 0};
    if (err == ECONNREFUSED) return {LinkStatus::kRefused, 0};
    if (err == EMSGSIZE) return {LinkStatus::kTooLarge, 0};
    return {LinkStatus::kError, 0};
  }
  ++stats_.send_dropped;
  return {LinkStatus::kError, 0};
}

bool UdpPort::set_receive_buffer(std::size_t bytes, std::string& error) {
  const int v = bytes > 0x7fffffff ? 0x7fffffff : static_cast<int>(bytes);
  if (::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &v, sizeof v) != 0) {
    error = "udp: setsockopt SO_RCVBUF " + std::to_string(bytes) + ": " + errno_text(errno);
    return false;
  }
  return true;
}

}  // namespace vigil::hal
