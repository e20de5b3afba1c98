// E2EChecker: every fault of IEC 61784-3's list on one message — corruption, masquerade,
// repetition, loss, wrong order, delay/loss of link (timeout) — detected, counted, and the
// frame rejected; each frame counted exactly once.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <stdexcept>

#include "shared/controller/crc8.hpp"
#include "shared/controller/e2e.hpp"

namespace vigil::ctl {
namespace {

constexpr std::uint16_t kId = 0x5610;
constexpr std::uint64_t kMs = 1'000'000;

CanFrame payload(std::uint8_t v) {
  CanFrame f;
  f.id = 0x100;
  f.dlc = 8;
  f.data = {0, 0, v, 0x11, 0x22, 0x33, 0x44, 0x55};
  return f;
}

E2EConfig config(std::uint64_t timeout_ns = 30 * kMs) {
  E2EConfig c;
  c.data_id = kId;
  c.max_delta = 3;
  c.timeout_ns = timeout_ns;
  return c;
}

void expect_counted_once(const E2EStats& s) {
  EXPECT_EQ(s.frames, s.accepted + s.rejected());
}

TEST(E2E, CrcCoversDataIdLowByteFirstThenBytes1To7) {
  CanFrame f = payload(9);
  e2e_protect(f, kId, 5);
  const std::array<std::uint8_t, 9> bytes{0x10, 0x56, 0x05, 9, 0x11, 0x22, 0x33, 0x44, 0x55};
  EXPECT_EQ(f.data[0], crc8(bytes));
  EXPECT_EQ(e2e_counter(f), 5);
}

TEST(E2E, SenderStepsCounterModulo16) {
  E2ESender s(kId, 14);
  std::array<std::uint8_t, 4> got{};
  for (auto& g : got) {
    CanFrame f = payload(1);
    s.protect(f);
    g = e2e_counter(f);
  }
  EXPECT_EQ(got, (std::array<std::uint8_t, 4>{14, 15, 0, 1}));
}

TEST(E2E, AcceptsAGoodSequenceAcrossTheWrap) {
  E2ESender s(kId, 10);
  E2EChecker c(config());
  for (int i = 0; i < 40; ++i) {
    CanFrame f = payload(static_cast<std::uint8_t>(i));
    s.protect(f);
    const E2ECheck r = c.check(f, static_cast<std::uint64_t>(i) * 10 * kMs);
    ASSERT_TRUE(r.ok()) << i << " " << to_string(r.fault);
    EXPECT_EQ(r.initial, i == 0);
    EXPECT_EQ(r.lost_before, 0);
  }
  EXPECT_EQ(c.stats().accepted, 40u);
  EXPECT_EQ(c.stats().rejected(), 0u);
}

TEST(E2E, CorruptionOfAnyBitIsRejected) {
  E2ESender s(kId);
  E2EChecker c(config(0));
  CanFrame first = payload(0);
  s.protect(first);
  ASSERT_TRUE(c.check(first, 0).ok());
  CanFrame good = payload(7);
  s.protect(good);
  int n = 0;
  for (int byte = 0; byte < 8; ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      CanFrame bad = good;
      bad.data[byte] ^= static_cast<std::uint8_t>(1u << bit);
      EXPECT_EQ(c.check(bad, 0).fault, E2EFault::kCorrupted) << byte << ":" << bit;
      ++n;
    }
  }
  EXPECT_EQ(c.stats().corrupted, static_cast<std::uint64_t>(n));
  EXPECT_TRUE(c.check(good, 0).ok());  // the checker was not disturbed
  expect_counted_once(c.stats());
}

TEST(E2E, WrongLengthRemoteAndExtendedAreLengthFaults) {
  E2EChecker c(config(0));
  CanFrame f = payload(1);
  e2e_protect(f, kId, 0);
  CanFrame short_frame = f;
  short_frame.dlc = 7;
  CanFrame remote = f;
  remote.remote = true;
  CanFrame ext = f;
  ext.extended = true;
  EXPECT_EQ(c.check(short_frame, 0).fault, E2EFault::kLength);
  EXPECT_EQ(c.check(remote, 0).fault, E2EFault::kLength);
  EXPECT_EQ(c.check(ext, 0).fault, E2EFault::kLength);
  EXPECT_EQ(c.stats().length_errors, 3u);
  expect_counted_once(c.stats());
}

TEST(E2E, MasqueradeFromAKnownSourceAndFromAnUnknownOne) {
  const std::array<std::uint16_t, 2> foreign{0x5710, 0x5611};  // another cell; another message
  E2EConfig cfg = config(0);
  cfg.foreign_data_ids = foreign;
  E2EChecker c(cfg);
  CanFrame other_cell = payload(3);
  e2e_protect(other_cell, 0x5710, 0);
  EXPECT_EQ(c.check(other_cell, 0).fault, E2EFault::kMasquerade);
  CanFrame other_msg = payload(3);
  e2e_protect(other_msg, 0x5611, 0);
  EXPECT_EQ(c.check(other_msg, 0).fault, E2EFault::kMasquerade);
  CanFrame unknown = payload(3);
  e2e_protect(unknown, 0x1234, 0);  // a source nobody told us about: still rejected
  EXPECT_EQ(c.check(unknown, 0).fault, E2EFault::kCorrupted);
  EXPECT_EQ(c.stats().masquerades, 2u);
  EXPECT_EQ(c.stats().corrupted, 1u);
  EXPECT_EQ(c.stats().accepted, 0u);
  expect_counted_once(c.stats());
}

TEST(E2E, RepetitionIsRejectedAndDoesNotRefreshTheTimeout) {
  E2ESender s(kId);
  E2EChecker c(config(30 * kMs));
  CanFrame f = payload(1);
  s.protect(f);
  ASSERT_TRUE(c.check(f, 0).ok());
  for (int i = 1; i <= 5; ++i) {
    EXPECT_EQ(c.check(f, static_cast<std::uint64_t>(i) * 10 * kMs).fault, E2EFault::kRepetition);
  }
  // From 40 ms on the checker has timed out, and a frozen sender's frame is still a repetition.
  EXPECT_EQ(c.stats().repetitions, 5u);
  EXPECT_TRUE(c.timed_out());
  EXPECT_EQ(c.stats().timeouts, 1u);
  expect_counted_once(c.stats());
}

TEST(E2E, LossWithinTheBoundIsCountedBeyondItRejected) {
  E2ESender s(kId);
  E2EChecker c(config(0));
  auto next = [&] {
    CanFrame f = payload(2);
    s.protect(f);
    return f;
  };
  ASSERT_TRUE(c.check(next(), 0).ok());
  next();  // lost
  const E2ECheck one_lost = c.check(next(), 0);
  EXPECT_TRUE(one_lost.ok());
  EXPECT_EQ(one_lost.lost_before, 1);
  next();
  next();
  const E2ECheck two_lost = c.check(next(), 0);  // delta 3 = max_delta
  EXPECT_TRUE(two_lost.ok());
  EXPECT_EQ(two_lost.lost_before, 2);
  for (int i = 0; i < 5; ++i)
    next();
  EXPECT_EQ(c.check(next(), 0).fault, E2EFault::kLoss);  // delta 6 > max_delta
  EXPECT_TRUE(c.check(next(), 0).ok());                  // resynchronised on the jump
  EXPECT_EQ(c.stats().loss_jumps, 1u);
  EXPECT_EQ(c.stats().lost_frames, 1u + 2u + 5u);
  expect_counted_once(c.stats());
}

TEST(E2E, WrongOrderIsRejectedAndKeepsTheNewestReference) {
  E2ESender s(kId);
  E2EChecker c(config(0));
  std::array<CanFrame, 4> f{};
  for (auto& x : f) {
    x = payload(4);
    s.protect(x);
  }
  ASSERT_TRUE(c.check(f[0], 0).ok());
  ASSERT_TRUE(c.check(f[2], 0).ok());  // f[1] overtaken
  EXPECT_EQ(c.check(f[1], 0).fault, E2EFault::kWrongOrder);
  EXPECT_EQ(c.check(f[0], 0).fault, E2EFault::kWrongOrder);
  const E2ECheck r = c.check(f[3], 0);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.lost_before, 0);
  EXPECT_EQ(c.stats().wrong_order, 2u);
  expect_counted_once(c.stats());
}

TEST(E2E, TimeoutDetectsDelayAndLossOfLinkOncePerEpisode) {
  E2ESender s(kId);
  E2EChecker c(config(30 * kMs), 0);
  EXPECT_FALSE(c.poll(30 * kMs));  // "more than" 30 ms
  EXPECT_TRUE(c.poll(31 * kMs));   // nothing ever arrived
  EXPECT_TRUE(c.poll(50 * kMs));
  EXPECT_EQ(c.stats().timeouts, 1u);
  CanFrame f = payload(5);
  s.protect(f);
  const E2ECheck late = c.check(f, 60 * kMs);
  EXPECT_TRUE(late.ok());
  EXPECT_TRUE(late.initial);
  EXPECT_FALSE(c.poll(90 * kMs));
  // A frame delayed past the deadline meets a checker that timed out: counted, then it starts
  // afresh (the application decides when to trust the link again).
  CanFrame g = payload(6);
  s.protect(g);
  const E2ECheck delayed = c.check(g, 95 * kMs);
  EXPECT_EQ(c.stats().timeouts, 2u);
  EXPECT_TRUE(delayed.initial);
}

TEST(E2E, InvalidContentKeepsCounterInStepButDoesNotRefreshTimeout) {
  E2ESender s(kId);
  E2EChecker c(config(30 * kMs));
  CanFrame f = payload(1);
  s.protect(f);
  ASSERT_TRUE(c.check(f, 0).ok());
  for (int i = 1; i <= 4; ++i) {
    CanFrame g = payload(1);
    s.protect(g);
    EXPECT_EQ(c.check(g, static_cast<std::uint64_t>(i) * 10 * kMs, false).fault,
              E2EFault::kInvalidValue);
  }
  EXPECT_TRUE(c.timed_out());  // 40 ms without a usable frame
  EXPECT_EQ(c.stats().invalid_values, 4u);
  EXPECT_EQ(c.stats().lost_frames, 0u);
  expect_counted_once(c.stats());
}

TEST(E2E, RejectsBadConfigurations) {
  E2EConfig c = config();
  c.max_delta = 0;
  EXPECT_THROW(E2EChecker{c}, std::invalid_argument);
  c.max_delta = 8;
  EXPECT_THROW(E2EChecker{c}, std::invalid_argument);
  c.max_delta = 7;
  c.dlc = 1;
  EXPECT_THROW(E2EChecker{c}, std::invalid_argument);
}

TEST(E2E, FaultNamesAreDistinct) {
  EXPECT_EQ(to_string(E2EFault::kMasquerade), "masquerade");
  EXPECT_EQ(to_string(E2EFault::kWrongOrder), "wrong_order");
  EXPECT_EQ(to_string(E2EFault::kTimeout), "timeout");
}

}  // namespace
}  // namespace vigil::ctl
