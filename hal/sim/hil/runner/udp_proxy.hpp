#pragma once
// A camera's network link in a HIL run: a UDP proxy on loopback between vigil-cam and
// vigil-gateway, where the runner injects datagram faults. The camera sends to camera_port();
// the proxy forwards from its own gateway-side socket (the address the gateway pins the camera
// to) and sends the gateway's answers back to the camera's address (learned from its first
// datagram). Camera -> gateway datagrams are dropped, corrupted (one byte flipped), duplicated
// or delayed with the configured rates, drawn from a seeded generator. The gateway -> camera
// direction is relayed untouched. Start-up allocates; pump() does not (the delay queue is fixed).
#include <netinet/in.h>

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "hal/sim/hil/runner/faults.hpp"

namespace vigil::hil {

struct ProxyStats {
  std::uint64_t from_camera = 0;
  std::uint64_t to_camera = 0;
  std::uint64_t dropped = 0;
  std::uint64_t corrupted = 0;
  std::uint64_t duplicated = 0;
  std::uint64_t delayed = 0;
  std::uint64_t queue_full = 0;  // delay wanted but the queue was full: sent at once
};

class UdpProxy {
 public:
  // Binds two loopback sockets on free ports. Throws std::runtime_error naming the call.
  UdpProxy(std::uint16_t gateway_port, const DatagramFaults& faults, std::uint64_t seed);
  ~UdpProxy();
  UdpProxy(const UdpProxy&) = delete;
  UdpProxy& operator=(const UdpProxy&) = delete;

  std::uint16_t camera_port() const { return camera_port_; }
  int camera_fd() const { return camera_fd_; }
  int gateway_fd() const { return gateway_fd_; }
  // Relays what is readable and sends delayed datagrams that are due at now_ns
  // (CLOCK_MONOTONIC). Non-blocking, O(datagrams).
  void pump(std::uint64_t now_ns);
  const ProxyStats& stats() const { return stats_; }
  // The due time of the earliest held (delayed) datagram, ~0 when none is held: a lockstep
  // runner steps time there too. O(queue).
  std::uint64_t next_due_ns() const;

 private:
  static constexpr std::size_t kMaxDatagram = 65536;
  static constexpr std::size_t kQueue = 64;
  struct Held {
    std::uint64_t due_ns = 0;
    std::size_t size = 0;
    bool used = false;
  };
  void forward(const char* data, std::size_t n);

  int camera_fd_ = -1;
  int gateway_fd_ = -1;
  std::uint16_t camera_port_ = 0;
  sockaddr_in camera_addr_{};
  bool camera_known_ = false;
  DatagramFaults faults_;
  std::mt19937_64 rng_;
  std::vector<char> buffer_;
  std::array<Held, kQueue> held_{};
  std::vector<char> held_data_;  // kQueue * kMaxDatagram
  ProxyStats stats_;
};

// A free UDP port on 127.0.0.1 at the time of the call (bound and released).
std::uint16_t free_udp_port();

}  // namespace vigil::hil
