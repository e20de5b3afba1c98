#include "shared/wire/fragment.hpp"

#include <cstring>

#include "shared/wire/bytes.hpp"
#include "shared/wire/crc32c.hpp"
#include "shared/wire/message.hpp"

namespace vigil::wire {

std::size_t fragment_stride(std::size_t max_datagram) {
  if (max_datagram <= kFragmentHeaderSize) return 0;
  const std::size_t s = max_datagram - kFragmentHeaderSize;
  return s > 0xFFFFu ? 0xFFFFu : s;
}

std::size_t fragment_count(std::size_t message_size, std::size_t max_datagram) {
  const std::size_t stride = fragment_stride(max_datagram);
  if (stride == 0 || message_size < kMessageHeaderSize || message_size > 0xFFFFFFFFu) return 0;
  const std::size_t n = (message_size + stride - 1) / stride;
  return n > kMaxFragments ? 0 : n;
}

Result<std::size_t> write_fragment(std::span<const std::byte> message, std::size_t index,
                                   std::size_t max_datagram, std::span<std::byte> out) {
  using namespace frag_layout;
  const std::size_t count = fragment_count(message.size(), max_datagram);
  if (count == 0 || index >= count || load_u32(message.data()) != kMessageMagic) {
    return {0, Error::kBadArgument};
  }
  FragmentHeader h;
  h.source = load_u16(message.data() + msg_layout::kSource);
  h.session = load_u32(message.data() + msg_layout::kSession);
  h.sequence = load_u32(message.data() + msg_layout::kSequence);
  h.message_length = static_cast<std::uint32_t>(message.size());
  h.index = static_cast<std::uint16_t>(index);
  h.count = static_cast<std::uint16_t>(count);
  // A single fragment states its own length as stride, so that stride never exceeds the message.
  const std::size_t stride = count == 1 ? message.size() : fragment_stride(max_datagram);
  h.stride = static_cast<std::uint16_t>(stride);
  const std::size_t len = h.data_length();
  if (out.size() < kFragmentHeaderSize + len) return {0, Error::kNoSpace};

  std::byte* p = out.data();
  store_u32(p + kMagic, kDatagramMagic);
  store_u8(p + kVersion, kProtocolVersion);
  store_u8(p + kReserved8, 0);
  store_u16(p + kSource, h.source);
  store_u32(p + kSession, h.session);
  store_u32(p + kSequence, h.sequence);
  store_u32(p + kMessageLength, h.message_length);
  store_u16(p + kIndex, h.index);
  store_u16(p + kCount, h.count);
  store_u16(p + kStride, h.stride);
  store_u16(p + kReserved16, 0);
  std::memcpy(p + kSize, message.data() + h.offset(), len);
  Crc32c c;
  c.update(out.first(kCrc));
  c.update(out.subspan(kSize, len));
  store_u32(p + kCrc, c.value());
  return {kSize + len, Error::kOk};
}

Error parse_fragment(std::span<const std::byte> datagram, FragmentHeader& h,
                     std::span<const std::byte>& data) {
  using namespace frag_layout;
  if (datagram.size() < kFragmentHeaderSize) return Error::kTruncated;
  const std::byte* p = datagram.data();
  if (load_u32(p + kMagic) != kDatagramMagic) return Error::kBadMagic;
  if (load_u8(p + kVersion) != kProtocolVersion) return Error::kBadVersion;
  FragmentHeader f;
  f.source = load_u16(p + kSource);
  f.session = load_u32(p + kSession);
  f.sequence = load_u32(p + kSequence);
  f.message_length = load_u32(p + kMessageLength);
  f.index = load_u16(p + kIndex);
  f.count = load_u16(p + kCount);
  f.stride = load_u16(p + kStride);
  // Geometry first: the slice length below is only meaningful for a consistent header.
  if (f.count == 0 || f.index >= f.count || f.stride == 0 ||
      f.message_length < kMessageHeaderSize ||
      (std::size_t{f.message_length} + f.stride - 1) / f.stride != f.count) {
    return Error::kBadValue;
  }
  const std::size_t len = f.data_length();
  if (datagram.size() - kFragmentHeaderSize < len) return Error::kTruncated;
  if (datagram.size() - kFragmentHeaderSize > len) return Error::kTrailingBytes;
  Crc32c c;
  c.update(datagram.first(kCrc));
  c.update(datagram.subspan(kSize));
  if (load_u32(p + kCrc) != c.value()) return Error::kBadCrc;
  if (load_u8(p + kReserved8) != 0 || load_u16(p + kReserved16) != 0) {
    return Error::kReservedNonZero;
  }
  h = f;
  data = datagram.subspan(kSize);
  return Error::kOk;
}

}  // namespace vigil::wire
