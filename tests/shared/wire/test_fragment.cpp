// Fragmentation and reassembly: the fragment header's byte layout against a hand-written table
// (PROTOCOL.md 4.1, CRC from crc32c_reference.py), per-datagram integrity (every byte flip and
// every truncation rejected), shuffled / duplicated / lost / stale fragments, capacities and the
// reassembly timeout.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "shared/wire/reassembler.hpp"
#include "tests/shared/wire/wire_test_util.hpp"

namespace vigil::wire::test {
namespace {

// The 47-byte message of test_message.cpp's table, as one datagram.
const Bytes kMessage = bytes_of(
    {0x56, 0x49, 0x47, 0x4D, 0x01, 0x05, 0x02, 0x01, 0x04, 0x03, 0x00, 0x00, 0x0D, 0x0C, 0x0B, 0x0A,
     0x44, 0x33, 0x22, 0x11, 0x03, 0x00, 0x00, 0x00, 0x08, 0x07, 0x06, 0x05, 0x04, 0x03, 0x02, 0x01,
     0x18, 0x17, 0x16, 0x15, 0x14, 0x13, 0x12, 0x11, 0x61, 0x48, 0x68, 0xE5, 0xAA, 0xBB, 0xCC});

TEST(Fragment, HeaderLayoutMatchesProtocolTable) {
  Bytes expected = bytes_of({0x56, 0x49, 0x47, 0x44,    // magic "VIGD"
                             0x01, 0x00, 0x02, 0x01,    // version, reserved, source 0x0102
                             0x0D, 0x0C, 0x0B, 0x0A,    // session
                             0x44, 0x33, 0x22, 0x11,    // message sequence
                             0x2F, 0x00, 0x00, 0x00,    // message length 47
                             0x00, 0x00, 0x01, 0x00,    // index 0, count 1
                             0x2F, 0x00, 0x00, 0x00,    // stride 47, reserved
                             0x1E, 0x7E, 0xD6, 0xE1});  // CRC-32C 0xE1D67E1E
  expected.insert(expected.end(), kMessage.begin(), kMessage.end());
  Bytes d(kDefaultMaxDatagram);
  const Result<std::size_t> r = write_fragment(kMessage, 0, kDefaultMaxDatagram, d);
  ASSERT_TRUE(r.ok());
  d.resize(r.value);
  EXPECT_EQ(d, expected);
  FragmentHeader h;
  std::span<const std::byte> data;
  ASSERT_EQ(parse_fragment(d, h, data), Error::kOk);
  EXPECT_EQ(h.source, 0x0102);
  EXPECT_EQ(h.session, 0x0A0B0C0Du);
  EXPECT_EQ(h.sequence, 0x11223344u);
  EXPECT_EQ(h.count, 1);
  EXPECT_TRUE(std::equal(data.begin(), data.end(), kMessage.begin(), kMessage.end()));
}

TEST(Fragment, CountAndStride) {
  EXPECT_EQ(fragment_stride(kDefaultMaxDatagram), 1440u);
  EXPECT_EQ(fragment_stride(32), 0u);
  EXPECT_EQ(fragment_stride(100000), 65535u);
  EXPECT_EQ(fragment_count(44, 1472), 1u);
  EXPECT_EQ(fragment_count(1440, 1472), 1u);
  EXPECT_EQ(fragment_count(1441, 1472), 2u);
  EXPECT_EQ(fragment_count(43, 1472), 0u);       // shorter than a message header
  EXPECT_EQ(fragment_count(65535, 33), 65535u);  // stride 1: the most fragments there are
  EXPECT_EQ(fragment_count(65536, 33), 0u);
  EXPECT_EQ(fragment_count(65535 * 2, 34), 65535u);
  const Bytes m = depth_image_message(3, 1, 0, 1000000);
  EXPECT_EQ(m.size(), kMessageHeaderSize + 20 + 160 * 120 * 4 + 160 * 120 / 8);
  const std::vector<Bytes> d = fragments(m);
  ASSERT_EQ(d.size(), (m.size() + 1439) / 1440);
  for (std::size_t i = 0; i + 1 < d.size(); ++i)
    EXPECT_EQ(d[i].size(), kDefaultMaxDatagram);
  EXPECT_EQ(d.back().size(), 32 + m.size() - (d.size() - 1) * 1440);
  Bytes out(kDefaultMaxDatagram);
  EXPECT_EQ(write_fragment(m, d.size(), kDefaultMaxDatagram, out).error, Error::kBadArgument);
  EXPECT_EQ(write_fragment(m, 0, kDefaultMaxDatagram, std::span<std::byte>(out).first(1471)).error,
            Error::kNoSpace);
  Bytes not_sealed = m;
  not_sealed[0] = std::byte{0};
  EXPECT_EQ(write_fragment(not_sealed, 0, kDefaultMaxDatagram, out).error, Error::kBadArgument);
}

TEST(Fragment, EveryByteFlipAndEveryTruncationIsRejected) {
  const Bytes m = depth_image_message(3, 1, 0, 1000000, 20, 10);
  for (std::size_t max : {std::size_t{200}, kDefaultMaxDatagram}) {
    for (const Bytes& d : fragments(m, max)) {
      FragmentHeader h;
      std::span<const std::byte> data;
      ASSERT_EQ(parse_fragment(d, h, data), Error::kOk);
      for (std::size_t i = 0; i < d.size(); ++i) {
        for (int x : {0x01, 0x40, 0xFF}) {
          Bytes c = d;
          c[i] ^= static_cast<std::byte>(x);
          ASSERT_NE(parse_fragment(c, h, data), Error::kOk) << "byte " << i << " xor " << x;
        }
      }
      for (std::size_t n = 0; n < d.size(); ++n) {
        const Error e = parse_fragment(std::span<const std::byte>(d).first(n), h, data);
        ASSERT_EQ(e, Error::kTruncated) << n;
      }
      Bytes longer = d;
      longer.push_back(std::byte{0});
      EXPECT_EQ(parse_fragment(longer, h, data), Error::kTrailingBytes);
    }
  }
}

TEST(Fragment, GeometryAndReservedChecks) {
  const Bytes m = depth_image_message(3, 1, 0, 1000000, 20, 10);
  const std::vector<Bytes> d = fragments(m, 200);
  ASSERT_GT(d.size(), 2u);
  FragmentHeader h;
  std::span<const std::byte> data;
  auto altered = [&](std::size_t offset, std::uint16_t v) {
    Bytes c = d[1];
    store_u16(c.data() + offset, v);
    reseal_fragment_crc(c);
    return parse_fragment(c, h, data);
  };
  EXPECT_EQ(altered(frag_layout::kIndex, static_cast<std::uint16_t>(d.size())), Error::kBadValue);
  EXPECT_EQ(altered(frag_layout::kCount, 0), Error::kBadValue);
  EXPECT_EQ(altered(frag_layout::kCount, static_cast<std::uint16_t>(d.size() + 1)),
            Error::kBadValue);
  EXPECT_EQ(altered(frag_layout::kStride, 0), Error::kBadValue);
  EXPECT_EQ(altered(frag_layout::kStride, 100), Error::kBadValue);       // ceil(len/100) != count
  EXPECT_EQ(altered(frag_layout::kStride, 167), Error::kTrailingBytes);  // same count, shorter
  EXPECT_EQ(altered(frag_layout::kReserved16, 1), Error::kReservedNonZero);
  Bytes c = d[1];
  c[frag_layout::kReserved8] = std::byte{1};
  reseal_fragment_crc(c);
  EXPECT_EQ(parse_fragment(c, h, data), Error::kReservedNonZero);
  c = d[1];
  store_u32(c.data() + frag_layout::kMessageLength, 43);
  reseal_fragment_crc(c);
  EXPECT_EQ(parse_fragment(c, h, data), Error::kBadValue);
  c = d[1];
  c[frag_layout::kVersion] = std::byte{2};
  EXPECT_EQ(parse_fragment(c, h, data), Error::kBadVersion);
}

struct Reasm {
  Bytes buffer = Bytes(64 * 1024);
  std::vector<std::uint64_t> bits = std::vector<std::uint64_t>(2);  // 128 fragments
  Reassembler r{buffer, bits};

  Reassembler::AddResult add(const Bytes& datagram, std::uint64_t now = 0) {
    FragmentHeader h;
    std::span<const std::byte> data;
    EXPECT_EQ(parse_fragment(datagram, h, data), Error::kOk);
    return r.add(h, data, now);
  }
};

TEST(Reassembler, ShuffledFragmentsRebuildTheMessage) {
  std::mt19937 rng(4);
  Reasm ra;
  for (std::uint32_t seq = 0; seq < 10; ++seq) {
    const Bytes m = depth_image_message(3, 1, seq, 1000000 + seq, 40, 30);  // ~5 KB
    std::vector<Bytes> d = fragments(m, 300);
    std::shuffle(d.begin(), d.end(), rng);
    for (std::size_t i = 0; i < d.size(); ++i) {
      const Reassembler::AddResult a = ra.add(d[i]);
      EXPECT_FALSE(a.dropped_incomplete);
      ASSERT_EQ(a.outcome, i + 1 == d.size() ? Reassembler::Outcome::kComplete
                                             : Reassembler::Outcome::kPending);
    }
    const std::span<const std::byte> got = ra.r.message();
    ASSERT_TRUE(std::equal(got.begin(), got.end(), m.begin(), m.end()));
  }
}

TEST(Reassembler, DuplicatesLossAndStaleFragments) {
  Reasm ra;
  const std::vector<Bytes> a = fragments(depth_image_message(3, 1, 5, 100, 40, 30), 300);
  const std::vector<Bytes> b = fragments(depth_image_message(3, 1, 6, 200, 40, 30), 300);
  EXPECT_EQ(ra.add(a[0]).outcome, Reassembler::Outcome::kPending);
  EXPECT_EQ(ra.add(a[0]).outcome, Reassembler::Outcome::kDuplicate);
  EXPECT_EQ(ra.add(a[2]).outcome, Reassembler::Outcome::kPending);
  // A fragment of the next message drops the incomplete one (a[1] was lost).
  const Reassembler::AddResult s = ra.add(b[3]);
  EXPECT_EQ(s.outcome, Reassembler::Outcome::kPending);
  EXPECT_TRUE(s.dropped_incomplete);
  EXPECT_EQ(ra.add(a[1]).outcome, Reassembler::Outcome::kStale);
  for (std::size_t i = 0; i < b.size(); ++i) {
    if (i == 3) continue;
    ra.add(b[i]);
  }
  ASSERT_FALSE(ra.r.message().empty());
  EXPECT_EQ(ra.add(b[0]).outcome, Reassembler::Outcome::kDuplicate);  // after completion too
  EXPECT_EQ(ra.add(a[4]).outcome, Reassembler::Outcome::kStale);
  EXPECT_FALSE(ra.r.message().empty());  // a stale fragment does not disturb the result
}

TEST(Reassembler, CapacityAndTimeout) {
  Reasm ra;
  const Bytes big = depth_image_message(3, 1, 1, 100, 200, 100);  // 82 KB > 64 KB buffer
  EXPECT_EQ(ra.add(fragments(big)[0]).outcome, Reassembler::Outcome::kTooLarge);
  const std::vector<Bytes> many = fragments(depth_image_message(3, 1, 2, 100, 40, 30), 60);
  ASSERT_GT(many.size(), 128u);  // more fragments than the bitmap holds
  EXPECT_EQ(ra.add(many[0]).outcome, Reassembler::Outcome::kTooLarge);

  const std::vector<Bytes> d = fragments(depth_image_message(3, 1, 3, 100, 40, 30), 300);
  EXPECT_EQ(ra.add(d[0], 1000).outcome, Reassembler::Outcome::kPending);
  EXPECT_FALSE(ra.r.expire(1500, 500));  // not older than the timeout yet
  EXPECT_TRUE(ra.r.expire(1501, 500));
  EXPECT_FALSE(ra.r.pending());
  EXPECT_FALSE(ra.r.expire(5000, 500));  // nothing left to expire
  // The same message starts afresh after the timeout and completes.
  for (const Bytes& f : d)
    ra.add(f, 6000);
  EXPECT_FALSE(ra.r.message().empty());
}

TEST(Reassembler, InconsistentFragmentsAreRefused) {
  Reasm ra;
  const Bytes m = depth_image_message(3, 1, 3, 100, 40, 30);
  const std::vector<Bytes> d300 = fragments(m, 300);
  const std::vector<Bytes> d400 = fragments(m, 400);  // same message, other stride
  EXPECT_EQ(ra.add(d300[0]).outcome, Reassembler::Outcome::kPending);
  EXPECT_EQ(ra.add(d400[1]).outcome, Reassembler::Outcome::kInconsistent);
  // Direct callers that skip parse_fragment cannot make the copy leave the buffer.
  FragmentHeader h;
  std::span<const std::byte> data;
  ASSERT_EQ(parse_fragment(d300[1], h, data), Error::kOk);
  EXPECT_EQ(ra.r.add(h, data.first(data.size() - 1), 0).outcome,
            Reassembler::Outcome::kInconsistent);
  h.index = h.count;
  EXPECT_EQ(ra.r.add(h, data, 0).outcome, Reassembler::Outcome::kInconsistent);
}

}  // namespace
}  // namespace vigil::wire::test
