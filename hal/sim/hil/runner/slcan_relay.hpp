#pragma once
// The controller link of a HIL run: two pseudo-terminals, one for vigil-gateway (adopted with
// --can-fd) and one for vigil-robot-sim (--slcan TTY), and the runner relaying the SLCAN bytes
// between their masters. Relaying in the runner lets it cut the link at a given time (bytes are
// then read and discarded in both directions, as a pulled cable) and count the traffic.
// Start-up allocates; pump() does not.
#include <cstdint>
#include <string>

namespace vigil::hil {

struct RelayStats {
  std::uint64_t to_robot = 0;    // bytes gateway -> robot
  std::uint64_t to_gateway = 0;  // bytes robot -> gateway
  std::uint64_t discarded = 0;   // bytes read while cut or not taken by the other side
};

class SlcanRelay {
 public:
  // Opens both pty pairs in raw mode. Throws std::runtime_error naming the call that failed.
  SlcanRelay();
  ~SlcanRelay();
  SlcanRelay(const SlcanRelay&) = delete;
  SlcanRelay& operator=(const SlcanRelay&) = delete;

  int gateway_fd() const { return gw_slave_; }  // inherited by vigil-gateway (--can-fd)
  const std::string& robot_tty() const { return robot_tty_; }  // vigil-robot-sim --slcan

  // Moves whatever is readable, without blocking. O(bytes).
  void pump();
  void cut() { cut_ = true; }
  bool is_cut() const { return cut_; }
  const RelayStats& stats() const { return stats_; }
  int gateway_master() const { return gw_master_; }
  int robot_master() const { return robot_master_; }

 private:
  void move(int from, int to, std::uint64_t& counter);
  int gw_master_ = -1, gw_slave_ = -1, robot_master_ = -1, robot_slave_ = -1;
  std::string robot_tty_;
  bool cut_ = false;
  RelayStats stats_;
};

}  // namespace vigil::hil
