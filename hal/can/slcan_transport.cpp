// SlcanTransport (see slcan_transport.hpp).
#include "hal/can/slcan_transport.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <utility>

namespace vigil::hal {
namespace {

std::string errno_text(int err) {
  char buf[128];
  return ::strerror_r(err, buf, sizeof buf);
}

bool baud_constant(int baud, speed_t& out) {
  constexpr std::array<std::pair<int, speed_t>, 14> kBauds{{{9600, B9600},
                                                            {19200, B19200},
                                                            {38400, B38400},
                                                            {57600, B57600},
                                                            {115200, B115200},
                                                            {230400, B230400},
                                                            {460800, B460800},
                                                            {500000, B500000},
                                                            {576000, B576000},
                                                            {921600, B921600},
                                                            {1000000, B1000000},
                                                            {1500000, B1500000},
                                                            {2000000, B2000000},
                                                            {3000000, B3000000}}};
  for (const auto& [b, c] : kBauds) {
    if (b == baud) {
      out = c;
      return true;
    }
  }
  return false;
}

}  // namespace

std::unique_ptr<SlcanTransport> SlcanTransport::open(const std::string& path,
                                                     const SlcanOptions& options,
                                                     std::string& error) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    error = "slcan " + path + ": open: " + errno_text(errno);
    return nullptr;
  }
  return from_fd(fd, path, options, error);
}

std::unique_ptr<SlcanTransport> SlcanTransport::from_fd(int fd, std::string_view name,
                                                        const SlcanOptions& options,
                                                        std::string& error) {
  auto t = std::unique_ptr<SlcanTransport>(new SlcanTransport(fd, name, options));
  if (!t->setup(error)) return nullptr;  // the destructor closes fd
  return t;
}

SlcanTransport::SlcanTransport(int fd, std::string_view name, const SlcanOptions& options)
    : fd_(fd), options_(options) {
  name_len_ = std::min(name.size(), sizeof name_ - 1);
  std::memcpy(name_, name.data(), name_len_);
}

SlcanTransport::~SlcanTransport() {
  if (fd_ < 0) return;
  if (options_.send_setup) {
    queue("C\r");  // best effort: the channel goes off the bus
  }
  ::close(fd_);
}

bool SlcanTransport::setup(std::string& error) {
  const std::string where = "slcan " + std::string(name()) + ": ";
  const std::optional<char> code = slcan_bitrate_code(options_.bitrate);
  if (!code) {
    error = where + "bit rate " + std::to_string(options_.bitrate) +
            " not supported (10000, 20000, 50000, 100000, 125000, 250000, 500000, 800000, "
            "1000000)";
    return false;
  }
  speed_t speed{};
  if (!baud_constant(options_.tty_baud, speed)) {
    error = where + "tty baud " + std::to_string(options_.tty_baud) + " not supported";
    return false;
  }
  is_tty_ = ::isatty(fd_) == 1;
  const int flags = ::fcntl(fd_, F_GETFL);
  if (flags < 0 || ::fcntl(fd_, F_SETFL, flags | O_NONBLOCK) != 0) {
    error = where + "fcntl: " + errno_text(errno);
    return false;
  }
  if (options_.configure_tty && is_tty_) {
    termios tio{};
    if (::tcgetattr(fd_, &tio) != 0) {
      error = where + "tcgetattr: " + errno_text(errno);
      return false;
    }
    ::cfmakeraw(&tio);
    tio.c_cflag |= CLOCAL | CREAD;
    tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | CRTSCTS);
    tio.c_cc[VMIN] = 0;
    tio.c_cc[VTIME] = 0;
    if (::cfsetispeed(&tio, speed) != 0 || ::cfsetospeed(&tio, speed) != 0 ||
        ::tcsetattr(fd_, TCSANOW, &tio) != 0) {
      error = where + "tcsetattr: " + errno_text(errno);
      return false;
    }
    ::tcflush(fd_, TCIOFLUSH);  // stale bytes from before we owned the line
  }
  if (options_.send_setup) {
    const char bitrate[] = {'S', *code, '\r', '\0'};
    if (!queue("C\r") || !queue(bitrate) || !queue("O\r")) {
      error = where + "writing the set-up commands: " + std::string(last_error());
      return false;
    }
  }
  return true;
}

void SlcanTransport::set_error(const char* op, int err) {
  last_errno_ = err;
  char buf[96];
  const char* text = ::strerror_r(err, buf, sizeof buf);
  const int n = std::snprintf(error_, sizeof error_, "slcan %.*s: %s: %s",
                              static_cast<int>(name_len_), name_, op, text);
  error_len_ = n < 0 ? 0 : std::min(static_cast<std::size_t>(n), sizeof error_ - 1);
}

bool SlcanTransport::flush() {
  std::size_t done = 0;
  while (done < tx_len_) {
    const ssize_t n = ::write(fd_, tx_ + done, tx_len_ - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno == EAGAIN) break;
    set_error("write", n < 0 ? errno : EIO);
    std::memmove(tx_, tx_ + done, tx_len_ - done);
    tx_len_ -= done;
    return false;
  }
  std::memmove(tx_, tx_ + done, tx_len_ - done);
  tx_len_ -= done;
  return true;
}

bool SlcanTransport::queue(std::string_view text) {
  if (!flush()) return false;
  if (tx_len_ + text.size() > sizeof tx_) {
    set_error("write", EAGAIN);
    return false;
  }
  std::memcpy(tx_ + tx_len_, text.data(), text.size());
  tx_len_ += text.size();
  return flush();
}

CanStatus SlcanTransport::send(const ctl::CanFrame& f) {
  char line[kSlcanMaxLine];
  const std::size_t n = slcan_format(f, line);
  if (n == 0) {
    ++stats_.send_dropped;
    set_error("send", EINVAL);
    return CanStatus::kError;
  }
  if (!flush()) {
    ++stats_.send_dropped;
    return last_errno_ == EIO ? CanStatus::kClosed : CanStatus::kError;
  }
  if (tx_len_ + n > sizeof tx_) {
    ++stats_.send_dropped;
    return CanStatus::kWouldBlock;
  }
  std::memcpy(tx_ + tx_len_, line, n);
  tx_len_ += n;
  ++stats_.sent;  // queued: on its way (a later write error is reported by the next call)
  if (!flush()) return last_errno_ == EIO ? CanStatus::kClosed : CanStatus::kError;
  return CanStatus::kOk;
}

bool SlcanTransport::parse_buffered(ctl::CanFrame& f) {
  while (rx_begin_ < rx_end_) {
    const char c = rx_[rx_begin_++];
    if (c == '\n') continue;  // some adapters end lines with CR LF
    if (c != '\r' && c != '\a') {
      if (line_len_ < kSlcanMaxLine) {
        line_[line_len_++] = c;
      } else {
        line_overflow_ = true;
      }
      continue;
    }
    const std::string_view line(line_, line_len_);
    const bool overflow = line_overflow_;
    line_len_ = 0;
    line_overflow_ = false;
    if (overflow) {
      ++stats_.receive_errors;
      continue;
    }
    switch (slcan_parse(line, c == '\a', f)) {
      case SlcanLine::kFrame:
        ++stats_.received;
        return true;
      case SlcanLine::kAck:
      case SlcanLine::kTxAck:
        ++stats_.acks;
        break;
      case SlcanLine::kError:
        ++stats_.bus_errors;
        break;
      case SlcanLine::kCommand:
        ++stats_.peer_commands;
        break;
      case SlcanLine::kMalformed:
        ++stats_.receive_errors;
        break;
    }
  }
  return false;
}

CanStatus SlcanTransport::receive(ctl::CanFrame& f, int timeout_ms) {
  if (tx_len_ > 0) flush();  // keep a stalled transmit buffer moving
  for (bool waited = false;;) {
    if (parse_buffered(f)) return CanStatus::kOk;
    rx_begin_ = rx_end_ = 0;
    const ssize_t n = ::read(fd_, rx_, sizeof rx_);
    if (n > 0) {
      rx_end_ = static_cast<std::size_t>(n);
      continue;
    }
    if (n == 0) {
      // A raw tty (VMIN = VTIME = 0) reads 0 when nothing waits; only a hang-up is an end.
      pollfd h{fd_, POLLIN, 0};
      if (!is_tty_ || (::poll(&h, 1, 0) > 0 && (h.revents & POLLHUP))) {
        set_error("read", EPIPE);
        return CanStatus::kClosed;
      }
    } else if (errno == EINTR) {
      continue;
    } else if (errno == EIO) {  // pty whose other side closed; USB adapter unplugged
      set_error("read", errno);
      return CanStatus::kClosed;
    } else if (errno != EAGAIN) {
      set_error("read", errno);
      return CanStatus::kError;
    }
    if (waited || timeout_ms <= 0) return CanStatus::kWouldBlock;
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) < 0 && errno != EINTR) {
      set_error("poll", errno);
      return CanStatus::kError;
    }
    waited = true;
  }
}

}  // namespace vigil::hal
