// UdpPort on loopback: several senders reach one port and each datagram names its source;
// replies go back to that source; oversize and truncation are detected; binding a taken port
// fails naming it. Waits are bounded by poll(); nothing asserts on timing.
#include "hal/udp/udp_port.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "tests/hal/udp/udp_test_util.hpp"

namespace vigil::hal::test {
namespace {

constexpr int kWaitMs = 2000;

UdpEndpoint loopback(std::uint16_t port) {
  return {{127, 0, 0, 1}, port};
}

TEST(UdpPort, ManySendersOnePortEachNamed) {
  std::string error;
  auto port = UdpPort::open(loopback(0), 1400, error);
  ASSERT_TRUE(port) << error;
  auto a = UdpLink::open(loopback(0), loopback(port->local_port()), 1400, error);
  auto b = UdpLink::open(loopback(0), loopback(port->local_port()), 1400, error);
  ASSERT_TRUE(a && b) << error;
  ASSERT_EQ(a->send(pattern(10, 1)).status, LinkStatus::kOk);
  ASSERT_EQ(b->send(pattern(20, 2)).status, LinkStatus::kOk);
  std::vector<std::byte> buf(2000);
  int seen = 0;
  for (int i = 0; i < 2; ++i) {
    ASSERT_TRUE(wait_readable(port->native_handle(), kWaitMs));
    UdpEndpoint from;
    const LinkResult r = port->receive_from(buf, from);
    ASSERT_EQ(r.status, LinkStatus::kOk);
    if (from.port == a->local_port()) {
      EXPECT_EQ(r.size, 10u);
      seen |= 1;
    } else {
      EXPECT_EQ(from.port, b->local_port());
      EXPECT_EQ(r.size, 20u);
      seen |= 2;
    }
    EXPECT_EQ(from.address, (std::array<std::uint8_t, 4>{127, 0, 0, 1}));
  }
  EXPECT_EQ(seen, 3);
  // The reply reaches the sender that was named.
  ASSERT_EQ(port->send_to(pattern(30, 3), loopback(b->local_port())).status, LinkStatus::kOk);
  ASSERT_TRUE(wait_readable(b->native_handle(), kWaitMs));
  const LinkResult r = b->receive(buf);
  ASSERT_EQ(r.status, LinkStatus::kOk);
  EXPECT_EQ(r.size, 30u);
  EXPECT_EQ(std::memcmp(buf.data(), pattern(30, 3).data(), 30), 0);
  UdpEndpoint from;
  EXPECT_EQ(port->receive_from(buf, from).status, LinkStatus::kWouldBlock);
  EXPECT_EQ(port->stats().received, 2u);
  EXPECT_EQ(port->stats().sent, 1u);
}

TEST(UdpPort, OversizeAndTruncation) {
  std::string error;
  auto port = UdpPort::open(loopback(0), 100, error);
  ASSERT_TRUE(port) << error;
  auto a = UdpLink::open(loopback(0), loopback(port->local_port()), 1400, error);
  ASSERT_TRUE(a) << error;
  EXPECT_EQ(port->send_to(pattern(101, 1), loopback(a->local_port())).status,
            LinkStatus::kTooLarge);
  ASSERT_EQ(a->send(pattern(300, 1)).status, LinkStatus::kOk);
  ASSERT_TRUE(wait_readable(port->native_handle(), kWaitMs));
  std::vector<std::byte> small(100);
  UdpEndpoint from;
  EXPECT_EQ(port->receive_from(small, from).status, LinkStatus::kTooLarge);
  EXPECT_EQ(port->stats().receive_errors, 1u);
}

TEST(UdpPort, TakenPortFailsNamingIt) {
  std::string error;
  auto first = UdpPort::open(loopback(0), 100, error);
  ASSERT_TRUE(first) << error;
  auto second = UdpPort::open(loopback(first->local_port()), 100, error);
  EXPECT_FALSE(second);
  EXPECT_NE(error.find("bind 127.0.0.1:" + std::to_string(first->local_port())), std::string::npos)
      << error;
  EXPECT_FALSE(UdpPort::open(loopback(0), 0, error));
  EXPECT_NE(error.find("max_datagram"), std::string::npos);
}

}  // namespace
}  // namespace vigil::hal::test
