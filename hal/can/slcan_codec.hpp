#pragma once
// SLCAN (Lawicel CAN232/CANUSB ASCII protocol, as CANable-style USB adapters speak it): the text
// of frames and replies, without I/O (slcan_transport.hpp does the tty).
//   tIIILDD..\r   standard data frame: 3 hex id digits, DLC digit 0-8, 2 hex digits per byte
//   TIIIIIIIILDD..\r  extended data frame (8 hex id digits)
//   rIIIL\r / RIIIIIIIIL\r   remote frames (standard / extended)
//   optionally 4 more hex digits after the data: a timestamp in ms (adapters with Z1), ignored
//   \r alone: OK; \a (BEL): error; z\r / Z\r: transmit acknowledged
//   O open, C close, Sn bit rate (S0 10k .. S8 1M), V/v/N/F/Z... other commands
// Hex digits are accepted in either case and sent in upper case. No heap.
#include <cstddef>
#include <optional>
#include <span>
#include <string_view>

#include "shared/controller/can_frame.hpp"

namespace vigil::hal {

// Longest line: "T" + 8 id + 1 dlc + 16 data + 4 timestamp + "\r".
inline constexpr std::size_t kSlcanMaxLine = 31;

// Writes f as an SLCAN line including the final '\r' into out; returns its length, 0 when f is
// not well formed or out is too small. O(dlc).
std::size_t slcan_format(const ctl::CanFrame& f, std::span<char> out);

enum class SlcanLine : std::uint8_t {
  kFrame,      // f holds the frame
  kAck,        // empty line (a bare CR): the adapter's OK
  kTxAck,      // "z" / "Z": transmit acknowledged
  kError,      // BEL
  kCommand,    // another host's command (O, C, Sn, V, ...): not a frame, not ours to answer
  kMalformed,  // starts like a frame but is not one (bad hex, DLC > 8, wrong length)
};
// Parses one line without its terminator; `bel` says the line was ended by BEL instead of CR.
// O(length).
SlcanLine slcan_parse(std::string_view line, bool bel, ctl::CanFrame& f);

// The "Sn" code of a bit rate in bit/s (10000 -> '0' ... 1000000 -> '8'), or nothing.
std::optional<char> slcan_bitrate_code(int bitrate);

}  // namespace vigil::hal
