// SocketCanTransport (see socketcan_transport.hpp). Error texts go into fixed buffers with
// snprintf and the GNU strerror_r: send and receive never touch the heap.
#include "hal/can/socketcan_transport.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace vigil::hal {
namespace {

std::string errno_text(int err) {
  char buf[128];
  return ::strerror_r(err, buf, sizeof buf);
}

can_frame to_linux(const ctl::CanFrame& f) {
  can_frame c{};
  c.can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0u) | (f.remote ? CAN_RTR_FLAG : 0u);
  c.can_dlc = f.dlc;
  std::memcpy(c.data, f.data.data(), 8);
  return c;
}

}  // namespace

std::unique_ptr<SocketCanTransport> SocketCanTransport::open(std::string_view iface,
                                                             std::string& error) {
  const std::string name(iface);
  const std::string where = "socketcan " + (name.empty() ? std::string("<empty>") : name) + ": ";
  if (name.empty() || name.size() >= IFNAMSIZ) {
    error = where + "interface name must be 1.." + std::to_string(IFNAMSIZ - 1) + " characters";
    return nullptr;
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const int err = errno;
    error = where + "socket(AF_CAN): " + errno_text(err) +
            (err == EAFNOSUPPORT ? " (kernel without SocketCAN? try modprobe can-raw)" : "");
    return nullptr;
  }
  auto fail = [&](const std::string& what) -> std::unique_ptr<SocketCanTransport> {
    const int err = errno;
    error = where + what + ": " + errno_text(err);
    ::close(fd);
    return nullptr;
  };
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, name.c_str(), name.size() + 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) != 0) return fail("no such interface (SIOCGIFINDEX)");
  const can_err_mask_t errors = CAN_ERR_MASK;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &errors, sizeof errors) != 0) {
    return fail("setsockopt(CAN_RAW_ERR_FILTER)");
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) return fail("bind");
  return std::unique_ptr<SocketCanTransport>(new SocketCanTransport(fd, name));
}

std::unique_ptr<SocketCanTransport> SocketCanTransport::from_fd(int fd, std::string_view name) {
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags | O_NONBLOCK);
  return std::unique_ptr<SocketCanTransport>(new SocketCanTransport(fd, name));
}

SocketCanTransport::SocketCanTransport(int fd, std::string_view name) : fd_(fd) {
  name_len_ = std::min(name.size(), sizeof name_ - 1);
  std::memcpy(name_, name.data(), name_len_);
}

SocketCanTransport::~SocketCanTransport() {
  if (fd_ >= 0) ::close(fd_);
}

void SocketCanTransport::set_error(const char* op, int err) {
  char buf[96];
  const char* text = ::strerror_r(err, buf, sizeof buf);
  const int n = std::snprintf(error_, sizeof error_, "socketcan %.*s: %s: %s",
                              static_cast<int>(name_len_), name_, op, text);
  error_len_ = n < 0 ? 0 : std::min(static_cast<std::size_t>(n), sizeof error_ - 1);
}

CanStatus SocketCanTransport::send(const ctl::CanFrame& f) {
  if (!ctl::well_formed(f)) {
    ++stats_.send_dropped;
    set_error("send", EINVAL);
    return CanStatus::kError;
  }
  const can_frame c = to_linux(f);
  const ssize_t n = ::send(fd_, &c, sizeof c, MSG_DONTWAIT | MSG_NOSIGNAL);
  if (n == static_cast<ssize_t>(sizeof c)) {
    ++stats_.sent;
    return CanStatus::kOk;
  }
  ++stats_.send_dropped;
  if (n < 0 && (errno == EAGAIN || errno == ENOBUFS)) return CanStatus::kWouldBlock;
  if (n < 0 && (errno == EPIPE || errno == ECONNRESET)) {
    set_error("send", errno);
    return CanStatus::kClosed;
  }
  set_error("send", n < 0 ? errno : EIO);
  return CanStatus::kError;
}

CanStatus SocketCanTransport::receive(ctl::CanFrame& f, int timeout_ms) {
  for (bool waited = false;;) {
    // canfd_frame is the largest thing a CAN_RAW socket delivers: anything else is detected
    // by its size (MSG_TRUNC reports the real length).
    canfd_frame buf{};
    const ssize_t n = ::recv(fd_, &buf, sizeof buf, MSG_DONTWAIT | MSG_TRUNC);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN) {
        set_error("recv", errno);
        return errno == ECONNRESET ? CanStatus::kClosed : CanStatus::kError;
      }
      if (waited || timeout_ms <= 0) return CanStatus::kWouldBlock;
      pollfd p{fd_, POLLIN, 0};
      const int r = ::poll(&p, 1, timeout_ms);
      if (r < 0 && errno != EINTR) {
        set_error("poll", errno);
        return CanStatus::kError;
      }
      waited = true;  // one wait per call (a signal shortens it: the caller's loop goes on)
      continue;
    }
    if (n == 0) return CanStatus::kClosed;  // SOCK_SEQPACKET peer closed
    if (n != static_cast<ssize_t>(sizeof(can_frame))) {
      ++stats_.receive_errors;  // CAN FD or garbage
      continue;
    }
    can_frame c;
    std::memcpy(&c, &buf, sizeof c);
    if (c.can_id & CAN_ERR_FLAG) {
      ++stats_.bus_errors;
      continue;
    }
    ctl::CanFrame out;
    out.extended = (c.can_id & CAN_EFF_FLAG) != 0;
    out.remote = (c.can_id & CAN_RTR_FLAG) != 0;
    out.id = c.can_id & (out.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    out.dlc = c.can_dlc;
    if (out.dlc > ctl::kMaxDlc) {
      ++stats_.receive_errors;
      continue;
    }
    if (!out.remote) std::memcpy(out.data.data(), c.data, out.dlc);  // bytes past dlc stay 0
    f = out;
    ++stats_.received;
    return CanStatus::kOk;
  }
}

}  // namespace vigil::hal
