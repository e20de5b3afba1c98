#pragma once
// SlcanTransport: CanTransport over an SLCAN (Lawicel ASCII) serial line, the host side of a
// CANable-style USB adapter. open() sets the tty raw (termios: no echo, no CR/NL translation,
// 8N1, VMIN/VTIME 0, the given baud; USB CDC adapters ignore the baud) and brings the channel up
// with "C\r" (close, in case it was open), "Sn\r" (bit rate) and "O\r" (open); the destructor
// sends "C\r". Replies are not waited for: CR acknowledgements and BEL errors are counted as
// they arrive (stats().acks, stats().bus_errors), so a second host on the same line (two
// programs over a pty pair, as in the tests) works too: its commands are counted as
// peer_commands and ignored.
//
// Writes go through a fixed transmit buffer: a partial write keeps the rest for the next call;
// a frame that does not fit is dropped and counted (kWouldBlock). No heap after open().
#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

#include "hal/can/can_transport.hpp"
#include "hal/can/slcan_codec.hpp"

namespace vigil::hal {

struct SlcanOptions {
  int bitrate = 500000;       // CAN bit rate: 10k, 20k, 50k, 100k, 125k, 250k, 500k, 800k, 1M
  int tty_baud = 115200;      // serial baud: 9600 .. 3000000 (standard termios rates)
  bool configure_tty = true;  // termios set-up (skipped when the fd is not a tty)
  bool send_setup = true;     // send C, Sn, O at start and C at the end
};

class SlcanTransport final : public CanTransport {
 public:
  // Opens the tty at `path` (O_RDWR | O_NOCTTY | O_NONBLOCK). On failure nullptr and `error`
  // naming the path and what failed, e.g. "slcan /dev/ttyACM0: open: No such file or directory"
  // or "slcan /dev/ttyACM0: bit rate 300000 not supported (10000, 20000, ...)". Start-up only.
  static std::unique_ptr<SlcanTransport> open(const std::string& path, const SlcanOptions& options,
                                              std::string& error);
  // Adopts an open fd (closed by the destructor), e.g. a pty master. Same set-up as open().
  static std::unique_ptr<SlcanTransport> from_fd(int fd, std::string_view name,
                                                 const SlcanOptions& options, std::string& error);

  ~SlcanTransport() override;
  SlcanTransport(const SlcanTransport&) = delete;
  SlcanTransport& operator=(const SlcanTransport&) = delete;

  // Formats the frame and writes it (with whatever was pending). O(1), no heap.
  CanStatus send(const ctl::CanFrame& f) override;
  // Parses buffered input first; reads more (poll at most timeout_ms) only when no complete
  // frame is buffered. Lines longer than kSlcanMaxLine are malformed (discarded to their end).
  // O(bytes read), no heap.
  CanStatus receive(ctl::CanFrame& f, int timeout_ms) override;
  int fd() const override { return fd_; }
  const CanStats& stats() const override { return stats_; }
  std::string_view last_error() const override { return {error_, error_len_}; }
  std::string_view name() const override { return {name_, name_len_}; }
  // Bytes written to the tty but not yet accepted by it.
  std::size_t pending_tx() const { return tx_len_; }

 private:
  SlcanTransport(int fd, std::string_view name, const SlcanOptions& options);
  bool setup(std::string& error);
  // Writes as much of the transmit buffer as the tty takes; false on a write error.
  bool flush();
  // Appends raw text to the transmit buffer and flushes; false when it does not fit.
  bool queue(std::string_view text);
  // Consumes buffered input up to the next frame; true when f holds one.
  bool parse_buffered(ctl::CanFrame& f);
  void set_error(const char* op, int err);

  int fd_ = -1;
  SlcanOptions options_;
  CanStats stats_;
  char name_[64] = {};
  std::size_t name_len_ = 0;
  char error_[192] = {};
  std::size_t error_len_ = 0;
  int last_errno_ = 0;
  bool is_tty_ = false;
  char rx_[512] = {};
  std::size_t rx_begin_ = 0, rx_end_ = 0;
  char line_[kSlcanMaxLine + 1] = {};
  std::size_t line_len_ = 0;
  bool line_overflow_ = false;
  char tx_[2048] = {};
  std::size_t tx_len_ = 0;
};

}  // namespace vigil::hal
