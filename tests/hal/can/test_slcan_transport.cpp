// SlcanTransport over a pseudo-terminal: a real tty path (termios raw set-up on the slave), the
// set-up commands a Lawicel adapter expects (C, Sn, O) and C at the end, frames both ways as
// their exact text, replies (CR, BEL, z) counted, lines split across reads and several lines in
// one read reassembled, overlong and malformed lines counted and skipped, a hang-up reported.
#include <gtest/gtest.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <memory>
#include <string>

#include "hal/can/candump_log.hpp"
#include "hal/can/slcan_transport.hpp"
#include "tests/hal/can/can_test_util.hpp"
#include "tests/support/alloc_counter.hpp"

namespace vigil::hal {

std::string test::read_some(int fd, int timeout_ms, std::size_t max) {
  std::string out;
  pollfd p{fd, POLLIN, 0};
  while (out.size() < max && ::poll(&p, 1, timeout_ms) > 0) {
    char b[512];
    const ssize_t n = ::read(fd, b, sizeof b);
    if (n <= 0) break;
    out.append(b, static_cast<std::size_t>(n));
    timeout_ms = 50;  // then take what follows closely
  }
  return out;
}

namespace {

ctl::CanFrame frame(std::uint32_t id, std::uint8_t dlc) {
  ctl::CanFrame f;
  f.id = id;
  f.dlc = dlc;
  for (std::uint8_t i = 0; i < dlc; ++i)
    f.data[i] = static_cast<std::uint8_t>(0x10 * i + 1);
  return f;
}

void write_all(int fd, const std::string& s) {
  ASSERT_EQ(::write(fd, s.data(), s.size()), static_cast<ssize_t>(s.size()));
}

TEST(SlcanTransport, OpensATtyRawAndSendsTheSetUpCommands) {
  test::RawPty pty;
  ASSERT_TRUE(pty.ok());
  std::string error;
  SlcanOptions o;
  o.bitrate = 250000;
  auto t = SlcanTransport::open(pty.slave_path, o, error);
  ASSERT_NE(t, nullptr) << error;
  EXPECT_EQ(test::read_some(pty.master, 1000), "C\rS5\rO\r");
  termios tio{};
  ASSERT_EQ(::tcgetattr(t->fd(), &tio), 0);
  EXPECT_EQ(tio.c_lflag & (ECHO | ICANON), 0u);
  EXPECT_EQ(tio.c_iflag & (ICRNL | IXON), 0u);
  EXPECT_EQ(tio.c_oflag & OPOST, 0u);
  EXPECT_EQ(cfgetospeed(&tio), B115200);
  ASSERT_EQ(t->send(frame(0x100, 8)), CanStatus::kOk);
  EXPECT_EQ(test::read_some(pty.master, 1000), "t10080111213141516171\r");
  t.reset();
  EXPECT_EQ(test::read_some(pty.master, 1000), "C\r");
}

TEST(SlcanTransport, ErrorsNameThePathAndTheSetting) {
  std::string error;
  EXPECT_EQ(SlcanTransport::open("/dev/no_such_tty", {}, error), nullptr);
  EXPECT_NE(error.find("/dev/no_such_tty"), std::string::npos) << error;
  test::RawPty pty;
  SlcanOptions o;
  o.bitrate = 300000;
  EXPECT_EQ(SlcanTransport::open(pty.slave_path, o, error), nullptr);
  EXPECT_NE(error.find("bit rate 300000"), std::string::npos) << error;
  o = {};
  o.tty_baud = 12345;
  EXPECT_EQ(SlcanTransport::open(pty.slave_path, o, error), nullptr);
  EXPECT_NE(error.find("baud 12345"), std::string::npos) << error;
}

TEST(SlcanTransport, ReceivesFramesRepliesAndSkipsGarbage) {
  test::RawPty pty;
  std::string error;
  SlcanOptions o;
  o.send_setup = false;
  auto t = SlcanTransport::open(pty.slave_path, o, error);
  ASSERT_NE(t, nullptr) << error;
  // Replies, another host's commands, garbage, an overlong line, then frames, one of them split
  // across two writes and one with an adapter timestamp.
  write_all(pty.master, "\r\az\rO\rS6\rtXYZ8\rt1234567890123456789012345678901234567\rt10");
  ctl::CanFrame f;
  EXPECT_EQ(t->receive(f, 0), CanStatus::kWouldBlock);
  write_all(pty.master, "02ABCD\rT1234567F1EE\r\nt0001551A2B\r");
  ASSERT_EQ(t->receive(f, 1000), CanStatus::kOk);
  EXPECT_EQ(f.id, 0x100u);
  EXPECT_EQ(f.dlc, 2);
  EXPECT_EQ(f.data[0], 0xAB);
  ASSERT_EQ(t->receive(f, 1000), CanStatus::kOk);
  EXPECT_TRUE(f.extended);
  EXPECT_EQ(f.id, 0x1234567Fu);
  EXPECT_EQ(f.data[0], 0xEE);
  ASSERT_EQ(t->receive(f, 1000), CanStatus::kOk);
  EXPECT_EQ(f.id, 0x000u);
  EXPECT_EQ(f.data[0], 0x55);
  EXPECT_EQ(t->receive(f, 0), CanStatus::kWouldBlock);
  const CanStats& s = t->stats();
  EXPECT_EQ(s.received, 3u);
  EXPECT_EQ(s.acks, 2u);  // "\r" and "z\r"
  EXPECT_EQ(s.bus_errors, 1u);
  EXPECT_EQ(s.peer_commands, 2u);
  EXPECT_EQ(s.receive_errors, 2u);  // tXYZ8, the overlong line
}

TEST(SlcanTransport, TwoHostsOnOnePtyExchangeFrames) {
  test::RawPty pty;
  std::string error;
  auto a = SlcanTransport::open(pty.slave_path, {}, error);
  ASSERT_NE(a, nullptr) << error;
  SlcanOptions o;
  o.configure_tty = false;  // the master side of a pty
  auto b = SlcanTransport::from_fd(pty.take_master(), "ptmx", o, error);
  ASSERT_NE(b, nullptr) << error;
  for (int i = 0; i < 50; ++i) {
    ASSERT_EQ(a->send(frame(0x100 + static_cast<std::uint32_t>(i), 8)), CanStatus::kOk);
    ASSERT_EQ(b->send(frame(0x200 + static_cast<std::uint32_t>(i), 4)), CanStatus::kOk);
  }
  ctl::CanFrame f;
  for (int i = 0; i < 50; ++i) {
    ASSERT_EQ(b->receive(f, 1000), CanStatus::kOk) << i;
    EXPECT_EQ(f, frame(0x100 + static_cast<std::uint32_t>(i), 8));
    ASSERT_EQ(a->receive(f, 1000), CanStatus::kOk) << i;
    EXPECT_EQ(f, frame(0x200 + static_cast<std::uint32_t>(i), 4));
  }
  EXPECT_EQ(b->stats().peer_commands, 3u);  // a's C, S6, O
  EXPECT_EQ(a->stats().peer_commands, 3u);
}

TEST(SlcanTransport, SteadyStateAllocatesNothingEvenWhenLogged) {
  test::RawPty pty;
  std::string error;
  auto a = SlcanTransport::open(pty.slave_path, {}, error);
  ASSERT_NE(a, nullptr) << error;
  SlcanOptions o;
  o.configure_tty = false;
  auto b = SlcanTransport::from_fd(pty.take_master(), "ptmx", o, error);
  ASSERT_NE(b, nullptr) << error;
  auto log = CandumpLog::open(::testing::TempDir() + "vigil_slcan_alloc.log", error);
  ASSERT_NE(log, nullptr) << error;
  LoggingTransport logged(*b, *log);
  ctl::CanFrame f;
  ASSERT_EQ(a->send(frame(0x100, 8)), CanStatus::kOk);  // warm-up: stdio's buffer
  ASSERT_EQ(logged.receive(f, 1000), CanStatus::kOk);
  ::vigil::test::AllocationScope scope;
  for (int i = 0; i < 300; ++i) {
    ASSERT_EQ(a->send(frame(0x100, 8)), CanStatus::kOk);
    ASSERT_EQ(logged.receive(f, 1000), CanStatus::kOk);
    ASSERT_EQ(logged.send(frame(0x180, 8)), CanStatus::kOk);
    ASSERT_EQ(a->receive(f, 1000), CanStatus::kOk);
  }
  EXPECT_EQ(scope.count(), 0);
}

TEST(SlcanTransport, HangUpIsReported) {
  test::RawPty pty;
  std::string error;
  SlcanOptions o;
  o.configure_tty = false;
  o.send_setup = false;
  auto t = SlcanTransport::from_fd(pty.take_master(), "ptmx", o, error);
  ASSERT_NE(t, nullptr) << error;
  ::close(pty.slave);
  pty.slave = -1;
  ctl::CanFrame f;
  EXPECT_EQ(t->receive(f, 100), CanStatus::kClosed);
}

}  // namespace
}  // namespace vigil::hal
