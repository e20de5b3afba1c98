#pragma once
// Fragmentation of one sealed message into UDP datagrams (PROTOCOL.md section 4). Every datagram
// is a 32-byte fragment header plus a slice of the message, and carries its own CRC-32C over
// header bytes [0, 28) and the slice, so a corrupt datagram is rejected on its own. All slices
// but the last are `stride` bytes long; slice i starts at message offset i * stride.
#include <cstddef>
#include <cstdint>
#include <span>

#include "shared/wire/error.hpp"

namespace vigil::wire {

// "VIGD" in wire order: 'V' 'I' 'G' 'D' = 56 49 47 44.
inline constexpr std::uint32_t kDatagramMagic = 0x44474956u;
// UDP payload of one datagram on a 1500-byte MTU: 1500 - 20 (IPv4) - 8 (UDP).
inline constexpr std::size_t kDefaultMaxDatagram = 1472;
inline constexpr std::size_t kMaxFragments = 0xFFFFu;

struct FragmentHeader {
  std::uint16_t source = 0;
  std::uint32_t session = 0;
  std::uint32_t sequence = 0;  // the message's sequence number
  std::uint32_t message_length = 0;
  std::uint16_t index = 0;
  std::uint16_t count = 0;
  std::uint16_t stride = 0;
  // Message offset and length of this fragment's slice.
  std::size_t offset() const { return std::size_t{index} * stride; }
  std::size_t data_length() const {
    return index + 1u < count ? stride : message_length - std::size_t{count - 1u} * stride;
  }
  friend bool operator==(const FragmentHeader&, const FragmentHeader&) = default;
};

namespace frag_layout {
inline constexpr std::size_t kMagic = 0;           // u32
inline constexpr std::size_t kVersion = 4;         // u8
inline constexpr std::size_t kReserved8 = 5;       // u8, zero
inline constexpr std::size_t kSource = 6;          // u16
inline constexpr std::size_t kSession = 8;         // u32
inline constexpr std::size_t kSequence = 12;       // u32
inline constexpr std::size_t kMessageLength = 16;  // u32
inline constexpr std::size_t kIndex = 20;          // u16
inline constexpr std::size_t kCount = 22;          // u16
inline constexpr std::size_t kStride = 24;         // u16
inline constexpr std::size_t kReserved16 = 26;     // u16, zero
inline constexpr std::size_t kCrc = 28;            // u32
inline constexpr std::size_t kSize = 32;
static_assert(kVersion == kMagic + 4 && kReserved8 == kVersion + 1 && kSource == kReserved8 + 1 &&
                  kSession == kSource + 2 && kSequence == kSession + 4 &&
                  kMessageLength == kSequence + 4 && kIndex == kMessageLength + 4 &&
                  kCount == kIndex + 2 && kStride == kCount + 2 && kReserved16 == kStride + 2 &&
                  kCrc == kReserved16 + 2 && kSize == kCrc + 4,
              "fragment header fields are contiguous, in table order");
}  // namespace frag_layout

inline constexpr std::size_t kFragmentHeaderSize = frag_layout::kSize;
static_assert(kFragmentHeaderSize == 32);

// Slice length for datagrams of at most max_datagram bytes: min(max_datagram - 32, 65535);
// 0 when max_datagram <= 32.
std::size_t fragment_stride(std::size_t max_datagram);

// Number of datagrams for a message of message_size bytes; 0 when it cannot be sent (message
// shorter than a message header, longer than 2^32 - 1, needing more than 65535 fragments, or
// max_datagram <= 32).
std::size_t fragment_count(std::size_t message_size, std::size_t max_datagram);

// Writes datagram `index` of the sealed message into out and returns its size (<=
// max_datagram). Source, session and sequence are taken from the message header.
// kBadArgument: not a sealed message, or index >= fragment_count(); kNoSpace: out too small.
// O(slice length).
Result<std::size_t> write_fragment(std::span<const std::byte> message, std::size_t index,
                                   std::size_t max_datagram, std::span<std::byte> out);

// Checks one received datagram and decodes its fragment header; data is the slice. Check order:
// size >= 32 (kTruncated), magic, version, geometry (kBadValue: count 0, index >= count, stride 0,
// message_length < 44, count != ceil(message_length / stride)), datagram size against the slice
// length the header implies (kTruncated / kTrailingBytes), CRC, reserved fields. Never reads
// outside datagram. O(datagram size).
Error parse_fragment(std::span<const std::byte> datagram, FragmentHeader& h,
                     std::span<const std::byte>& data);

}  // namespace vigil::wire
