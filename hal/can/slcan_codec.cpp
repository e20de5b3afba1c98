// SLCAN line formatting and parsing (see slcan_codec.hpp).
#include "hal/can/slcan_codec.hpp"

#include <array>

namespace vigil::hal {
namespace {

constexpr char kHex[] = "0123456789ABCDEF";

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

// n hex digits at s; false when one is not a hex digit.
bool parse_hex(std::string_view s, std::uint32_t& v) {
  v = 0;
  for (const char c : s) {
    const int h = hex_value(c);
    if (h < 0) return false;
    v = (v << 4) | static_cast<std::uint32_t>(h);
  }
  return true;
}

}  // namespace

std::size_t slcan_format(const ctl::CanFrame& f, std::span<char> out) {
  if (!ctl::well_formed(f) || out.size() < kSlcanMaxLine) return 0;
  std::size_t n = 0;
  out[n++] = f.remote ? (f.extended ? 'R' : 'r') : (f.extended ? 'T' : 't');
  const int digits = f.extended ? 8 : 3;
  for (int i = digits - 1; i >= 0; --i)
    out[n++] = kHex[(f.id >> (4 * i)) & 0xFu];
  out[n++] = static_cast<char>('0' + f.dlc);
  if (!f.remote) {
    for (std::uint8_t i = 0; i < f.dlc; ++i) {
      out[n++] = kHex[f.data[i] >> 4];
      out[n++] = kHex[f.data[i] & 0xFu];
    }
  }
  out[n++] = '\r';
  return n;
}

SlcanLine slcan_parse(std::string_view line, bool bel, ctl::CanFrame& f) {
  if (bel) return SlcanLine::kError;
  if (line.empty()) return SlcanLine::kAck;
  const char k = line[0];
  if ((k == 'z' || k == 'Z') && line.size() == 1) return SlcanLine::kTxAck;
  if (k != 't' && k != 'T' && k != 'r' && k != 'R') return SlcanLine::kCommand;
  ctl::CanFrame out;
  out.extended = k == 'T' || k == 'R';
  out.remote = k == 'r' || k == 'R';
  const std::size_t digits = out.extended ? 8 : 3;
  if (line.size() < 1 + digits + 1) return SlcanLine::kMalformed;
  if (!parse_hex(line.substr(1, digits), out.id)) return SlcanLine::kMalformed;
  const char d = line[1 + digits];
  if (d < '0' || d > '8') return SlcanLine::kMalformed;
  out.dlc = static_cast<std::uint8_t>(d - '0');
  const std::size_t data_chars = out.remote ? 0 : 2u * out.dlc;
  const std::size_t head = 2 + digits + data_chars;
  if (line.size() != head && line.size() != head + 4) return SlcanLine::kMalformed;
  for (std::uint8_t i = 0; i < (out.remote ? 0 : out.dlc); ++i) {
    std::uint32_t b = 0;
    if (!parse_hex(line.substr(2 + digits + 2u * i, 2), b)) return SlcanLine::kMalformed;
    out.data[i] = static_cast<std::uint8_t>(b);
  }
  std::uint32_t stamp = 0;
  if (line.size() == head + 4 && !parse_hex(line.substr(head, 4), stamp)) {
    return SlcanLine::kMalformed;
  }
  if (!ctl::well_formed(out)) return SlcanLine::kMalformed;
  f = out;
  return SlcanLine::kFrame;
}

std::optional<char> slcan_bitrate_code(int bitrate) {
  constexpr std::array<int, 9> kRates{10000,  20000,  50000,  100000, 125000,
                                      250000, 500000, 800000, 1000000};
  for (std::size_t i = 0; i < kRates.size(); ++i) {
    if (kRates[i] == bitrate) return static_cast<char>('0' + i);
  }
  return std::nullopt;
}

}  // namespace vigil::hal
