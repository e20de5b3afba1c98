// Endpoint parsing: accepted forms and the exact messages for each kind of bad input.
#include <gtest/gtest.h>

#include <string>

#include "hal/udp/endpoint.hpp"

namespace vigil::hal {
namespace {

std::string error_of(const char* text, PortRule rule = PortRule::kPeer) {
  std::string error;
  const auto e = parse_endpoint(text, "gateway", rule, error);
  EXPECT_FALSE(e.has_value()) << text;
  return error;
}

TEST(Endpoint, ParsesDottedQuadAndPort) {
  std::string error;
  const auto e = parse_endpoint("192.168.10.2:5000", "gateway", PortRule::kPeer, error);
  ASSERT_TRUE(e) << error;
  EXPECT_EQ(e->address, (std::array<std::uint8_t, 4>{192, 168, 10, 2}));
  EXPECT_EQ(e->port, 5000);
  EXPECT_EQ(to_string(*e), "192.168.10.2:5000");
}

TEST(Endpoint, LocalhostResolvesToLoopback) {
  std::string error;
  const auto e = parse_endpoint("localhost:65535", "gateway", PortRule::kPeer, error);
  ASSERT_TRUE(e) << error;
  EXPECT_EQ(e->address[0], 127);  // /etc/hosts: 127.0.0.1 (any 127/8 is loopback)
  EXPECT_EQ(e->port, 65535);
}

TEST(Endpoint, LocalMayUseEphemeralPortZeroPeerMayNot) {
  std::string error;
  const auto e = parse_endpoint("0.0.0.0:0", "udp.local", PortRule::kLocal, error);
  ASSERT_TRUE(e) << error;
  EXPECT_EQ(e->port, 0);
  EXPECT_EQ(error_of("127.0.0.1:0"), "gateway '127.0.0.1:0': port out of range 1..65535");
}

TEST(Endpoint, PortOutOfRange) {
  EXPECT_EQ(error_of("127.0.0.1:99999"), "gateway '127.0.0.1:99999': port out of range 1..65535");
  EXPECT_EQ(error_of("127.0.0.1:65536"), "gateway '127.0.0.1:65536': port out of range 1..65535");
  EXPECT_EQ(error_of("127.0.0.1:123456789012345678901234567890"),
            "gateway '127.0.0.1:123456789012345678901234567890': port out of range 1..65535");
  EXPECT_EQ(error_of("127.0.0.1:70000", PortRule::kLocal),
            "gateway '127.0.0.1:70000': port out of range 0..65535");
}

TEST(Endpoint, MissingParts) {
  EXPECT_EQ(error_of("127.0.0.1"), "gateway '127.0.0.1': missing ':PORT' (expected HOST:PORT)");
  EXPECT_EQ(error_of(""), "gateway '': missing ':PORT' (expected HOST:PORT)");
  EXPECT_EQ(error_of(":5000"), "gateway ':5000': missing host (expected HOST:PORT)");
  EXPECT_EQ(error_of("127.0.0.1:"), "gateway '127.0.0.1:': missing port (expected HOST:PORT)");
}

TEST(Endpoint, BadPortCharacters) {
  EXPECT_EQ(error_of("127.0.0.1:http"),
            "gateway '127.0.0.1:http': bad port 'http': expected a number 1..65535");
  EXPECT_EQ(error_of("127.0.0.1:-1"),
            "gateway '127.0.0.1:-1': bad port '-1': expected a number 1..65535");
  EXPECT_NE(error_of("127.0.0.1:+5").find("bad port '+5'"), std::string::npos);
  EXPECT_NE(error_of("127.0.0.1: 5").find("bad port ' 5'"), std::string::npos);
  EXPECT_NE(error_of("127.0.0.1:0x10").find("bad port '0x10'"), std::string::npos);
}

TEST(Endpoint, BadHost) {
  EXPECT_EQ(error_of("gw.local:5000"),
            "gateway 'gw.local:5000': bad host 'gw.local': expected a dotted IPv4 address or "
            "'localhost'");
  // Shorthand forms inet_aton would accept are not addresses a configuration should contain.
  EXPECT_NE(error_of("1.2.3:5000").find("bad host '1.2.3'"), std::string::npos);
  EXPECT_NE(error_of("256.1.1.1:5000").find("bad host '256.1.1.1'"), std::string::npos);
  EXPECT_NE(error_of("::1:5000").find("bad host '::1'"), std::string::npos);
  EXPECT_NE(error_of("LOCALHOST:5000").find("bad host 'LOCALHOST'"), std::string::npos);
}

}  // namespace
}  // namespace vigil::hal
