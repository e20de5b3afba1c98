// UdpLink on loopback (127.0.0.1) against the kernel's UDP: two links talk, maximum-size
// datagrams pass byte-exact, oversize is rejected before the kernel, truncation is detected,
// ICMP port-unreachable becomes kRefused, a third socket's datagrams are not delivered, and
// receive-buffer overflow is counted. Every wait is bounded by poll() with a generous timeout;
// nothing asserts on timing.
#include <gtest/gtest.h>

#include <cstring>

#include "tests/hal/udp/udp_test_util.hpp"

namespace vigil::hal::test {
namespace {

constexpr int kWaitMs = 2000;

TEST(UdpLink, TwoLinksTalkBothWays) {
  std::string error;
  LinkPair p = connected_pair(1400, error);
  ASSERT_TRUE(p.a && p.b) << error;
  EXPECT_NE(p.a->local_port(), 0);
  EXPECT_EQ(p.a->peer().port, p.b->local_port());
  const auto ping = pattern(100, 1);
  const auto pong = pattern(1400, 2);
  EXPECT_EQ(p.a->send(ping).status, LinkStatus::kOk);
  std::vector<std::byte> buf(2000);
  ASSERT_TRUE(wait_readable(p.b->native_handle(), kWaitMs));
  LinkResult r = p.b->receive(buf);
  ASSERT_EQ(r.status, LinkStatus::kOk) << p.b->last_error();
  ASSERT_EQ(r.size, ping.size());
  EXPECT_EQ(std::memcmp(buf.data(), ping.data(), ping.size()), 0);

  EXPECT_EQ(p.b->send(pong).status, LinkStatus::kOk);
  ASSERT_TRUE(wait_readable(p.a->native_handle(), kWaitMs));
  r = p.a->receive(buf);
  ASSERT_EQ(r.status, LinkStatus::kOk);
  ASSERT_EQ(r.size, pong.size());
  EXPECT_EQ(std::memcmp(buf.data(), pong.data(), pong.size()), 0);

  EXPECT_EQ(p.a->receive(buf).status, LinkStatus::kWouldBlock);  // nothing more: not an error
  EXPECT_EQ(p.a->stats().sent, 1u);
  EXPECT_EQ(p.a->stats().received, 1u);
  EXPECT_EQ(p.a->stats().receive_errors, 0u);
  EXPECT_EQ(p.b->stats().sent, 1u);
  EXPECT_EQ(p.b->stats().received, 1u);
}

TEST(UdpLink, EmptyDatagramIsADatagram) {
  std::string error;
  LinkPair p = connected_pair(100, error);
  ASSERT_TRUE(p.a && p.b) << error;
  EXPECT_EQ(p.a->send({}).status, LinkStatus::kOk);
  std::vector<std::byte> buf(10);
  ASSERT_TRUE(wait_readable(p.b->native_handle(), kWaitMs));
  const LinkResult r = p.b->receive(buf);
  EXPECT_EQ(r.status, LinkStatus::kOk);
  EXPECT_EQ(r.size, 0u);
}

TEST(UdpLink, MaximumSizeDatagramsPassByteExact) {
  std::string error;
  LinkPair p = connected_pair(UdpLink::kMaxUdpPayload, error);
  ASSERT_TRUE(p.a && p.b) << error;
  std::vector<std::byte> buf(UdpLink::kMaxUdpPayload);
  for (unsigned k = 0; k < 3; ++k) {
    const auto d = pattern(UdpLink::kMaxUdpPayload, k);
    const LinkResult s = p.a->send(d);
    ASSERT_EQ(s.status, LinkStatus::kOk) << p.a->last_error();
    EXPECT_EQ(s.size, d.size());
    ASSERT_TRUE(wait_readable(p.b->native_handle(), kWaitMs));
    const LinkResult r = p.b->receive(buf);
    ASSERT_EQ(r.status, LinkStatus::kOk) << p.b->last_error();
    ASSERT_EQ(r.size, d.size());
    EXPECT_EQ(std::memcmp(buf.data(), d.data(), d.size()), 0);
  }
}

TEST(UdpLink, OversizeIsRejectedAndNothingIsSent) {
  std::string error;
  LinkPair p = connected_pair(1000, error);
  ASSERT_TRUE(p.a && p.b) << error;
  const auto big = pattern(1001, 3);
  const LinkResult s = p.a->send(big);
  EXPECT_EQ(s.status, LinkStatus::kTooLarge);
  EXPECT_EQ(p.a->stats().send_dropped, 1u);
  EXPECT_EQ(p.a->stats().sent, 0u);
  EXPECT_NE(p.a->last_error().find("1001 bytes > max_datagram 1000"), std::string_view::npos)
      << p.a->last_error();
  // The kernel saw nothing: a following small datagram is the first to arrive.
  const auto small = pattern(10, 4);
  ASSERT_EQ(p.a->send(small).status, LinkStatus::kOk);
  std::vector<std::byte> buf(2000);
  ASSERT_TRUE(wait_readable(p.b->native_handle(), kWaitMs));
  const LinkResult r = p.b->receive(buf);
  ASSERT_EQ(r.status, LinkStatus::kOk);
  EXPECT_EQ(r.size, small.size());
  EXPECT_EQ(p.b->receive(buf).status, LinkStatus::kWouldBlock);
}

TEST(UdpLink, OpenRejectsBadSizesAndPorts) {
  std::string error;
  EXPECT_FALSE(UdpLink::open(loopback(0), loopback(5000), UdpLink::kMaxUdpPayload + 1, error));
  EXPECT_EQ(error, "udp: max_datagram 65508 out of range 1..65507");
  EXPECT_FALSE(UdpLink::open(loopback(0), loopback(5000), 0, error));
  EXPECT_EQ(error, "udp: max_datagram 0 out of range 1..65507");
  EXPECT_FALSE(UdpLink::open(loopback(0), loopback(0), 100, error));
  EXPECT_EQ(error, "udp: peer 127.0.0.1:0: port 0 (a peer needs a port 1..65535)");
}

TEST(UdpLink, BindErrorsNameTheEndpoint) {
  std::uint16_t port = 0;
  const int fd = bound_socket(port);
  ASSERT_GE(fd, 0);
  std::string error;
  EXPECT_FALSE(UdpLink::open(loopback(port), loopback(5000), 100, error));
  EXPECT_EQ(error, "udp: bind 127.0.0.1:" + std::to_string(port) + ": Address already in use");
  ::close(fd);
  // 192.0.2.1 (TEST-NET-1) is no address of this host.
  EXPECT_FALSE(UdpLink::open(UdpEndpoint{{192, 0, 2, 1}, 0}, loopback(5000), 100, error));
  EXPECT_EQ(error, "udp: bind 192.0.2.1:0: Cannot assign requested address");
}

TEST(UdpLink, TruncationIsDetectedAndCounted) {
  std::string error;
  LinkPair p = connected_pair(1000, error);
  ASSERT_TRUE(p.a && p.b) << error;
  const auto d = pattern(1000, 5);
  ASSERT_EQ(p.a->send(d).status, LinkStatus::kOk);
  std::vector<std::byte> small(100);
  ASSERT_TRUE(wait_readable(p.b->native_handle(), kWaitMs));
  const LinkResult r = p.b->receive(small);
  EXPECT_EQ(r.status, LinkStatus::kTooLarge);
  EXPECT_EQ(r.size, small.size());
  EXPECT_EQ(p.b->stats().receive_errors, 1u);
  EXPECT_EQ(p.b->stats().received, 0u);
  EXPECT_NE(p.b->last_error().find("1000-byte datagram truncated to 100 bytes"),
            std::string_view::npos)
      << p.b->last_error();
  // The truncated datagram is consumed; the next one is whole.
  ASSERT_EQ(p.a->send(std::span(d).first(50)).status, LinkStatus::kOk);
  ASSERT_TRUE(wait_readable(p.b->native_handle(), kWaitMs));
  const LinkResult r2 = p.b->receive(small);
  EXPECT_EQ(r2.status, LinkStatus::kOk);
  EXPECT_EQ(r2.size, 50u);
}

// Sends once to a closed port, then calls `next` until the ICMP error shows (bounded).
template <class Next>
LinkStatus refused_after_one_send(Next next, bool& first_send_ok) {
  const std::uint16_t closed = closed_port();
  std::string error;
  auto link = UdpLink::open(loopback(0), loopback(closed), 100, error);
  if (!link) return LinkStatus::kError;
  const auto d = pattern(20, 6);
  first_send_ok = link->send(d).status == LinkStatus::kOk;
  for (int i = 0; i < 100; ++i) {
    wait_readable(link->native_handle(), 20);  // the error makes the socket readable
    const LinkStatus s = next(*link, d);
    if (s != LinkStatus::kOk && s != LinkStatus::kWouldBlock) return s;
  }
  return LinkStatus::kOk;
}

TEST(UdpLink, RefusedShowsOnTheNextReceive) {
  bool first_ok = false;
  std::vector<std::byte> buf(100);
  UdpLink* seen = nullptr;
  const LinkStatus s = refused_after_one_send(
      [&](UdpLink& l, const std::vector<std::byte>&) {
        seen = &l;
        const LinkStatus st = l.receive(buf).status;
        if (st == LinkStatus::kRefused) {
          EXPECT_EQ(l.stats().receive_errors, 1u);
          EXPECT_NE(l.last_error().find("Connection refused"), std::string_view::npos);
        }
        return st;
      },
      first_ok);
  EXPECT_TRUE(first_ok);
  EXPECT_EQ(s, LinkStatus::kRefused);
  ASSERT_NE(seen, nullptr);
}

TEST(UdpLink, RefusedShowsOnTheNextSend) {
  bool first_ok = false;
  const LinkStatus s = refused_after_one_send(
      [&](UdpLink& l, const std::vector<std::byte>& d) {
        const LinkStatus st = l.send(d).status;
        if (st == LinkStatus::kRefused) {
          EXPECT_GE(l.stats().send_dropped, 1u);
        }
        return st;
      },
      first_ok);
  EXPECT_TRUE(first_ok);
  EXPECT_EQ(s, LinkStatus::kRefused);
}

TEST(UdpLink, DatagramsFromAThirdSocketAreNotDelivered) {
  std::string error;
  LinkPair p = connected_pair(1000, error);
  ASSERT_TRUE(p.a && p.b) << error;
  std::uint16_t intruder_port = 0;
  const int intruder = bound_socket(intruder_port);
  ASSERT_GE(intruder, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  to.sin_port = htons(p.a->local_port());
  const char evil[] = "masquerade";
  for (int i = 0; i < 5; ++i) {
    ASSERT_EQ(::sendto(intruder, evil, sizeof evil, 0, reinterpret_cast<sockaddr*>(&to), sizeof to),
              static_cast<ssize_t>(sizeof evil));
  }
  const auto good = pattern(64, 7);
  ASSERT_EQ(p.b->send(good).status, LinkStatus::kOk);
  std::vector<std::byte> buf(1000);
  ASSERT_TRUE(wait_readable(p.a->native_handle(), kWaitMs));
  const LinkResult r = p.a->receive(buf);
  ASSERT_EQ(r.status, LinkStatus::kOk);
  ASSERT_EQ(r.size, good.size());
  EXPECT_EQ(std::memcmp(buf.data(), good.data(), good.size()), 0);
  EXPECT_EQ(p.a->receive(buf).status, LinkStatus::kWouldBlock);
  EXPECT_EQ(p.a->stats().received, 1u);
  ::close(intruder);
}

TEST(UdpLink, SocketBufferSizesAreSettable) {
  std::string error;
  LinkPair p = connected_pair(1000, error);
  ASSERT_TRUE(p.a && p.b) << error;
  ASSERT_TRUE(p.a->set_receive_buffer(8192, error)) << error;
  const std::size_t small_rcv = p.a->receive_buffer();
  ASSERT_TRUE(p.a->set_receive_buffer(65536, error)) << error;
  const std::size_t large_rcv = p.a->receive_buffer();
  EXPECT_GE(small_rcv, 8192u);
  EXPECT_GE(large_rcv, 65536u);
  EXPECT_LT(small_rcv, large_rcv);
  ASSERT_TRUE(p.a->set_send_buffer(8192, error)) << error;
  const std::size_t small_snd = p.a->send_buffer();
  ASSERT_TRUE(p.a->set_send_buffer(65536, error)) << error;
  EXPECT_GE(small_snd, 8192u);
  EXPECT_LT(small_snd, p.a->send_buffer());
}

TEST(UdpLink, ReceiveBufferOverflowIsCounted) {
  std::string error;
  LinkPair p = connected_pair(1000, error);
  ASSERT_TRUE(p.a && p.b) << error;
  if (!p.b->counts_overflows()) GTEST_SKIP() << "no SO_RXQ_OVFL here (qemu-user)";
  ASSERT_TRUE(p.b->set_receive_buffer(4096, error)) << error;  // a few datagrams only
  const auto d = pattern(1000, 8);
  constexpr std::uint64_t kSent = 200;
  for (std::uint64_t i = 0; i < kSent; ++i)
    ASSERT_EQ(p.a->send(d).status, LinkStatus::kOk);
  std::vector<std::byte> buf(1000);
  auto drain = [&] {
    while (wait_readable(p.b->native_handle(), 200)) {
      ASSERT_EQ(p.b->receive(buf).status, LinkStatus::kOk);
    }
  };
  drain();
  // The kernel reports the drop count with each queued datagram, as it was when that datagram
  // was queued: drops after the last queued one show with the next. So one more, then drain.
  ASSERT_EQ(p.a->send(d).status, LinkStatus::kOk);
  drain();
  EXPECT_GT(p.b->receive_overflows(), 0u);
  EXPECT_GT(p.b->stats().received, 1u);
  EXPECT_EQ(p.b->stats().received + p.b->receive_overflows(), kSent + 1);
}

}  // namespace
}  // namespace vigil::hal::test
