// Message framing: the header's byte layout against a hand-written table (PROTOCOL.md 3.1, CRC
// computed by crc32c_reference.py), round trips, and every rejection of open_message().
#include <gtest/gtest.h>

#include "shared/wire/message.hpp"
#include "tests/shared/wire/wire_test_util.hpp"

namespace vigil::wire::test {
namespace {

MessageHeader example_header() {
  MessageHeader h;
  h.type = PayloadType::kMinimumDistance;
  h.source = 0x0102;
  h.destination = 0x0304;
  h.session = 0x0A0B0C0D;
  h.sequence = 0x11223344;
  h.capture_ns = 0x0102030405060708ull;
  h.send_ns = 0x1112131415161718ull;
  return h;
}

const Bytes kExample =
    bytes_of({0x56, 0x49, 0x47, 0x4D,                          // magic "VIGM"
              0x01, 0x05,                                      // version 1, type 5
              0x02, 0x01, 0x04, 0x03, 0x00, 0x00,              // source, destination, reserved
              0x0D, 0x0C, 0x0B, 0x0A, 0x44, 0x33, 0x22, 0x11,  // session, sequence
              0x03, 0x00, 0x00, 0x00,                          // payload length 3
              0x08, 0x07, 0x06, 0x05, 0x04, 0x03, 0x02, 0x01,  // capture ns
              0x18, 0x17, 0x16, 0x15, 0x14, 0x13, 0x12, 0x11,  // send ns
              0x61, 0x48, 0x68, 0xE5,                          // CRC-32C 0xE5684861
              0xAA, 0xBB, 0xCC});                              // payload

TEST(Message, HeaderLayoutMatchesProtocolTable) {
  Bytes m(kExample.size());
  payload_area(m)[0] = std::byte{0xAA};
  payload_area(m)[1] = std::byte{0xBB};
  payload_area(m)[2] = std::byte{0xCC};
  const Result<std::size_t> r = seal_message(example_header(), m, 3);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.value, kExample.size());
  EXPECT_EQ(m, kExample);
}

TEST(Message, OpensTheTableExample) {
  MessageHeader h;
  ASSERT_EQ(open_message(kExample, h), Error::kOk);
  MessageHeader expected = example_header();
  expected.payload_length = 3;
  EXPECT_EQ(h, expected);
  EXPECT_EQ(message_payload(kExample).size(), 3u);
}

TEST(Message, SealRejectsBadArguments) {
  Bytes m(100);
  MessageHeader h = example_header();
  h.session = 0;
  EXPECT_EQ(seal_message(h, m, 3).error, Error::kBadArgument);
  h = example_header();
  h.source = kNoSource;
  EXPECT_EQ(seal_message(h, m, 3).error, Error::kBadArgument);
  h = example_header();
  h.capture_ns = h.send_ns + 1;
  EXPECT_EQ(seal_message(h, m, 3).error, Error::kBadArgument);
  h = example_header();
  h.type = static_cast<PayloadType>(7);
  EXPECT_EQ(seal_message(h, m, 3).error, Error::kBadArgument);
  EXPECT_EQ(seal_message(example_header(), std::span<std::byte>(m).first(46), 3).error,
            Error::kNoSpace);
  EXPECT_EQ(seal_message(example_header(), std::span<std::byte>(m).first(43), 0).error,
            Error::kNoSpace);
  EXPECT_TRUE(seal_message(example_header(), std::span<std::byte>(m).first(47), 3).ok());
}

TEST(Message, EveryByteFlipIsRejected) {
  for (std::size_t i = 0; i < kExample.size(); ++i) {
    for (int x : {0x01, 0x80, 0xFF}) {
      Bytes m = kExample;
      m[i] ^= static_cast<std::byte>(x);
      MessageHeader h;
      EXPECT_NE(open_message(m, h), Error::kOk) << "byte " << i << " xor " << x;
    }
  }
}

TEST(Message, TruncatedAndTrailing) {
  MessageHeader h;
  for (std::size_t n = 0; n < kExample.size(); ++n) {
    const Error e = open_message(std::span<const std::byte>(kExample).first(n), h);
    EXPECT_TRUE(e == Error::kTruncated || e == Error::kBadCrc) << n;
  }
  Bytes longer = kExample;
  longer.push_back(std::byte{0});
  EXPECT_EQ(open_message(longer, h), Error::kBadCrc);  // the CRC covers the bytes present
  // With a CRC that matches the longer buffer, the length mismatch itself is reported.
  reseal_crc(longer);
  EXPECT_EQ(open_message(longer, h), Error::kTrailingBytes);
  Bytes shorter = kExample;
  shorter.pop_back();
  reseal_crc(shorter);
  EXPECT_EQ(open_message(shorter, h), Error::kTruncated);
}

TEST(Message, FieldChecksBehindTheCrc) {
  MessageHeader h;
  auto altered = [](std::size_t offset, int value) {
    Bytes m = kExample;
    m[offset] = static_cast<std::byte>(value);
    reseal_crc(m);
    return m;
  };
  EXPECT_EQ(open_message(altered(msg_layout::kMagic, 0x57), h), Error::kBadMagic);
  EXPECT_EQ(open_message(altered(msg_layout::kVersion, 2), h), Error::kBadVersion);
  EXPECT_EQ(open_message(altered(msg_layout::kReserved, 1), h), Error::kReservedNonZero);
  EXPECT_EQ(open_message(altered(msg_layout::kType, 7), h), Error::kUnknownType);
  EXPECT_EQ(open_message(altered(msg_layout::kType, 255), h), Error::kUnknownType);
  Bytes m = kExample;
  store_u32(m.data() + msg_layout::kSession, 0);
  reseal_crc(m);
  EXPECT_EQ(open_message(m, h), Error::kBadValue);
  m = kExample;
  store_u16(m.data() + msg_layout::kSource, kNoSource);
  reseal_crc(m);
  EXPECT_EQ(open_message(m, h), Error::kBadValue);
  m = kExample;
  store_u64(m.data() + msg_layout::kCaptureNs, 0x1112131415161719ull);  // after send
  reseal_crc(m);
  EXPECT_EQ(open_message(m, h), Error::kBadValue);
}

TEST(Message, SenderNumbersMessagesAndWraps) {
  Sender s(7, 99, 0xFFFFFFFEu);
  Bytes m(kMessageHeaderSize + 4);
  MessageHeader h;
  const std::uint32_t expected[] = {0xFFFFFFFEu, 0xFFFFFFFFu, 0u, 1u};
  for (std::uint32_t seq : expected) {
    ASSERT_TRUE(s.seal(PayloadType::kCameraStatus, kBroadcast, 5, 6, m, 4).ok());
    ASSERT_EQ(open_message(m, h), Error::kOk);
    EXPECT_EQ(h.sequence, seq);
    EXPECT_EQ(h.source, 7);
    EXPECT_EQ(h.session, 99u);
    EXPECT_EQ(h.destination, kBroadcast);
  }
  // A failed seal does not use up a sequence number.
  EXPECT_FALSE(s.seal(PayloadType::kCameraStatus, 0, 7, 6, m, 4).ok());
  EXPECT_EQ(s.next_sequence(), 2u);
}

}  // namespace
}  // namespace vigil::wire::test
