// candump log lines exactly as `candump -l` writes them (examples from can-utils' documentation
// format), and LoggingTransport logging both directions with an injected clock.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>

#include "hal/can/candump_log.hpp"
#include "hal/can/socketcan_transport.hpp"
#include "hal/posix/manual_clock.hpp"

namespace vigil::hal {
namespace {

std::string line(std::uint64_t ns, const ctl::CanFrame& f, std::string_view iface = "can0") {
  char b[128];
  return std::string(b, candump_format(ns, iface, f, b));
}

TEST(Candump, LinesAsCandumpWritesThem) {
  ctl::CanFrame f;
  f.id = 0x123;
  f.dlc = 4;
  f.data = {0xDE, 0xAD, 0xBE, 0xEF};
  EXPECT_EQ(line(1436509053850870123ull, f), "(1436509053.850870) can0 123#DEADBEEF\n");
  f.extended = true;
  f.id = 0x1F334455;
  f.dlc = 1;
  EXPECT_EQ(line(5'000'001'000ull, f, "vcan1"), "(5.000001) vcan1 1F334455#DE\n");
  f.extended = false;
  f.remote = true;
  f.id = 0x7;
  EXPECT_EQ(line(0, f), "(0.000000) can0 007#R\n");
  f.remote = false;
  f.dlc = 0;
  EXPECT_EQ(line(0, f), "(0.000000) can0 007#\n");
}

TEST(Candump, LoggingTransportLogsBothDirections) {
  const std::string path = ::testing::TempDir() + "vigil_candump_test.log";
  std::string error;
  auto log = CandumpLog::open(path, error);
  ASSERT_NE(log, nullptr) << error;
  int sv[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv), 0);
  auto a = SocketCanTransport::from_fd(sv[0], "can0");
  auto b = SocketCanTransport::from_fd(sv[1], "can1");
  posix::ManualClock clock(1'700'000'000'000'000'000ull);
  LoggingTransport logged(*a, *log, &clock);
  ctl::CanFrame f;
  f.id = 0x100;
  f.dlc = 2;
  f.data = {1, 2};
  ASSERT_EQ(logged.send(f), CanStatus::kOk);
  clock.advance(10'000'000);
  f.id = 0x180;
  ASSERT_EQ(b->send(f), CanStatus::kOk);
  ctl::CanFrame g;
  ASSERT_EQ(logged.receive(g, 1000), CanStatus::kOk);
  EXPECT_EQ(logged.receive(g, 0), CanStatus::kWouldBlock);  // nothing logged for that
  log->flush();
  EXPECT_EQ(log->lines(), 2u);
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  EXPECT_EQ(s.str(),
            "(1700000000.000000) can0 100#0102\n"
            "(1700000000.010000) can0 180#0102\n");
  std::string e2;
  EXPECT_EQ(CandumpLog::open("/no/such/dir/x.log", e2), nullptr);
  EXPECT_NE(e2.find("/no/such/dir/x.log"), std::string::npos) << e2;
}

}  // namespace
}  // namespace vigil::hal
