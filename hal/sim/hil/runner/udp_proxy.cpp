// The per-camera UDP proxy with datagram faults (see udp_proxy.hpp).
#include "hal/sim/hil/runner/udp_proxy.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace vigil::hil {
namespace {

int bound_socket(std::uint16_t port, std::uint16_t& bound) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(port);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    throw std::runtime_error("bind 127.0.0.1:" + std::to_string(port) + ": " + why);
  }
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  bound = ntohs(a.sin_port);
  const int size = 1 << 20;
  setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &size, sizeof size);
  return fd;
}

}  // namespace

std::uint16_t free_udp_port() {
  std::uint16_t port = 0;
  const int fd = bound_socket(0, port);
  ::close(fd);
  return port;
}

UdpProxy::UdpProxy(std::uint16_t gateway_port, const DatagramFaults& faults, std::uint64_t seed)
    : faults_(faults), rng_(seed), buffer_(kMaxDatagram), held_data_(kQueue * kMaxDatagram) {
  camera_fd_ = bound_socket(0, camera_port_);
  std::uint16_t unused = 0;
  gateway_fd_ = bound_socket(0, unused);
  sockaddr_in gw{};
  gw.sin_family = AF_INET;
  gw.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  gw.sin_port = htons(gateway_port);
  if (::connect(gateway_fd_, reinterpret_cast<sockaddr*>(&gw), sizeof gw) != 0) {
    throw std::runtime_error(std::string("connect to the gateway: ") + std::strerror(errno));
  }
}

UdpProxy::~UdpProxy() {
  ::close(camera_fd_);
  ::close(gateway_fd_);
}

void UdpProxy::forward(const char* data, std::size_t n) {
  // ECONNREFUSED before the gateway listens: the datagram is lost, as on a network.
  (void)::send(gateway_fd_, data, n, 0);
}

std::uint64_t UdpProxy::next_due_ns() const {
  std::uint64_t due = ~std::uint64_t{0};
  for (const Held& h : held_) {
    if (h.used && h.due_ns < due) due = h.due_ns;
  }
  return due;
}

void UdpProxy::pump(std::uint64_t now_ns) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (;;) {
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n = ::recvfrom(camera_fd_, buffer_.data(), buffer_.size(), 0,
                                 reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) break;
    camera_addr_ = from;
    camera_known_ = true;
    ++stats_.from_camera;
    const auto size = static_cast<std::size_t>(n);
    if (faults_.drop > 0 && u(rng_) < faults_.drop) {
      ++stats_.dropped;
      continue;
    }
    if (faults_.corrupt > 0 && u(rng_) < faults_.corrupt && size > 0) {
      const std::size_t at = std::uniform_int_distribution<std::size_t>(0, size - 1)(rng_);
      buffer_[at] = static_cast<char>(buffer_[at] ^ (1 << (rng_() % 8)));
      ++stats_.corrupted;
    }
    if (faults_.delay > 0 && u(rng_) < faults_.delay) {
      Held* slot = nullptr;
      for (Held& h : held_) {
        if (!h.used) {
          slot = &h;
          break;
        }
      }
      if (slot != nullptr) {
        const auto index = static_cast<std::size_t>(slot - held_.data());
        std::memcpy(held_data_.data() + index * kMaxDatagram, buffer_.data(), size);
        *slot = {now_ns + static_cast<std::uint64_t>(faults_.delay_s * 1e9), size, true};
        ++stats_.delayed;
        continue;
      }
      ++stats_.queue_full;
    }
    forward(buffer_.data(), size);
    if (faults_.duplicate > 0 && u(rng_) < faults_.duplicate) {
      forward(buffer_.data(), size);
      ++stats_.duplicated;
    }
  }
  for (std::size_t i = 0; i < held_.size(); ++i) {
    if (held_[i].used && held_[i].due_ns <= now_ns) {
      forward(held_data_.data() + i * kMaxDatagram, held_[i].size);
      held_[i].used = false;
    }
  }
  for (;;) {
    const ssize_t n = ::recv(gateway_fd_, buffer_.data(), buffer_.size(), 0);
    if (n < 0) break;
    if (!camera_known_) continue;
    ::sendto(camera_fd_, buffer_.data(), static_cast<std::size_t>(n), 0,
             reinterpret_cast<const sockaddr*>(&camera_addr_), sizeof camera_addr_);
    ++stats_.to_camera;
  }
}

}  // namespace vigil::hil
