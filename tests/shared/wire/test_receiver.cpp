// The receiver's black-channel checks (PROTOCOL.md section 6): each of IEC 61784-3's faults —
// corruption, repetition, loss, insertion, wrong order, delay, masquerade — is detected and
// counted, plus truncation, oversize, garbage and sender restarts; and a randomly faulty channel
// never lets a wrong, repeated or reordered message through.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <memory>
#include <random>

#include "shared/wire/receiver.hpp"
#include "shared/wire/sequence.hpp"
#include "tests/shared/wire/wire_test_util.hpp"

namespace vigil::wire::test {
namespace {

using Ep = FixedEndpoint<128 * 1024, 256>;
constexpr std::uint64_t kMs = 1000000;

void expect_consistent(const LinkStats& s) {
  EXPECT_EQ(s.datagrams, s.fragments_stored + s.messages_accepted + s.rejected());
}

struct Link {
  std::unique_ptr<Ep> ep;
  explicit Link(EndpointConfig c = camera_endpoint(3)) : ep(std::make_unique<Ep>(c)) {}
  ~Link() { expect_consistent(ep->stats()); }

  // Sends every fragment; returns the reception of the last one.
  Reception send(const Bytes& message, std::uint64_t now, std::size_t max = kDefaultMaxDatagram) {
    Reception r;
    for (const Bytes& d : fragments(message, max))
      r = ep->receive(d, now);
    return r;
  }
  const LinkStats& stats() const { return ep->stats(); }
};

TEST(Receiver, AcceptsAnInOrderStream) {
  Link l;
  for (std::uint32_t seq = 0; seq < 5; ++seq) {
    const Bytes m = depth_image_message(3, 1, seq, 100 * kMs + seq);
    const Reception r = l.send(m, 100 * kMs + seq);
    ASSERT_TRUE(r.message) << to_string(r.fault);
    EXPECT_EQ(r.header.sequence, seq);
    EXPECT_EQ(r.lost_before, 0u);
    EXPECT_TRUE(
        std::equal(r.payload.begin(), r.payload.end(), m.begin() + kMessageHeaderSize, m.end()));
    // The payload decodes into the caller's fixed buffers.
    RawImageInfo info;
    std::vector<float> range(160 * 120);
    std::vector<std::uint8_t> valid(160 * 120);
    EXPECT_EQ(decode_raw_image(r.payload, l.ep->config().limits, info, range, valid, {}),
              Error::kOk);
    EXPECT_EQ(info.frame.frame_number, seq);
  }
  EXPECT_EQ(l.stats().messages_accepted, 5u);
  EXPECT_EQ(l.stats().rejected(), 0u);
  EXPECT_TRUE(l.ep->has_accepted());
  EXPECT_EQ(l.ep->last_sequence(), 4u);
}

TEST(Receiver, Corruption) {
  Link l;
  const Bytes m = distance_message(3, 1, 0, 10 * kMs);
  Bytes d = fragments(m)[0];
  for (std::size_t i = 0; i < d.size(); ++i) {
    Bytes c = d;
    c[i] ^= std::byte{0x04};
    const Reception r = l.ep->receive(c, 10 * kMs);
    EXPECT_FALSE(r.message);
    EXPECT_NE(r.fault, Fault::kNone) << "byte " << i;
  }
  EXPECT_EQ(l.stats().rejected(), d.size());
  EXPECT_GE(l.stats().corrupted, d.size() - 15);  // magic, version, geometry: checked before
  EXPECT_EQ(l.stats().messages_accepted, 0u);
  // The intact datagram is still accepted: corrupt copies changed no state.
  EXPECT_TRUE(l.ep->receive(d, 10 * kMs).message);
}

TEST(Receiver, CorruptMessageWithIntactFragments) {
  // Fragments intact but the message CRC wrong (a sender fault behind the datagram CRC).
  Link l;
  Bytes m = distance_message(3, 1, 0, 10 * kMs);
  m.back() ^= std::byte{1};
  const Reception r = l.send(m, 10 * kMs);
  EXPECT_EQ(r.fault, Fault::kCorrupted);
  EXPECT_EQ(r.error, Error::kBadCrc);
  EXPECT_EQ(l.stats().corrupted, 1u);
}

TEST(Receiver, Repetition) {
  Link l;
  const Bytes d = fragments(distance_message(3, 1, 7, 10 * kMs))[0];
  EXPECT_TRUE(l.ep->receive(d, 10 * kMs).message);
  EXPECT_EQ(l.ep->receive(d, 10 * kMs).fault, Fault::kRepetition);
  const Bytes big = depth_image_message(3, 1, 8, 10 * kMs);
  EXPECT_TRUE(l.send(big, 10 * kMs).message);
  const std::size_t n = fragments(big).size();
  EXPECT_EQ(l.send(big, 10 * kMs).fault, Fault::kRepetition);  // the whole message again
  EXPECT_EQ(l.stats().repetitions, 1u + n);
  EXPECT_EQ(l.stats().messages_accepted, 2u);
}

TEST(Receiver, DuplicateFragment) {
  Link l;
  const std::vector<Bytes> d = fragments(depth_image_message(3, 1, 0, 10 * kMs));
  EXPECT_EQ(l.ep->receive(d[0], 10 * kMs).fault, Fault::kNone);
  EXPECT_EQ(l.ep->receive(d[0], 10 * kMs).fault, Fault::kDuplicateFragment);
  Reception r;
  for (std::size_t i = 1; i < d.size(); ++i)
    r = l.ep->receive(d[i], 10 * kMs);
  EXPECT_TRUE(r.message);
  EXPECT_EQ(l.stats().duplicate_fragments, 1u);
}

TEST(Receiver, LossOfMessagesAndOfFragments) {
  Link l;
  EXPECT_TRUE(l.send(distance_message(3, 1, 0, 10 * kMs), 10 * kMs).message);
  EXPECT_TRUE(l.send(distance_message(3, 1, 1, 11 * kMs), 11 * kMs).message);
  const Reception r = l.send(distance_message(3, 1, 4, 12 * kMs), 12 * kMs);
  ASSERT_TRUE(r.message);
  EXPECT_EQ(r.lost_before, 2u);
  EXPECT_EQ(l.stats().lost_messages, 2u);

  // A message with a missing fragment is dropped when the next message starts, and its sequence
  // number shows up as lost.
  std::vector<Bytes> d = fragments(depth_image_message(3, 1, 5, 13 * kMs));
  d.erase(d.begin() + 3);
  for (const Bytes& f : d)
    EXPECT_FALSE(l.ep->receive(f, 13 * kMs).message);
  const Reception n = l.send(distance_message(3, 1, 6, 14 * kMs), 14 * kMs);
  ASSERT_TRUE(n.message);
  EXPECT_EQ(n.lost_before, 1u);
  EXPECT_EQ(l.stats().incomplete_messages, 1u);
  EXPECT_EQ(l.stats().lost_messages, 3u);
}

TEST(Receiver, ReassemblyTimeoutUsesTheCallersClock) {
  EndpointConfig c = camera_endpoint(3);
  c.reassembly_timeout_ns = 50 * kMs;
  Link l(c);
  std::vector<Bytes> d = fragments(depth_image_message(3, 1, 0, 10 * kMs));
  for (std::size_t i = 0; i + 1 < d.size(); ++i)
    l.ep->receive(d[i], 10 * kMs);
  l.ep->poll(60 * kMs);  // exactly the timeout: kept
  EXPECT_EQ(l.stats().incomplete_messages, 0u);
  l.ep->poll(60 * kMs + 1);
  EXPECT_EQ(l.stats().incomplete_messages, 1u);
  // The late last fragment cannot complete the dropped message: it starts a new reassembly,
  // which times out in turn.
  EXPECT_FALSE(l.ep->receive(d.back(), 61 * kMs).message);
  l.ep->poll(200 * kMs);
  EXPECT_EQ(l.stats().incomplete_messages, 2u);
  EXPECT_EQ(l.stats().messages_accepted, 0u);
  // Receiver::poll reaches the endpoints too.
  Endpoint* eps[] = {l.ep.get()};
  Receiver rx(eps);
  for (std::size_t i = 0; i + 1 < d.size(); ++i)
    rx.receive(0, d[i], 300 * kMs);
  rx.poll(350 * kMs);
  EXPECT_EQ(l.stats().incomplete_messages, 2u);
  rx.poll(351 * kMs);
  EXPECT_EQ(l.stats().incomplete_messages, 3u);
}

TEST(Receiver, Insertion) {
  Link l;
  Endpoint* eps[] = {l.ep.get()};
  Receiver rx(eps);
  const Bytes d = fragments(distance_message(3, 1, 0, 10 * kMs))[0];
  EXPECT_EQ(rx.receive(Receiver::kUnknownEndpoint, d, 10 * kMs).fault, Fault::kInsertion);
  EXPECT_EQ(rx.receive(1, d, 10 * kMs).fault, Fault::kInsertion);
  EXPECT_EQ(rx.unknown_endpoint_datagrams(), 2u);
  EXPECT_EQ(l.stats().datagrams, 0u);  // never reached the endpoint

  // For another receiver.
  EXPECT_EQ(l.send(distance_message(3, 1, 1, 10 * kMs, 1.0f, 9), 10 * kMs).fault,
            Fault::kInsertion);
  // A type this endpoint does not expect (robot state is gateway -> camera).
  Bytes m(200);
  const double q[] = {0.1, 0.2};
  const Result<std::size_t> p = encode_robot_state({1, 2, 2}, q, payload_area(m));
  Sender s(3, 1, 2);
  const Result<std::size_t> sealed = s.seal(PayloadType::kRobotState, 0, 5, 10 * kMs, m, p.value);
  m.resize(sealed.value);
  EXPECT_EQ(l.send(m, 10 * kMs).fault, Fault::kInsertion);
  EXPECT_EQ(l.stats().insertions, 2u);
  // Broadcast and our own id are accepted.
  EXPECT_TRUE(l.send(distance_message(3, 1, 3, 10 * kMs, 1.0f, kBroadcast), 10 * kMs).message);
  EXPECT_TRUE(rx.receive(0, fragments(distance_message(3, 1, 4, 10 * kMs))[0], 10 * kMs).message);
}

TEST(Receiver, WrongOrder) {
  Link l;
  EXPECT_TRUE(l.send(distance_message(3, 1, 10, 10 * kMs), 10 * kMs).message);
  EXPECT_EQ(l.send(distance_message(3, 1, 9, 10 * kMs), 10 * kMs).fault, Fault::kWrongOrder);
  EXPECT_EQ(l.send(distance_message(3, 1, 10u - 0x7FFFFFFFu, 10 * kMs), 10 * kMs).fault,
            Fault::kWrongOrder);
  EXPECT_EQ(l.stats().wrong_order, 2u);
  // Wrap-around is not a reordering: 0xFFFFFFFF -> 0.
  Link w;
  EXPECT_TRUE(w.send(distance_message(3, 1, 0xFFFFFFFFu, 10 * kMs), 10 * kMs).message);
  const Reception r = w.send(distance_message(3, 1, 0, 10 * kMs), 10 * kMs);
  EXPECT_TRUE(r.message);
  EXPECT_EQ(r.lost_before, 0u);
}

TEST(Receiver, WrongOrderAcrossMessagesInFlight) {
  // Fragments of message 1 arriving after message 2 started are stale.
  Link l;
  const std::vector<Bytes> a = fragments(depth_image_message(3, 1, 1, 10 * kMs));
  const std::vector<Bytes> b = fragments(depth_image_message(3, 1, 2, 10 * kMs));
  l.ep->receive(a[0], 10 * kMs);
  l.ep->receive(b[0], 10 * kMs);
  EXPECT_EQ(l.ep->receive(a[1], 10 * kMs).fault, Fault::kWrongOrder);
  Reception r;
  for (std::size_t i = 1; i < b.size(); ++i)
    r = l.ep->receive(b[i], 10 * kMs);
  EXPECT_TRUE(r.message);
  EXPECT_EQ(r.lost_before, 0u);  // first message of the link: no baseline yet
  EXPECT_EQ(l.stats().incomplete_messages, 1u);
}

TEST(Receiver, Delay) {
  EndpointConfig c = camera_endpoint(3);
  c.max_send_age_ns = 20 * kMs;
  c.max_capture_age_ns = 40 * kMs;
  c.max_clock_ahead_ns = 2 * kMs;
  Link l(c);
  const std::uint64_t now = 1000 * kMs;
  EXPECT_TRUE(l.send(distance_message(3, 1, 0, now - 20 * kMs), now).message);  // at the bound
  const Reception late = l.send(distance_message(3, 1, 1, now - 20 * kMs - 1), now);
  EXPECT_EQ(late.fault, Fault::kDelay);
  // Valid but for its time: the caller learns who sent it (a sender that cannot date its
  // messages yet is told the time: PROTOCOL.md 5.8).
  EXPECT_TRUE(late.timing_only);
  EXPECT_FALSE(late.message);
  EXPECT_EQ(late.header.source, 3u);
  EXPECT_EQ(late.header.sequence, 1u);
  EXPECT_EQ(l.send(distance_message(3, 1, 2, now + 2 * kMs + 1), now).fault, Fault::kDelay);
  EXPECT_TRUE(l.send(distance_message(3, 1, 3, now + 2 * kMs), now).message);
  // Capture too old although sent recently.
  Bytes m(kMessageHeaderSize + kMinimumDistanceSize);
  MinimumDistance d;
  d.distance = 1.0f;
  d.detected_distance = 1.0f;
  encode_minimum_distance(d, payload_area(m));
  Sender s(3, 1, 4);
  ASSERT_TRUE(s.seal(PayloadType::kMinimumDistance, 0, now - 41 * kMs, now - 1 * kMs, m,
                     kMinimumDistanceSize)
                  .ok());
  EXPECT_EQ(l.send(m, now).fault, Fault::kDelay);
  // ... also when the send time is ahead of the receiver's clock within the tolerance.
  Sender s5(3, 1, 5);
  ASSERT_TRUE(s5.seal(PayloadType::kMinimumDistance, 0, now - 41 * kMs, now + 1 * kMs, m,
                      kMinimumDistanceSize)
                  .ok());
  EXPECT_EQ(l.send(m, now).fault, Fault::kDelay);
  EXPECT_EQ(l.stats().delayed, 4u);
  // Delayed messages are not accepted, so the next one counts them as lost.
  const Reception r = l.send(distance_message(3, 1, 6, now), now);
  ASSERT_TRUE(r.message);
  EXPECT_EQ(r.lost_before, 2u);
}

TEST(Receiver, Masquerade) {
  Link l;  // endpoint of camera 3
  const std::vector<Bytes> own = fragments(depth_image_message(3, 1, 0, 10 * kMs));
  const std::vector<Bytes> other = fragments(depth_image_message(4, 1, 0, 10 * kMs));
  // Camera 4's datagrams arriving on camera 3's endpoint, interleaved with camera 3's own.
  Reception r;
  for (std::size_t i = 0; i < own.size(); ++i) {
    EXPECT_EQ(l.ep->receive(other[i], 10 * kMs).fault, Fault::kMasquerade);
    r = l.ep->receive(own[i], 10 * kMs);
  }
  EXPECT_TRUE(r.message);  // masquerading datagrams did not disturb the reassembly
  EXPECT_EQ(l.stats().masquerades, own.size());

  // Fragment header rewritten to the right source, message header still saying camera 4.
  Bytes d = fragments(distance_message(4, 1, 1, 10 * kMs))[0];
  store_u16(d.data() + frag_layout::kSource, 3);
  reseal_fragment_crc(d);
  EXPECT_EQ(l.ep->receive(d, 10 * kMs).fault, Fault::kMasquerade);
}

TEST(Receiver, SenderRestartWithANewSession) {
  Link l;
  EXPECT_TRUE(l.send(distance_message(3, 1, 500, 10 * kMs), 10 * kMs).message);
  const Reception r = l.send(distance_message(3, 2, 0, 20 * kMs), 20 * kMs);
  ASSERT_TRUE(r.message);
  EXPECT_TRUE(r.session_restart);
  EXPECT_EQ(l.stats().session_restarts, 1u);
  // A late message of the old session (older in time) is not a restart: wrong order, for its
  // time stamp alone (a restarted sender not yet told the time looks the same).
  const Reception old = l.send(distance_message(3, 1, 501, 15 * kMs), 20 * kMs);
  EXPECT_EQ(old.fault, Fault::kWrongOrder);
  EXPECT_TRUE(old.timing_only);
  EXPECT_TRUE(l.send(distance_message(3, 2, 1, 21 * kMs), 21 * kMs).message);
  // Wrong order within a session is not about time.
  const Reception repeated = l.send(distance_message(3, 2, 0, 22 * kMs), 22 * kMs);
  EXPECT_EQ(repeated.fault, Fault::kWrongOrder);
  EXPECT_FALSE(repeated.timing_only);
  EXPECT_EQ(l.ep->last_session(), 2u);
}

TEST(Receiver, TruncatedOversizeAndGarbage) {
  EndpointConfig c = camera_endpoint(3);
  c.limits.max_width = 100;  // smaller than the 160 x 120 test image
  Link l(c);
  const Bytes d = fragments(distance_message(3, 1, 0, 10 * kMs))[0];
  EXPECT_EQ(l.ep->receive(std::span<const std::byte>(d).first(d.size() - 1), 10 * kMs).fault,
            Fault::kTruncated);
  EXPECT_EQ(l.ep->receive(std::span<const std::byte>(d).first(10), 10 * kMs).fault,
            Fault::kTruncated);
  EXPECT_EQ(l.ep->receive({}, 10 * kMs).fault, Fault::kTruncated);
  EXPECT_EQ(l.stats().truncated, 3u);
  Bytes huge(kDefaultMaxDatagram + 1);
  EXPECT_EQ(l.ep->receive(huge, 10 * kMs).fault, Fault::kOversize);
  // Payload above the configured capacity (image too wide).
  EXPECT_EQ(l.send(depth_image_message(3, 1, 1, 10 * kMs), 10 * kMs).fault, Fault::kOversize);
  // Message longer than the endpoint's buffer.
  const Bytes big = depth_image_message(3, 1, 2, 10 * kMs, 400, 100);
  ASSERT_GT(big.size(), 128u * 1024);
  EXPECT_EQ(l.ep->receive(fragments(big)[0], 10 * kMs).fault, Fault::kOversize);
  // Garbage of every size up to a datagram.
  std::mt19937 rng(2);
  for (int t = 0; t < 2000; ++t) {
    Bytes g(rng() % (kDefaultMaxDatagram + 1));
    for (auto& b : g)
      b = static_cast<std::byte>(rng());
    if (t % 2 == 0 && g.size() >= 8) std::copy(d.begin(), d.begin() + 8, g.begin());  // magic
    const Reception r = l.ep->receive(g, 10 * kMs);
    EXPECT_FALSE(r.message);
    EXPECT_NE(r.fault, Fault::kNone);
  }
  // A message whose payload breaks its layout (NaN distance) behind valid CRCs.
  Bytes m(kMessageHeaderSize + kMinimumDistanceSize);
  MinimumDistance md;
  encode_minimum_distance(md, payload_area(m));
  store_f32(payload_area(m).data() + 12, std::numeric_limits<float>::quiet_NaN());
  Sender s(3, 1, 3);
  ASSERT_TRUE(s.seal(PayloadType::kMinimumDistance, 0, 1, 2, m, kMinimumDistanceSize).ok());
  const Reception r = l.send(m, 10 * kMs);
  EXPECT_EQ(r.fault, Fault::kMalformed);
  EXPECT_EQ(r.error, Error::kBadValue);
  EXPECT_EQ(l.stats().messages_accepted, 0u);
}

// A channel that drops, duplicates, reorders, corrupts, truncates and inserts garbage. Whatever
// arrives, every delivered message is byte-identical to the one sent with that sequence number,
// sequence numbers strictly increase, and delivered + lost accounts for every number in between.
TEST(Receiver, RandomlyFaultyChannel) {
  std::mt19937 rng(12345);
  EndpointConfig c = camera_endpoint(3);
  c.reassembly_timeout_ns = 30 * kMs;
  Link l(c);
  std::map<std::uint32_t, Bytes> sent;
  std::vector<Bytes> channel;
  std::uint64_t now = 1000 * kMs;
  std::uint32_t delivered = 0, last_seq = 0, first_seq = 0;
  bool any = false;
  for (std::uint32_t seq = 0; seq < 400; ++seq) {
    now += kMs;
    const Bytes m = seq % 5 == 0
                        ? depth_image_message(3, 1, seq, now, 40, 30)
                        : distance_message(3, 1, seq, now, 0.01f * static_cast<float>(seq));
    sent[seq] = m;
    for (Bytes d : fragments(m, 400)) {
      const auto roll = static_cast<unsigned>(rng() % 100);
      if (roll < 5) continue;                                                         // lost
      if (roll < 10) d[rng() % d.size()] ^= static_cast<std::byte>(1 + rng() % 255);  // corrupt
      if (roll >= 10 && roll < 13) d.resize(rng() % d.size());                        // truncated
      channel.push_back(d);
      if (roll >= 13 && roll < 18) channel.push_back(d);  // duplicated
      if (roll >= 18 && roll < 20) {                      // garbage inserted
        Bytes g(rng() % 300);
        for (auto& b : g)
          b = static_cast<std::byte>(rng());
        channel.push_back(g);
      }
    }
    // Reorder: deliver a random part of what is queued, in random order.
    std::shuffle(channel.begin(), channel.end(), rng);
    const std::size_t deliver = channel.size() - std::min<std::size_t>(channel.size(), rng() % 3);
    for (std::size_t i = 0; i < deliver; ++i) {
      const Reception r = l.ep->receive(channel[i], now);
      if (!r.message) continue;
      const Bytes& original = sent.at(r.header.sequence);
      ASSERT_TRUE(std::equal(r.payload.begin(), r.payload.end(),
                             original.begin() + kMessageHeaderSize, original.end()));
      if (any) {
        ASSERT_TRUE(sequence_newer(r.header.sequence, last_seq));
      } else {
        first_seq = r.header.sequence;
      }
      any = true;
      last_seq = r.header.sequence;
      ++delivered;
    }
    channel.erase(channel.begin(), channel.begin() + static_cast<std::ptrdiff_t>(deliver));
  }
  const LinkStats& s = l.stats();
  EXPECT_EQ(delivered, s.messages_accepted);
  EXPECT_EQ(std::uint64_t{delivered} + s.lost_messages, std::uint64_t{last_seq - first_seq + 1});
  EXPECT_GT(delivered, 200u);  // the channel is bad, not hopeless
  EXPECT_GT(s.corrupted, 0u);
  EXPECT_GT(s.truncated, 0u);
  EXPECT_GT(s.repetitions + s.duplicate_fragments, 0u);
  EXPECT_GT(s.wrong_order, 0u);
  EXPECT_GT(s.incomplete_messages, 0u);
  EXPECT_GT(s.malformed, 0u);
}

}  // namespace
}  // namespace vigil::wire::test
