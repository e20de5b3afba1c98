// The relayed SLCAN link between two ptys (see slcan_relay.hpp).
#include "hal/sim/hil/runner/slcan_relay.hpp"

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace vigil::hil {
namespace {

void open_pair(int& master, int& slave, std::string* name) {
  std::array<char, 256> path{};
  termios raw{};
  cfmakeraw(&raw);
  if (openpty(&master, &slave, path.data(), &raw, nullptr) != 0) {
    throw std::runtime_error(std::string("openpty: ") + std::strerror(errno));
  }
  fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
  fcntl(master, F_SETFD, FD_CLOEXEC);
  fcntl(slave, F_SETFD, FD_CLOEXEC);
  if (name != nullptr) *name = path.data();
}

}  // namespace

SlcanRelay::SlcanRelay() {
  open_pair(gw_master_, gw_slave_, nullptr);
  open_pair(robot_master_, robot_slave_, &robot_tty_);
  // The runner keeps both slaves open: a master whose slave is closed reads EIO, and the robot
  // simulator opens its tty by name only after it has started.
}

SlcanRelay::~SlcanRelay() {
  for (int fd : {gw_master_, gw_slave_, robot_master_, robot_slave_}) {
    if (fd >= 0) ::close(fd);
  }
}

void SlcanRelay::move(int from, int to, std::uint64_t& counter) {
  std::array<char, 4096> buf{};
  for (;;) {
    const ssize_t n = ::read(from, buf.data(), buf.size());
    if (n <= 0) return;  // EAGAIN: drained
    if (cut_) {
      stats_.discarded += static_cast<std::uint64_t>(n);
      continue;
    }
    const ssize_t w = ::write(to, buf.data(), static_cast<std::size_t>(n));
    const auto written = w > 0 ? static_cast<std::uint64_t>(w) : 0;
    counter += written;
    stats_.discarded += static_cast<std::uint64_t>(n) - written;
  }
}

void SlcanRelay::pump() {
  move(gw_master_, robot_master_, stats_.to_robot);
  move(robot_master_, gw_master_, stats_.to_gateway);
}

}  // namespace vigil::hil
