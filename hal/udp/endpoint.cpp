// Endpoint parsing: port by hand (digits only, so "+5", "0x10" and " 5" are errors), host by
// inet_pton (strict dotted quad: "1.2.3" is not silently 1.2.0.3) or getaddrinfo for
// "localhost" with AI_NUMERICSERV (no service lookup) and AF_INET.
#include "hal/udp/endpoint.hpp"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <cstring>

namespace vigil::hal {
namespace {

std::string quoted(std::string_view s) {
  std::string q = "'";
  q += s;
  q += '\'';
  return q;
}

bool resolve_localhost(std::array<std::uint8_t, 4>& out, std::string& reason) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  hints.ai_flags = AI_NUMERICSERV;
  addrinfo* res = nullptr;
  const int rc = ::getaddrinfo("localhost", "1", &hints, &res);
  if (rc != 0 || res == nullptr) {
    reason = std::string("cannot resolve 'localhost': ") + ::gai_strerror(rc);
    return false;
  }
  const auto* sin = reinterpret_cast<const sockaddr_in*>(res->ai_addr);
  std::memcpy(out.data(), &sin->sin_addr.s_addr, 4);
  ::freeaddrinfo(res);
  return true;
}

}  // namespace

std::string to_string(const UdpEndpoint& e) {
  std::string s;
  for (std::size_t i = 0; i < 4; ++i) {
    if (i > 0) s += '.';
    s += std::to_string(e.address[i]);
  }
  s += ':';
  s += std::to_string(e.port);
  return s;
}

std::optional<UdpEndpoint> parse_endpoint(std::string_view text, std::string_view what,
                                          PortRule rule, std::string& error) {
  auto fail = [&](const std::string& reason) -> std::optional<UdpEndpoint> {
    error = std::string(what) + " " + quoted(text) + ": " + reason;
    return std::nullopt;
  };
  const std::size_t colon = text.rfind(':');
  if (colon == std::string_view::npos) return fail("missing ':PORT' (expected HOST:PORT)");
  const std::string_view host = text.substr(0, colon);
  const std::string_view port = text.substr(colon + 1);
  if (host.empty()) return fail("missing host (expected HOST:PORT)");
  if (port.empty()) return fail("missing port (expected HOST:PORT)");

  const unsigned min_port = rule == PortRule::kPeer ? 1 : 0;
  const std::string range = std::to_string(min_port) + "..65535";
  unsigned long value = 0;
  for (const char c : port) {
    if (c < '0' || c > '9')
      return fail("bad port " + quoted(port) + ": expected a number " + range);
    if (value <= 65535) value = value * 10 + static_cast<unsigned long>(c - '0');
  }
  if (value < min_port || value > 65535) return fail("port out of range " + range);

  UdpEndpoint e;
  e.port = static_cast<std::uint16_t>(value);
  if (host == "localhost") {
    std::string reason;
    if (!resolve_localhost(e.address, reason)) return fail(reason);
    return e;
  }
  const std::string host_z(host);  // inet_pton needs a terminated string
  in_addr a{};
  if (::inet_pton(AF_INET, host_z.c_str(), &a) != 1) {
    return fail("bad host " + quoted(host) + ": expected a dotted IPv4 address or 'localhost'");
  }
  std::memcpy(e.address.data(), &a.s_addr, 4);
  return e;
}

}  // namespace vigil::hal
