#pragma once
// Helpers for the loopback tests of UdpLink: free ports, a connected pair, bounded waits.
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hal/udp/udp_link.hpp"

namespace vigil::hal::test {

inline UdpEndpoint loopback(std::uint16_t port) {
  return UdpEndpoint{{127, 0, 0, 1}, port};
}

// A plain UDP socket bound to 127.0.0.1:<ephemeral>; its port in `port`. -1 on failure.
inline int bound_socket(std::uint16_t& port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    if (fd >= 0) ::close(fd);
    return -1;
  }
  port = ntohs(a.sin_port);
  return fd;
}

// A loopback port nothing listens on (bound once, then closed).
inline std::uint16_t closed_port() {
  std::uint16_t port = 0;
  const int fd = bound_socket(port);
  if (fd >= 0) ::close(fd);
  return port;
}

struct LinkPair {
  std::unique_ptr<UdpLink> a, b;
};

// Two links on 127.0.0.1 connected to each other. Ports come from the kernel (bound then
// released), so a rare collision with another process is retried.
inline LinkPair connected_pair(std::size_t max_datagram, std::string& error) {
  for (int attempt = 0; attempt < 10; ++attempt) {
    std::uint16_t pa = 0, pb = 0;
    const int fa = bound_socket(pa);
    const int fb = bound_socket(pb);
    if (fa >= 0) ::close(fa);
    if (fb >= 0) ::close(fb);
    LinkPair p;
    p.a = UdpLink::open(loopback(pa), loopback(pb), max_datagram, error);
    if (!p.a) continue;
    p.b = UdpLink::open(loopback(pb), loopback(pa), max_datagram, error);
    if (p.b) return p;
  }
  return {};
}

// poll() for readability (a datagram or a pending error), at most timeout_ms. Bounds every wait
// of the tests; never a timing assertion.
inline bool wait_readable(int fd, int timeout_ms) {
  pollfd p{fd, POLLIN, 0};
  return ::poll(&p, 1, timeout_ms) > 0;
}

inline std::vector<std::byte> pattern(std::size_t n, unsigned seed) {
  std::vector<std::byte> v(n);
  for (std::size_t i = 0; i < n; ++i)
    v[i] = static_cast<std::byte>((i * 131 + seed * 7 + 1) & 0xff);
  return v;
}

}  // namespace vigil::hal::test
