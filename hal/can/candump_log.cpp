// candump-format logging (see candump_log.hpp).
#include "hal/can/candump_log.hpp"

#include <time.h>

#include <cerrno>
#include <cstring>

namespace vigil::hal {
namespace {

constexpr char kHex[] = "0123456789ABCDEF";
// "(" 20 digits "." 6 ") " iface(<=32) " " 8 "#" 16 "\n"
constexpr std::size_t kMaxLine = 96;

}  // namespace

std::uint64_t realtime_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000u +
         static_cast<std::uint64_t>(ts.tv_nsec);
}

std::size_t candump_format(std::uint64_t unix_ns, std::string_view iface, const ctl::CanFrame& f,
                           std::span<char> out) {
  if (!ctl::well_formed(f) || iface.size() > 32 || out.size() < kMaxLine) return 0;
  const int head = std::snprintf(out.data(), out.size(), "(%llu.%06llu) %.*s ",
                                 static_cast<unsigned long long>(unix_ns / 1'000'000'000u),
                                 static_cast<unsigned long long>(unix_ns % 1'000'000'000u / 1000u),
                                 static_cast<int>(iface.size()), iface.data());
  if (head <= 0) return 0;
  std::size_t n = static_cast<std::size_t>(head);
  const int digits = f.extended ? 8 : 3;
  for (int i = digits - 1; i >= 0; --i)
    out[n++] = kHex[(f.id >> (4 * i)) & 0xFu];
  out[n++] = '#';
  if (f.remote) {
    out[n++] = 'R';
  } else {
    for (std::uint8_t i = 0; i < f.dlc; ++i) {
      out[n++] = kHex[f.data[i] >> 4];
      out[n++] = kHex[f.data[i] & 0xFu];
    }
  }
  out[n++] = '\n';
  return n;
}

std::unique_ptr<CandumpLog> CandumpLog::open(const std::string& path, std::string& error) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) {
    error = "candump log " + path + ": open: " + std::strerror(errno);
    return nullptr;
  }
  return std::unique_ptr<CandumpLog>(new CandumpLog(f));
}

CandumpLog::~CandumpLog() {
  std::fclose(file_);
}

void CandumpLog::write(std::uint64_t unix_ns, std::string_view iface, const ctl::CanFrame& f) {
  char line[kMaxLine];
  const std::size_t n = candump_format(unix_ns, iface, f, line);
  if (n == 0 || std::fwrite(line, 1, n, file_) != n) {
    ++write_errors_;
    return;
  }
  ++lines_;
}

void CandumpLog::flush() {
  if (std::fflush(file_) != 0) ++write_errors_;
}

CanStatus LoggingTransport::send(const ctl::CanFrame& f) {
  const CanStatus s = inner_.send(f);
  if (s == CanStatus::kOk) log_.write(now(), inner_.name(), f);
  return s;
}

CanStatus LoggingTransport::receive(ctl::CanFrame& f, int timeout_ms) {
  const CanStatus s = inner_.receive(f, timeout_ms);
  if (s == CanStatus::kOk) log_.write(now(), inner_.name(), f);
  return s;
}

}  // namespace vigil::hal
