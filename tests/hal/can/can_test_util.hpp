#pragma once
// Test helpers for hal/can: a pty pair whose slave is in raw mode (so nothing is echoed or
// translated before a program opens it), kept open so that the master never reads EIO.
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <string>

namespace vigil::hal::test {

struct RawPty {
  int master = -1;
  int slave = -1;
  std::string slave_path;
  RawPty() {
    char name[128] = {};
    if (::openpty(&master, &slave, name, nullptr, nullptr) != 0) return;
    slave_path = name;
    termios t{};
    ::tcgetattr(slave, &t);
    ::cfmakeraw(&t);
    ::tcsetattr(slave, TCSANOW, &t);
  }
  ~RawPty() {
    if (master >= 0) ::close(master);
    if (slave >= 0) ::close(slave);
  }
  bool ok() const { return master >= 0 && slave >= 0; }
  // Hands the master fd over (to a transport that closes it).
  int take_master() {
    const int fd = master;
    master = -1;
    return fd;
  }
};

// Reads whatever arrives within about timeout_ms (poll), up to max bytes.
std::string read_some(int fd, int timeout_ms, std::size_t max = 4096);

}  // namespace vigil::hal::test
