#pragma once
// candump log format (what `candump -l` writes and `canplayer` and python-can's
// CanutilsLogReader read), one frame per line:
//   (1436509053.850870) can0 123#DEADBEEF      standard data frame
//   (1436509053.850870) can0 12345678#00       extended (8 hex digits)
//   (1436509053.850870) can0 123#R             remote frame (no data)
// Timestamps are wall-clock seconds with microseconds. CandumpLog appends lines to a file;
// LoggingTransport wraps any CanTransport and logs every frame sent and received (as on a bus,
// without direction). No heap after open(): lines are formatted into a fixed buffer and written
// through stdio's buffer.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "hal/api/clock.hpp"
#include "hal/can/can_transport.hpp"

namespace vigil::hal {

// One log line including '\n' into out; returns its length (0 when out is too small or the
// frame not well formed). O(dlc).
std::size_t candump_format(std::uint64_t unix_ns, std::string_view iface, const ctl::CanFrame& f,
                           std::span<char> out);

class CandumpLog {
 public:
  // Creates or truncates `path`. nullptr and `error` ("candump log PATH: open: ...") on
  // failure. Start-up only.
  static std::unique_ptr<CandumpLog> open(const std::string& path, std::string& error);
  ~CandumpLog();
  CandumpLog(const CandumpLog&) = delete;
  CandumpLog& operator=(const CandumpLog&) = delete;

  // Appends one line. A write failure is counted (write_errors) and the log goes on. No heap.
  void write(std::uint64_t unix_ns, std::string_view iface, const ctl::CanFrame& f);
  void flush();
  std::uint64_t lines() const { return lines_; }
  std::uint64_t write_errors() const { return write_errors_; }

 private:
  explicit CandumpLog(std::FILE* f) : file_(f) {}
  std::FILE* file_;
  std::uint64_t lines_ = 0;
  std::uint64_t write_errors_ = 0;
};

// Wall-clock time for log stamps: CLOCK_REALTIME in ns.
std::uint64_t realtime_ns();

class LoggingTransport final : public CanTransport {
 public:
  // Both must outlive this. wall_clock: the stamps' time base (nullptr: realtime_ns()).
  LoggingTransport(CanTransport& inner, CandumpLog& log, const Clock* wall_clock = nullptr)
      : inner_(inner), log_(log), clock_(wall_clock) {}

  // Logs the frame when the inner transport took it (kOk).
  CanStatus send(const ctl::CanFrame& f) override;
  // Logs every frame received.
  CanStatus receive(ctl::CanFrame& f, int timeout_ms) override;
  int fd() const override { return inner_.fd(); }
  const CanStats& stats() const override { return inner_.stats(); }
  std::string_view last_error() const override { return inner_.last_error(); }
  std::string_view name() const override { return inner_.name(); }

 private:
  std::uint64_t now() const { return clock_ ? clock_->now_ns() : realtime_ns(); }
  CanTransport& inner_;
  CandumpLog& log_;
  const Clock* clock_;
};

}  // namespace vigil::hal
