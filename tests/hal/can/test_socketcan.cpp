// SocketCanTransport: opening a real AF_CAN socket fails clearly on this kernel (naming the
// interface), and the frame path (struct can_frame over a message-preserving socket) carries
// standard, extended and remote frames; error frames, wrong-size messages, a closed peer and a
// full socket are detected and counted. The peer end reads and writes raw struct can_frame with
// linux/can.h, independently of our conversion.
#define VIGIL_DEFINE_ALLOC_COUNTER
#include "tests/support/alloc_counter.hpp"

#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <memory>

#include "hal/can/socketcan_transport.hpp"

namespace vigil::hal {
namespace {

struct Pair {
  std::unique_ptr<SocketCanTransport> t;
  int peer = -1;
  Pair() {
    int sv[2];
    EXPECT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv), 0);
    t = SocketCanTransport::from_fd(sv[0], "pair0");
    peer = sv[1];
  }
  ~Pair() {
    if (peer >= 0) ::close(peer);
  }
};

ctl::CanFrame frame(std::uint32_t id, std::uint8_t dlc, bool ext = false, bool rtr = false) {
  ctl::CanFrame f;
  f.id = id;
  f.dlc = dlc;
  f.extended = ext;
  f.remote = rtr;
  for (std::uint8_t i = 0; i < dlc && !rtr; ++i)
    f.data[i] = static_cast<std::uint8_t>(0xA0 + i);
  return f;
}

TEST(SocketCan, OpeningAnInterfaceFailsClearlyWithoutAfCan) {
  std::string error;
  auto t = SocketCanTransport::open("can0", error);
  if (t) GTEST_SKIP() << "this kernel has SocketCAN and a can0";
  EXPECT_NE(error.find("can0"), std::string::npos) << error;
  EXPECT_NE(error.find("socketcan"), std::string::npos) << error;
  std::string e2;
  EXPECT_EQ(SocketCanTransport::open("", e2), nullptr);
  EXPECT_NE(e2.find("interface name"), std::string::npos) << e2;
  std::string e3;
  EXPECT_EQ(SocketCanTransport::open("a_very_long_interface_name", e3), nullptr);
  EXPECT_NE(e3.find("a_very_long_interface_name"), std::string::npos) << e3;
}

TEST(SocketCan, SendsStructCanFrameAsLinuxDefinesIt) {
  Pair p;
  ASSERT_EQ(p.t->send(frame(0x123, 3)), CanStatus::kOk);
  ASSERT_EQ(p.t->send(frame(0x1ABCDEF0, 8, true)), CanStatus::kOk);
  ASSERT_EQ(p.t->send(frame(0x7FF, 2, false, true)), CanStatus::kOk);
  can_frame c{};
  ASSERT_EQ(::recv(p.peer, &c, sizeof c, 0), static_cast<ssize_t>(sizeof c));
  EXPECT_EQ(c.can_id, 0x123u);
  EXPECT_EQ(c.can_dlc, 3);
  EXPECT_EQ(c.data[2], 0xA2);
  ASSERT_EQ(::recv(p.peer, &c, sizeof c, 0), static_cast<ssize_t>(sizeof c));
  EXPECT_EQ(c.can_id, 0x1ABCDEF0u | CAN_EFF_FLAG);
  ASSERT_EQ(::recv(p.peer, &c, sizeof c, 0), static_cast<ssize_t>(sizeof c));
  EXPECT_EQ(c.can_id, 0x7FFu | CAN_RTR_FLAG);
  EXPECT_EQ(p.t->stats().sent, 3u);
}

TEST(SocketCan, ReceivesFramesAndSkipsErrorFramesAndGarbage) {
  Pair p;
  can_frame err{};
  err.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  err.can_dlc = 8;
  ASSERT_EQ(::send(p.peer, &err, sizeof err, 0), static_cast<ssize_t>(sizeof err));
  const char junk[5] = {1, 2, 3, 4, 5};
  ASSERT_EQ(::send(p.peer, junk, sizeof junk, 0), 5);
  canfd_frame fd{};
  fd.can_id = 0x100;
  fd.len = 12;
  ASSERT_EQ(::send(p.peer, &fd, sizeof fd, 0), static_cast<ssize_t>(sizeof fd));
  can_frame bad_dlc{};
  bad_dlc.can_id = 0x100;
  bad_dlc.can_dlc = 9;
  ASSERT_EQ(::send(p.peer, &bad_dlc, sizeof bad_dlc, 0), static_cast<ssize_t>(sizeof bad_dlc));
  can_frame good{};
  good.can_id = 0x18FF00AAu | CAN_EFF_FLAG;
  good.can_dlc = 2;
  good.data[0] = 0x11;
  good.data[1] = 0x22;
  good.data[5] = 0x99;  // beyond dlc: not delivered
  ASSERT_EQ(::send(p.peer, &good, sizeof good, 0), static_cast<ssize_t>(sizeof good));

  ctl::CanFrame f;
  ASSERT_EQ(p.t->receive(f, 1000), CanStatus::kOk);
  EXPECT_TRUE(f.extended);
  EXPECT_EQ(f.id, 0x18FF00AAu);
  EXPECT_EQ(f.dlc, 2);
  EXPECT_EQ(f.data[1], 0x22);
  EXPECT_EQ(f.data[5], 0);
  EXPECT_EQ(p.t->stats().bus_errors, 1u);
  EXPECT_EQ(p.t->stats().receive_errors, 3u);
  EXPECT_EQ(p.t->receive(f, 0), CanStatus::kWouldBlock);
}

TEST(SocketCan, RoundTripBetweenTwoTransports) {
  int sv[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv), 0);
  auto a = SocketCanTransport::from_fd(sv[0], "a");
  auto b = SocketCanTransport::from_fd(sv[1], "b");
  for (std::uint8_t dlc = 0; dlc <= 8; ++dlc) {
    for (const bool ext : {false, true}) {
      for (const bool rtr : {false, true}) {
        const ctl::CanFrame f = frame(ext ? 0x1234567u : 0x555u, dlc, ext, rtr);
        ASSERT_EQ(a->send(f), CanStatus::kOk);
        ctl::CanFrame g;
        ASSERT_EQ(b->receive(g, 1000), CanStatus::kOk);
        EXPECT_EQ(g, f);
      }
    }
  }
}

TEST(SocketCan, RejectsMalformedFramesAndReportsClosedPeerAndFullSocket) {
  Pair p;
  EXPECT_EQ(p.t->send(frame(0x800, 1)), CanStatus::kError);  // 12 bits on a standard id
  ctl::CanFrame nine = frame(0x100, 8);
  nine.dlc = 9;
  EXPECT_EQ(p.t->send(nine), CanStatus::kError);
  EXPECT_EQ(p.t->stats().send_dropped, 2u);
  int sent = 0;
  CanStatus s = CanStatus::kOk;
  while ((s = p.t->send(frame(0x100, 8))) == CanStatus::kOk && sent < 100000)
    ++sent;
  EXPECT_EQ(s, CanStatus::kWouldBlock) << sent;
  EXPECT_EQ(p.t->stats().send_dropped, 3u);
  ::close(p.peer);
  p.peer = -1;
  ctl::CanFrame f;
  EXPECT_EQ(p.t->receive(f, 0), CanStatus::kClosed);
  EXPECT_EQ(p.t->send(frame(0x100, 8)), CanStatus::kClosed);
}

TEST(SocketCan, SteadyStateAllocatesNothing) {
  int sv[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv), 0);
  auto a = SocketCanTransport::from_fd(sv[0], "a");
  auto b = SocketCanTransport::from_fd(sv[1], "b");
  test::AllocationScope scope;
  ctl::CanFrame g;
  for (int i = 0; i < 500; ++i) {
    ASSERT_EQ(a->send(frame(0x100, 8)), CanStatus::kOk);
    ASSERT_EQ(b->receive(g, 1000), CanStatus::kOk);
  }
  EXPECT_EQ(b->receive(g, 0), CanStatus::kWouldBlock);
  EXPECT_EQ(scope.count(), 0);
}

}  // namespace
}  // namespace vigil::hal
