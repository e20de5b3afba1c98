#pragma once
// Message framing (PROTOCOL.md section 3): a 44-byte little-endian header, then the payload. The
// header's CRC-32C covers header bytes [0, 40) followed by the whole payload; the CRC field itself
// is the header's last 4 bytes and not part of its own input.
//
// Sender side: encode the payload into payload_area(buffer), then seal_message() writes the header
// and CRC in front of it. Receiver side: open_message() checks and decodes the header. No heap.
#include <cstddef>
#include <cstdint>
#include <span>

#include "shared/wire/error.hpp"

namespace vigil::wire {

inline constexpr std::uint8_t kProtocolVersion = 1;
// "VIGM" in wire order: 'V' 'I' 'G' 'M' = 56 49 47 4D.
inline constexpr std::uint32_t kMessageMagic = 0x4D474956u;
inline constexpr std::uint16_t kBroadcast = 0xFFFFu;  // destination: every receiver
inline constexpr std::uint16_t kNoSource = 0xFFFFu;   // never a valid source id

// Payload types. 0..5 are the paper's Table I levels (camera -> gateway, the type number is the
// level that produces it); 6 a depth camera's foreground thresholds; 32.. flow gateway -> camera.
enum class PayloadType : std::uint8_t {
  kRawImage = 0,
  kSegmentationImage = 1,
  kObjectPixels = 2,
  kObjectPoints = 3,
  kHullVertices = 4,
  kMinimumDistance = 5,
  kForegroundThresholds = 6,
  kCameraStatus = 16,
  kRobotState = 32,
  kConfiguration = 33,
  kTimeReference = 34,
};
bool is_known(PayloadType t);
// Bit for PayloadType t in a 64-bit type mask (EndpointConfig::allowed_types).
constexpr std::uint64_t type_bit(PayloadType t) {
  return std::uint64_t{1} << static_cast<unsigned>(t);
}

struct MessageHeader {
  PayloadType type = PayloadType::kCameraStatus;
  std::uint16_t source = 0;       // sender id (camera id, or the gateway's id)
  std::uint16_t destination = 0;  // receiver id, or kBroadcast
  std::uint32_t session = 0;      // sender's start-up id, non-zero, new at every start
  std::uint32_t sequence = 0;     // +1 per message per (source, session), wraps mod 2^32
  std::uint64_t capture_ns = 0;   // when the data was captured (time base of PROTOCOL.md 6)
  std::uint64_t send_ns = 0;      // when the message was sealed; capture_ns <= send_ns
  std::uint32_t payload_length = 0;
  friend bool operator==(const MessageHeader&, const MessageHeader&) = default;
};

// Byte offsets of the header fields (PROTOCOL.md table 3.1).
namespace msg_layout {
inline constexpr std::size_t kMagic = 0;           // u32
inline constexpr std::size_t kVersion = 4;         // u8
inline constexpr std::size_t kType = 5;            // u8
inline constexpr std::size_t kSource = 6;          // u16
inline constexpr std::size_t kDestination = 8;     // u16
inline constexpr std::size_t kReserved = 10;       // u16, zero
inline constexpr std::size_t kSession = 12;        // u32
inline constexpr std::size_t kSequence = 16;       // u32
inline constexpr std::size_t kPayloadLength = 20;  // u32
inline constexpr std::size_t kCaptureNs = 24;      // u64
inline constexpr std::size_t kSendNs = 32;         // u64
inline constexpr std::size_t kCrc = 40;            // u32
inline constexpr std::size_t kSize = 44;
static_assert(kVersion == kMagic + 4 && kType == kVersion + 1 && kSource == kType + 1 &&
                  kDestination == kSource + 2 && kReserved == kDestination + 2 &&
                  kSession == kReserved + 2 && kSequence == kSession + 4 &&
                  kPayloadLength == kSequence + 4 && kCaptureNs == kPayloadLength + 4 &&
                  kSendNs == kCaptureNs + 8 && kCrc == kSendNs + 8 && kSize == kCrc + 4,
              "message header fields are contiguous, in table order");
}  // namespace msg_layout

inline constexpr std::size_t kMessageHeaderSize = msg_layout::kSize;
static_assert(kMessageHeaderSize == 44);

// The part of a message buffer the payload goes into.
inline std::span<std::byte> payload_area(std::span<std::byte> message) {
  return message.size() < kMessageHeaderSize ? std::span<std::byte>{}
                                             : message.subspan(kMessageHeaderSize);
}

// Writes h (with payload_length = payload_size) and the CRC into message[0, 44), the payload
// being message[44, 44 + payload_size). Returns the message size 44 + payload_size.
// kBadArgument: unknown type, session 0, source kNoSource, capture_ns > send_ns.
// kNoSpace: message shorter than 44 + payload_size. O(payload_size).
Result<std::size_t> seal_message(const MessageHeader& h, std::span<std::byte> message,
                                 std::size_t payload_size);

// Checks and decodes a whole message (exactly one message: its size must be 44 +
// payload_length). On success `out` holds the header and payload() the payload bytes.
// Order of checks: size >= 44 (kTruncated), magic, version, CRC over the bytes present, then
// length (kTruncated / kTrailingBytes), reserved, type, session, source, timestamps.
Error open_message(std::span<const std::byte> message, MessageHeader& out);

inline std::span<const std::byte> message_payload(std::span<const std::byte> message) {
  return message.size() < kMessageHeaderSize ? std::span<const std::byte>{}
                                             : message.subspan(kMessageHeaderSize);
}

// Stamps consecutive sequence numbers for one sender (one per source id and session).
class Sender {
 public:
  Sender(std::uint16_t source, std::uint32_t session, std::uint32_t first_sequence = 0)
      : source_(source), session_(session), next_(first_sequence) {}

  // Seals the payload at payload_area(message) with the next sequence number; the number is
  // used up only when sealing succeeds.
  Result<std::size_t> seal(PayloadType type, std::uint16_t destination, std::uint64_t capture_ns,
                           std::uint64_t send_ns, std::span<std::byte> message,
                           std::size_t payload_size);

  std::uint16_t source() const { return source_; }
  std::uint32_t session() const { return session_; }
  std::uint32_t next_sequence() const { return next_; }

 private:
  std::uint16_t source_;
  std::uint32_t session_;
  std::uint32_t next_;
};

}  // namespace vigil::wire
