#pragma once
// CanFrame: one classic CAN frame (11- or 29-bit id, up to 8 data bytes) as plain data, so that
// shared/ needs no Linux header; the HAL converts to and from `struct can_frame` and SLCAN text.
#include <array>
#include <cstdint>

namespace vigil::ctl {

inline constexpr std::uint32_t kMaxStandardId = 0x7FF;
inline constexpr std::uint32_t kMaxExtendedId = 0x1FFFFFFF;
inline constexpr std::uint8_t kMaxDlc = 8;

struct CanFrame {
  std::uint32_t id = 0;   // 11 bits (standard) or 29 bits (extended)
  std::uint8_t dlc = 0;   // 0..8
  bool extended = false;  // 29-bit identifier
  bool remote = false;    // remote transmission request (no data)
  std::array<std::uint8_t, kMaxDlc> data{};

  friend bool operator==(const CanFrame&, const CanFrame&) = default;
};

// Whether id and dlc fit the frame's format (a frame a bus could carry).
constexpr bool well_formed(const CanFrame& f) {
  return f.dlc <= kMaxDlc && f.id <= (f.extended ? kMaxExtendedId : kMaxStandardId);
}

}  // namespace vigil::ctl
