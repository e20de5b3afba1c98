#pragma once
// Conversions between UdpEndpoint and the BSD socket address (internal to hal/udp).
#include <arpa/inet.h>
#include <netinet/in.h>

#include <cstring>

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

}  // namespace vigil::hal::detail
