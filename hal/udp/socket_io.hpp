#pragma once
// Socket helpers shared by UdpLink and UdpPort (internal to hal/udp): conversions between
// UdpEndpoint and the BSD socket address, and one non-blocking datagram receive.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "hal/udp/endpoint.hpp"

namespace vigil::hal::detail {

inline sockaddr_in to_sockaddr(const UdpEndpoint& e) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(e.port);
  std::memcpy(&a.sin_addr.s_addr, e.address.data(), 4);
  return a;
}

inline UdpEndpoint from_sockaddr(const sockaddr_in& a) {
  UdpEndpoint e;
  std::memcpy(e.address.data(), &a.sin_addr.s_addr, 4);
  e.port = ntohs(a.sin_port);
  return e;
}

// One recvmsg(MSG_DONTWAIT | MSG_TRUNC), EINTR retried: the datagram's real length (larger than
// buffer when it did not fit; `truncated` then set), or -errno (-EAGAIN: nothing waiting).
// `from` (may be null) gets the source. SO_RXQ_OVFL's cumulative kernel drop count, when the
// kernel attaches it, updates `overflows` (wrapping at 2^32 like the kernel's). O(size), no heap.
inline long receive_datagram(int fd, std::span<std::byte> buffer, sockaddr_in* from,
                             std::uint64_t& overflows, bool& truncated) {
  alignas(cmsghdr) unsigned char control[CMSG_SPACE(sizeof(std::uint32_t))];
  for (int attempt = 0; attempt < 3; ++attempt) {
    iovec iov{buffer.data(), buffer.size()};
    msghdr msg{};
    msg.msg_name = from;
    msg.msg_namelen = from != nullptr ? sizeof *from : 0;
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd, &msg, MSG_DONTWAIT | MSG_TRUNC);
    if (n < 0) {
      if (errno == EINTR) continue;
      return -errno;
    }
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t total = 0;
        std::memcpy(&total, CMSG_DATA(c), sizeof total);
        overflows += static_cast<std::uint32_t>(total - static_cast<std::uint32_t>(overflows));
      }
    }
    truncated = static_cast<std::size_t>(n) > buffer.size() || (msg.msg_flags & MSG_TRUNC) != 0;
    return static_cast<long>(n);
  }
  return -EINTR;
}

}  // namespace vigil::hal::detail
