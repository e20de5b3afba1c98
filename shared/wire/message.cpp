#include "shared/wire/message.hpp"

#include "shared/wire/bytes.hpp"
#include "shared/wire/crc32c.hpp"

namespace vigil::wire {

bool is_known(PayloadType t) {
  switch (t) {
    case PayloadType::kRawImage:
    case PayloadType::kSegmentationImage:
    case PayloadType::kObjectPixels:
    case PayloadType::kObjectPoints:
    case PayloadType::kHullVertices:
    case PayloadType::kMinimumDistance:
    case PayloadType::kForegroundThresholds:
    case PayloadType::kCameraStatus:
    case PayloadType::kRobotState:
    case PayloadType::kConfiguration:
    case PayloadType::kTimeReference:
      return true;
  }
  return false;
}

namespace {

// CRC input: header bytes before the CRC field, then the payload.
std::uint32_t message_crc(std::span<const std::byte> message) {
  Crc32c c;
  c.update(message.first(msg_layout::kCrc));
  c.update(message.subspan(kMessageHeaderSize));
  return c.value();
}

}  // namespace

Result<std::size_t> seal_message(const MessageHeader& h, std::span<std::byte> message,
                                 std::size_t payload_size) {
  using namespace msg_layout;
  if (!is_known(h.type) || h.session == 0 || h.source == kNoSource || h.capture_ns > h.send_ns ||
      payload_size > 0xFFFFFFFFu) {
    return {0, Error::kBadArgument};
  }
  if (message.size() < kMessageHeaderSize || message.size() - kMessageHeaderSize < payload_size) {
    return {0, Error::kNoSpace};
  }
  std::byte* p = message.data();
  store_u32(p + kMagic, kMessageMagic);
  store_u8(p + kVersion, kProtocolVersion);
  store_u8(p + kType, static_cast<std::uint8_t>(h.type));
  store_u16(p + kSource, h.source);
  store_u16(p + kDestination, h.destination);
  store_u16(p + kReserved, 0);
  store_u32(p + kSession, h.session);
  store_u32(p + kSequence, h.sequence);
  store_u32(p + kPayloadLength, static_cast<std::uint32_t>(payload_size));
  store_u64(p + kCaptureNs, h.capture_ns);
  store_u64(p + kSendNs, h.send_ns);
  const std::size_t size = kMessageHeaderSize + payload_size;
  store_u32(p + kCrc, message_crc(message.first(size)));
  return {size, Error::kOk};
}

Error open_message(std::span<const std::byte> message, MessageHeader& out) {
  using namespace msg_layout;
  if (message.size() < kMessageHeaderSize) return Error::kTruncated;
  const std::byte* p = message.data();
  if (load_u32(p + kMagic) != kMessageMagic) return Error::kBadMagic;
  if (load_u8(p + kVersion) != kProtocolVersion) return Error::kBadVersion;
  // CRC before interpreting lengths and values: a corrupt field is reported as corruption.
  if (load_u32(p + kCrc) != message_crc(message)) return Error::kBadCrc;
  const std::uint32_t length = load_u32(p + kPayloadLength);
  if (message.size() - kMessageHeaderSize < length) return Error::kTruncated;
  if (message.size() - kMessageHeaderSize > length) return Error::kTrailingBytes;
  if (load_u16(p + kReserved) != 0) return Error::kReservedNonZero;
  MessageHeader h;
  h.type = static_cast<PayloadType>(load_u8(p + kType));
  if (!is_known(h.type)) return Error::kUnknownType;
  h.source = load_u16(p + kSource);
  h.destination = load_u16(p + kDestination);
  h.session = load_u32(p + kSession);
  h.sequence = load_u32(p + kSequence);
  h.payload_length = length;
  h.capture_ns = load_u64(p + kCaptureNs);
  h.send_ns = load_u64(p + kSendNs);
  if (h.session == 0 || h.source == kNoSource || h.capture_ns > h.send_ns) return Error::kBadValue;
  out = h;
  return Error::kOk;
}

Result<std::size_t> Sender::seal(PayloadType type, std::uint16_t destination,
                                 std::uint64_t capture_ns, std::uint64_t send_ns,
                                 std::span<std::byte> message, std::size_t payload_size) {
  MessageHeader h;
  h.type = type;
  h.source = source_;
  h.destination = destination;
  h.session = session_;
  h.sequence = next_;
  h.capture_ns = capture_ns;
  h.send_ns = send_ns;
  Result<std::size_t> r = seal_message(h, message, payload_size);
  if (r.ok()) ++next_;
  return r;
}

}  // namespace vigil::wire
