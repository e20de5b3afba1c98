#pragma once
// IPv4 UDP endpoints (address + port) and their parsing from configuration text "HOST:PORT".
// Parsing runs at start-up only (it may allocate and, for "localhost", reads /etc/hosts through
// getaddrinfo); the per-frame link code works on the parsed form. HOST is a dotted-quad IPv4
// address or the name "localhost": any other name would need DNS, which a camera network must
// not depend on (and which can block for seconds), so it is rejected with a message saying so.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace vigil::hal {

struct UdpEndpoint {
  std::array<std::uint8_t, 4> address{};  // a.b.c.d in that order (network order)
  std::uint16_t port = 0;                 // host order; 0 = ephemeral (local endpoints only)

  friend bool operator==(const UdpEndpoint&, const UdpEndpoint&) = default;
};

// "a.b.c.d:port". O(1).
std::string to_string(const UdpEndpoint& e);

// Which ports a parsed endpoint may carry.
enum class PortRule : std::uint8_t {
  kPeer,   // 1..65535: a peer must be reachable at a definite port
  kLocal,  // 0..65535: 0 lets the kernel pick an ephemeral port
};

// Parses "HOST:PORT" (see the file comment for HOST). `what` names the setting in messages. On
// failure returns nullopt and sets `error` to "<what> '<text>': <reason>", e.g.
//   gateway '127.0.0.1:99999': port out of range 1..65535
//   gateway '127.0.0.1': missing ':PORT' (expected HOST:PORT)
//   gateway 'gw.local:5000': bad host 'gw.local': expected a dotted IPv4 address or 'localhost'
// O(length of text); allocates (start-up only).
std::optional<UdpEndpoint> parse_endpoint(std::string_view text, std::string_view what,
                                          PortRule rule, std::string& error);

}  // namespace vigil::hal
