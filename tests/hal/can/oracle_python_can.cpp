// Interop with python-can (Debian python3-can, interface 'slcan') playing the robot controller
// at the other end of a pty (slcan_peer.py: its own frames, E2E and CRC, written from
// CONTROLLER_LINK.md): its joint-state frames pass our checks and decode to its values; our
// speed-limit frames pass its checks; and python-can's candump reader reads our log of the
// exchange. Bounded: the peer gives up after 20 s, this side after 30 s.
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "hal/can/candump_log.hpp"
#include "hal/can/slcan_transport.hpp"
#include "shared/controller/gateway_end.hpp"
#include "tests/hal/can/can_test_util.hpp"

extern char** environ;

namespace vigil::hal {
namespace {

std::string run(const std::string& cmd) {
  std::string out;
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char b[256];
    while (std::fgets(b, sizeof b, p))
      out += b;
    ::pclose(p);
  }
  return out;
}

TEST(PythonCanOracle, ExchangesJointStateAndSpeedLimitsOverSlcan) {
  test::RawPty pty;
  ASSERT_TRUE(pty.ok());
  const std::string script = std::string(VIGIL_SOURCE_DIR) + "/tests/hal/can/slcan_peer.py";
  const std::string log_path = ::testing::TempDir() + "vigil_python_can.log";
  constexpr int kSamples = 50, kLimits = 50;
  const std::string samples = std::to_string(kSamples), limits = std::to_string(kLimits);
  const char* argv[] = {"/usr/bin/python3", script.c_str(), "peer", pty.slave_path.c_str(),
                        samples.c_str(),    limits.c_str(), nullptr};
  pid_t pid = 0;
  ASSERT_EQ(::posix_spawn(&pid, argv[0], nullptr, nullptr, const_cast<char**>(argv), environ), 0);

  std::string error;
  SlcanOptions o;
  o.configure_tty = false;  // pty master; the slave is raw (RawPty)
  auto link = SlcanTransport::from_fd(pty.take_master(), "slcan0", o, error);
  ASSERT_NE(link, nullptr) << error;
  auto log = CandumpLog::open(log_path, error);
  ASSERT_NE(log, nullptr) << error;
  LoggingTransport logged(*link, *log);

  ctl::GatewayTransmitter tx;
  ctl::GatewayReceiver rx({});
  int samples_ok = 0, status = -1, k = 0;
  std::uint64_t t_ns = 0;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < give_up) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      pid = 0;
      break;
    }
    // Speed limits from the peer's first frame on: what a tty receives before the peer opens it
    // is flushed by pyserial's open.
    if (rx.stats(ctl::MessageId::kJointStateA).frames > 0) {
      ASSERT_EQ(logged.send(tx.speed_limit({(k % 101) * 0.01, 1.0, ctl::LimitReason::kSeparation})),
                CanStatus::kOk);
      ++k;
    }
    ctl::CanFrame f;
    while (logged.receive(f, 5) == CanStatus::kOk) {
      t_ns += 1'000'000;  // receiver time: only the order matters here
      const ctl::GatewayRx r = rx.receive(f, t_ns);
      ASSERT_EQ(r.fault, ctl::E2EFault::kNone) << ctl::to_string(r.fault);
      if (r.kind == ctl::GatewayRx::Kind::kJointState) {
        for (std::size_t j = 0; j < ctl::kJoints; ++j) {
          ASSERT_NEAR(r.joint_state.q[j], 0.01 * samples_ok + 0.1 * static_cast<double>(j), 1e-4);
        }
        ++samples_ok;
      }
    }
  }
  if (pid != 0) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    FAIL() << "python-can peer did not finish in time";
  }
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "slcan_peer.py failed (its message is above)";
  EXPECT_EQ(samples_ok, kSamples);
  EXPECT_EQ(rx.rejected(), 0u);
  EXPECT_EQ(link->stats().receive_errors, 0u);
  // python-can's set-up and shut-down: C, S6, O (, O again, C at the end).
  EXPECT_GE(link->stats().peer_commands, 3u);

  log->flush();
  const std::string counts =
      run("/usr/bin/python3 '" + script + "' candump '" + log_path + "' 2>&1");
  const std::string want = "frames=" + std::to_string(k + 2 * kSamples) +
                           " 0x100=" + std::to_string(k) + " 0x180=" + samples +
                           " 0x181=" + samples + "\n";
  EXPECT_EQ(counts, want);
  std::remove(log_path.c_str());
}

}  // namespace
}  // namespace vigil::hal
