#pragma once
// Helpers for the wire tests: build sealed messages of every payload type and split them into
// datagrams. Test-only code; vectors allocate, so alloc-free checks use their own buffers.
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "shared/wire/bytes.hpp"
#include "shared/wire/crc32c.hpp"
#include "shared/wire/fragment.hpp"
#include "shared/wire/message.hpp"
#include "shared/wire/payload.hpp"
#include "shared/wire/receiver.hpp"

namespace vigil::wire::test {

using Bytes = std::vector<std::byte>;

inline const float kNaN = std::numeric_limits<float>::quiet_NaN();
inline const float kInf = std::numeric_limits<float>::infinity();

// Takes buf by reference: the copy is made after the encoder (the other argument) has run.
inline Bytes encoded(const Result<std::size_t>& r, const Bytes& buf) {
  EXPECT_TRUE(r.ok()) << to_string(r.error);
  return Bytes(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.value));
}

// Every strict prefix of a valid payload is rejected, and so is one trailing byte.
inline void expect_length_exact(PayloadType type, const Bytes& p, const Limits& limits) {
  ASSERT_EQ(validate_payload(type, p, limits), Error::kOk);
  for (std::size_t n = 0; n < p.size(); ++n) {
    EXPECT_NE(validate_payload(type, std::span<const std::byte>(p).first(n), limits), Error::kOk)
        << "prefix " << n << " of " << p.size();
  }
  Bytes longer = p;
  longer.push_back(std::byte{0});
  EXPECT_EQ(validate_payload(type, longer, limits), Error::kTrailingBytes);
}

inline Bytes bytes_of(std::initializer_list<int> v) {
  Bytes b;
  for (int x : v)
    b.push_back(static_cast<std::byte>(x));
  return b;
}

inline Limits generous_limits() {
  Limits l;
  l.max_width = 1024;
  l.max_height = 1024;
  l.max_objects = 64;
  l.max_points_per_object = 100000;
  l.max_total_points = 200000;
  l.max_joints = 16;
  return l;
}

// A sealed message with a type-5 payload (small, single datagram).
inline Bytes distance_message(std::uint16_t source, std::uint32_t session, std::uint32_t seq,
                              std::uint64_t send_ns, float distance = 1.25f,
                              std::uint16_t destination = 0) {
  Bytes m(kMessageHeaderSize + kMinimumDistanceSize);
  MinimumDistance d;
  d.frame.frame_number = seq;
  d.distance = distance;
  d.robot_point = {0.1f, 0.2f, 0.3f};
  d.object_point = {1.0f, 2.0f, 3.0f};
  d.detected_distance = distance;
  d.detected_point = d.object_point;
  const Result<std::size_t> p = encode_minimum_distance(d, payload_area(m));
  EXPECT_TRUE(p.ok());
  MessageHeader h;
  h.type = PayloadType::kMinimumDistance;
  h.source = source;
  h.destination = destination;
  h.session = session;
  h.sequence = seq;
  h.capture_ns = send_ns >= 1000 ? send_ns - 1000 : 0;
  h.send_ns = send_ns;
  const Result<std::size_t> s = seal_message(h, m, p.value);
  EXPECT_TRUE(s.ok());
  m.resize(s.value);
  return m;
}

// A sealed message with a raw depth image (many datagrams at the default datagram size).
inline Bytes depth_image_message(std::uint16_t source, std::uint32_t session, std::uint32_t seq,
                                 std::uint64_t send_ns, std::uint16_t w = 160,
                                 std::uint16_t h = 120) {
  const std::size_t n = std::size_t{w} * h;
  std::vector<float> range(n);
  std::vector<std::uint8_t> valid(n);
  for (std::size_t i = 0; i < n; ++i) {
    valid[i] = (i * 7 + seq) % 11 != 0;
    range[i] = valid[i] ? 0.5f + static_cast<float>((i + seq) % 1000) * 0.004f : 0.0f;
  }
  RawImageInfo info;
  info.frame.frame_number = seq;
  info.width = w;
  info.height = h;
  Bytes m(kMessageHeaderSize + raw_image_size(CameraKind::kDepth, w, h));
  const Result<std::size_t> p = encode_raw_depth(info, range, valid, payload_area(m));
  EXPECT_TRUE(p.ok());
  MessageHeader hd;
  hd.type = PayloadType::kRawImage;
  hd.source = source;
  hd.session = session;
  hd.sequence = seq;
  hd.capture_ns = send_ns >= 5000 ? send_ns - 5000 : 0;
  hd.send_ns = send_ns;
  const Result<std::size_t> s = seal_message(hd, m, p.value);
  EXPECT_TRUE(s.ok());
  m.resize(s.value);
  return m;
}

inline std::vector<Bytes> fragments(const Bytes& message,
                                    std::size_t max_datagram = kDefaultMaxDatagram) {
  const std::size_t n = fragment_count(message.size(), max_datagram);
  EXPECT_GT(n, 0u);
  std::vector<Bytes> out;
  for (std::size_t i = 0; i < n; ++i) {
    Bytes d(max_datagram);
    const Result<std::size_t> r = write_fragment(message, i, max_datagram, d);
    EXPECT_TRUE(r.ok());
    d.resize(r.value);
    out.push_back(std::move(d));
  }
  return out;
}

inline EndpointConfig camera_endpoint(std::uint16_t source) {
  EndpointConfig c;
  c.own_id = 0;
  c.expected_source = source;
  c.allowed_types = type_bit(PayloadType::kRawImage) | type_bit(PayloadType::kMinimumDistance) |
                    type_bit(PayloadType::kCameraStatus);
  c.limits = generous_limits();
  return c;
}

}  // namespace vigil::wire::test

namespace vigil::wire::test {

// Recomputes the CRC of a (deliberately altered) message, so that a test reaches the checks
// behind the CRC.
inline void reseal_crc(Bytes& m) {
  Crc32c c;
  c.update(std::span<const std::byte>(m).first(msg_layout::kCrc));
  c.update(std::span<const std::byte>(m).subspan(kMessageHeaderSize));
  store_u32(m.data() + msg_layout::kCrc, c.value());
}
inline void reseal_fragment_crc(Bytes& d) {
  Crc32c c;
  c.update(std::span<const std::byte>(d).first(frag_layout::kCrc));
  c.update(std::span<const std::byte>(d).subspan(kFragmentHeaderSize));
  store_u32(d.data() + frag_layout::kCrc, c.value());
}

}  // namespace vigil::wire::test
