// The software frame ring (lending, rejection of frames that are not lent, layout restored
// after an application scribbled on a frame) and frame pacing against a manual clock (waiting,
// timeouts, skipping to the newest due frame). Neither allocates after construction.
#define VIGIL_DEFINE_ALLOC_COUNTER  // the only definition in posix_tests
#include "tests/support/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <stdexcept>

#include "hal/posix/frame_pacing.hpp"
#include "hal/posix/frame_ring.hpp"
#include "hal/posix/manual_clock.hpp"

namespace vigil::posix {
namespace {

TEST(FrameRing, LendsEveryBufferOnceInRingOrder) {
  FrameRing ring(hal::FrameKind::kDepth, 160, 120, 3);
  hal::Frame* a = ring.acquire();
  hal::Frame* b = ring.acquire();
  hal::Frame* c = ring.acquire();
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(a->slot, 0);
  EXPECT_EQ(b->slot, 1);
  EXPECT_EQ(c->slot, 2);
  EXPECT_EQ(ring.acquire(), nullptr);  // all lent
  EXPECT_EQ(ring.lent_count(), 3);
  EXPECT_TRUE(ring.release(*b));
  EXPECT_EQ(ring.acquire(), b);  // the only free one
  EXPECT_TRUE(ring.release(*a));
  EXPECT_TRUE(ring.release(*c));
  // Ring order continues after the last one lent (b = slot 1): slot 2 next, then 0.
  EXPECT_EQ(ring.acquire(), c);
  EXPECT_EQ(ring.acquire(), a);
  EXPECT_EQ(ring.usage_errors(), 0u);
}

TEST(FrameRing, DepthAndColourPlanes) {
  FrameRing depth(hal::FrameKind::kDepth, 160, 120, 2);
  hal::Frame* d = depth.acquire();
  EXPECT_EQ(d->kind, hal::FrameKind::kDepth);
  EXPECT_EQ(d->range_m.size(), 19200u);
  EXPECT_EQ(d->amplitude.size(), 19200u);
  EXPECT_EQ(d->confidence.size(), 19200u);
  EXPECT_TRUE(d->bayer.empty());
  hal::Frame* d2 = depth.acquire();
  EXPECT_NE(d->range_m.data(), d2->range_m.data());  // separate buffers

  FrameRing no_amp(hal::FrameKind::kDepth, 16, 8, 2, false);
  EXPECT_TRUE(no_amp.acquire()->amplitude.empty());

  FrameRing colour(hal::FrameKind::kBayer, 640, 480, 2);
  hal::Frame* c = colour.acquire();
  EXPECT_EQ(c->kind, hal::FrameKind::kBayer);
  EXPECT_EQ(c->width, 640);
  EXPECT_EQ(c->height, 480);
  EXPECT_EQ(c->bayer.size(), 640u * 480u);
  EXPECT_TRUE(c->range_m.empty());
}

TEST(FrameRing, RejectsFramesThatAreNotLent) {
  FrameRing ring(hal::FrameKind::kBayer, 8, 8, 2);
  hal::Frame* a = ring.acquire();
  hal::Frame copy = *a;  // a copy is not the buffer
  EXPECT_FALSE(ring.release(copy));
  hal::Frame foreign;
  foreign.slot = 0;  // claims slot 0, is not ours
  EXPECT_FALSE(ring.release(foreign));
  EXPECT_TRUE(ring.release(*a));
  EXPECT_FALSE(ring.release(*a));              // twice
  EXPECT_FALSE(ring.release(ring.buffer(1)));  // never lent
  EXPECT_EQ(ring.usage_errors(), 4u);
  EXPECT_EQ(ring.lent_count(), 0);
  EXPECT_NE(ring.acquire(), nullptr);
  EXPECT_NE(ring.acquire(), nullptr);
}

TEST(FrameRing, ScribbledFieldsAreRestored) {
  FrameRing ring(hal::FrameKind::kDepth, 4, 4, 2);
  hal::Frame* a = ring.acquire();
  float* const range = a->range_m.data();
  a->slot = 7;  // the application overwrote its bookkeeping
  a->range_m = {};
  a->width = 3;
  EXPECT_EQ(ring.lent_index(*a), 0);  // found by address, not by the slot field
  EXPECT_TRUE(ring.release(*a));
  EXPECT_EQ(a->slot, 0);
  ring.acquire();  // slot 1
  hal::Frame* again = ring.acquire();
  ASSERT_EQ(again, a);
  EXPECT_EQ(again->range_m.data(), range);
  EXPECT_EQ(again->width, 4);
}

TEST(FrameRing, BadSizesThrow) {
  EXPECT_THROW(FrameRing(hal::FrameKind::kDepth, 4, 4, 0), std::invalid_argument);
  EXPECT_THROW(FrameRing(hal::FrameKind::kDepth, 4, 4, kMaxRingSize + 1), std::invalid_argument);
  EXPECT_THROW(FrameRing(hal::FrameKind::kDepth, 0, 4, 2), std::invalid_argument);
  EXPECT_THROW(FrameRing(hal::FrameKind::kBayer, 4, 70000, 2), std::invalid_argument);
}

// Frame i due at 1 s + i * 100 ms.
std::uint64_t due(std::uint64_t i) {
  return 1'000'000'000 + i * 100'000'000;
}

TEST(FramePacing, WaitsForTheNextFrame) {
  ManualClock clock(0);
  const PacedFrame p = pace(clock, 0, 10, 5'000'000'000, due);
  EXPECT_TRUE(p.ready);
  EXPECT_EQ(p.index, 0u);
  EXPECT_EQ(p.skipped, 0u);
  EXPECT_EQ(clock.now_ns(), due(0));  // slept exactly until the frame's time
  const PacedFrame q = pace(clock, 1, 10, 5'000'000'000, due);
  EXPECT_EQ(q.index, 1u);
  EXPECT_EQ(clock.now_ns(), due(1));
}

TEST(FramePacing, TimesOutAtTheTimeout) {
  ManualClock clock(0);
  const PacedFrame p = pace(clock, 0, 10, 300'000'000, due);  // due at 1 s, wait 0.3 s
  EXPECT_FALSE(p.ready);
  EXPECT_EQ(clock.now_ns(), 300'000'000u);  // waited the whole timeout
  const std::uint64_t sleeps = clock.sleeps();
  const PacedFrame poll = pace(clock, 0, 10, 0, due);  // timeout 0: a poll, no sleep
  EXPECT_FALSE(poll.ready);
  EXPECT_EQ(clock.sleeps(), sleeps);
  EXPECT_EQ(clock.now_ns(), 300'000'000u);
}

TEST(FramePacing, OneFrameLateIsDeliveredWithoutSkipping) {
  ManualClock clock(due(3) + 50'000'000);  // between frames 3 and 4
  const PacedFrame p = pace(clock, 3, 10, 0, due);
  EXPECT_TRUE(p.ready);
  EXPECT_EQ(p.index, 3u);
  EXPECT_EQ(p.skipped, 0u);
}

TEST(FramePacing, FarBehindSkipsToTheNewestDueFrame) {
  ManualClock clock(due(7) + 1);
  const PacedFrame p = pace(clock, 2, 10, 0, due);
  EXPECT_TRUE(p.ready);
  EXPECT_EQ(p.index, 7u);
  EXPECT_EQ(p.skipped, 5u);
  // Past the last frame: the last one is the newest.
  clock.set(due(50));
  const PacedFrame q = pace(clock, 8, 10, 0, due);
  EXPECT_EQ(q.index, 9u);
  EXPECT_EQ(q.skipped, 1u);
  // Endless source, exactly on a frame's time.
  const PacedFrame r = pace(clock, 0, std::numeric_limits<std::uint64_t>::max(), 0, due);
  EXPECT_EQ(r.index, 50u);
  EXPECT_EQ(r.skipped, 50u);
}

TEST(FramePacing, HugeTimeoutSaturates) {
  ManualClock clock(0);
  const PacedFrame p = pace(clock, 0, 10, std::numeric_limits<std::uint64_t>::max(), due);
  EXPECT_TRUE(p.ready);
  EXPECT_EQ(clock.now_ns(), due(0));
}

TEST(FrameRingAndPacing, AllocateNothingAfterConstruction) {
  FrameRing ring(hal::FrameKind::kDepth, 160, 120, 4);
  ManualClock clock(0);
  const vigil::test::AllocationScope scope;
  std::uint64_t next = 0;
  for (int k = 0; k < 200; ++k) {
    hal::Frame* f = ring.acquire();
    ASSERT_NE(f, nullptr);
    const PacedFrame p = pace(clock, next, 1000, 1'000'000'000, due);
    next = p.index + 1;
    hal::Frame copy = *f;
    ring.release(copy);  // a usage error: counted, no allocation
    ring.release(*f);
  }
  EXPECT_EQ(scope.count(), 0);
  EXPECT_EQ(ring.usage_errors(), 200u);
}

}  // namespace
}  // namespace vigil::posix
