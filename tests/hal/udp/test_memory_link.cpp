// LoopbackPair: delivery both ways, bounds (size, queue depth, truncation), refusal, and each
// injected fault doing exactly what it says, checked byte by byte against what was sent.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "hal/udp/memory_link.hpp"

namespace vigil::hal {
namespace {

std::vector<std::byte> bytes(std::initializer_list<int> v) {
  std::vector<std::byte> out;
  for (int x : v)
    out.push_back(static_cast<std::byte>(x));
  return out;
}

// Receives everything waiting at `link` (each into a max-size buffer).
std::vector<std::vector<std::byte>> drain(LoopbackLink& link) {
  std::vector<std::vector<std::byte>> out;
  std::vector<std::byte> buf(link.max_datagram());
  for (;;) {
    const LinkResult r = link.receive(buf);
    if (r.status == LinkStatus::kWouldBlock) break;
    EXPECT_EQ(r.status, LinkStatus::kOk);
    out.emplace_back(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.size));
  }
  return out;
}

TEST(LoopbackLink, DeliversBothWaysInOrder) {
  LoopbackPair pair(16, 4);
  ASSERT_EQ(pair.a().send(bytes({1, 2, 3})).status, LinkStatus::kOk);
  ASSERT_EQ(pair.a().send(bytes({4})).status, LinkStatus::kOk);
  ASSERT_EQ(pair.b().send(bytes({9, 9})).status, LinkStatus::kOk);
  EXPECT_EQ(pair.b().pending(), 2u);
  const auto at_b = drain(pair.b());
  ASSERT_EQ(at_b.size(), 2u);
  EXPECT_EQ(at_b[0], bytes({1, 2, 3}));
  EXPECT_EQ(at_b[1], bytes({4}));
  const auto at_a = drain(pair.a());
  ASSERT_EQ(at_a.size(), 1u);
  EXPECT_EQ(at_a[0], bytes({9, 9}));
  EXPECT_EQ(pair.a().stats().sent, 2u);
  EXPECT_EQ(pair.b().stats().received, 2u);
}

TEST(LoopbackLink, BoundsAreEnforcedAndCounted) {
  LoopbackPair pair(4, 2);
  EXPECT_EQ(pair.a().send(bytes({1, 2, 3, 4, 5})).status, LinkStatus::kTooLarge);
  EXPECT_EQ(pair.a().send(bytes({1})).status, LinkStatus::kOk);
  EXPECT_EQ(pair.a().send(bytes({2})).status, LinkStatus::kOk);
  EXPECT_EQ(pair.a().send(bytes({3})).status, LinkStatus::kWouldBlock);  // queue of 2 is full
  EXPECT_EQ(pair.a().stats().send_dropped, 2u);
  EXPECT_EQ(pair.b().queue_overflows(), 1u);
  EXPECT_EQ(pair.a().stats().sent, 2u);
  // Truncation: consumed, counted, the rest is intact.
  std::vector<std::byte> tiny(0);
  const LinkResult r = pair.b().receive(tiny);
  EXPECT_EQ(r.status, LinkStatus::kTooLarge);
  EXPECT_EQ(pair.b().stats().receive_errors, 1u);
  EXPECT_EQ(drain(pair.b()), std::vector<std::vector<std::byte>>{bytes({2})});
}

TEST(LoopbackLink, NotListeningPeerRefuses) {
  LoopbackPair pair(8, 2);
  pair.b().set_listening(false);
  EXPECT_EQ(pair.a().send(bytes({1})).status, LinkStatus::kRefused);
  EXPECT_EQ(pair.a().stats().send_dropped, 1u);
  pair.b().set_listening(true);
  EXPECT_EQ(pair.a().send(bytes({1})).status, LinkStatus::kOk);
}

TEST(LoopbackLink, ZeroSizesAreRejected) {
  EXPECT_THROW(LoopbackPair(0, 4), std::invalid_argument);
  EXPECT_THROW(LoopbackPair(4, 0), std::invalid_argument);
}

TEST(LoopbackLink, ScheduledFaultsDoWhatTheySay) {
  LoopbackPair pair(8, 16);
  LinkFaultSchedule faults({{1, LinkFault::kDrop},
                            {2, LinkFault::kCorrupt},
                            {3, LinkFault::kDuplicate},
                            {4, LinkFault::kReorder}});
  pair.a().set_faults(&faults);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(pair.a().send(bytes({i, 10 + i, 20 + i})).status, LinkStatus::kOk) << i;
  }
  const auto got = drain(pair.b());
  const std::vector<std::vector<std::byte>> want = {
      bytes({0, 10, 20}),                      // delivered
                                               // 1 dropped
      bytes({2, 12 ^ 1, 22}),                  // byte size/2 = 1 has its lowest bit inverted
      bytes({3, 13, 23}), bytes({3, 13, 23}),  // duplicated
      bytes({5, 15, 25}), bytes({4, 14, 24}),  // 4 held back, delivered after 5
  };
  EXPECT_EQ(got, want);
  const LinkFaultStats& fs = pair.a().fault_stats();
  EXPECT_EQ(fs.dropped, 1u);
  EXPECT_EQ(fs.corrupted, 1u);
  EXPECT_EQ(fs.duplicated, 1u);
  EXPECT_EQ(fs.reordered, 1u);
  EXPECT_EQ(pair.a().stats().sent, 6u);  // the sender cannot see network faults
}

TEST(LoopbackLink, HeldDatagramIsReleasedByFlush) {
  LoopbackPair pair(8, 4);
  LinkFaultSchedule faults({{0, LinkFault::kReorder}});
  pair.a().set_faults(&faults);
  ASSERT_EQ(pair.a().send(bytes({7})).status, LinkStatus::kOk);
  EXPECT_EQ(pair.b().pending(), 0u);
  pair.a().flush();
  EXPECT_EQ(drain(pair.b()), std::vector<std::vector<std::byte>>{bytes({7})});
}

// A custom injector sees every datagram with its index.
class EveryOther final : public LinkFaultInjector {
 public:
  LinkFault on_send(std::uint64_t index, std::span<const std::byte> d) override {
    seen.push_back(d.empty() ? -1 : static_cast<int>(d[0]));
    return index % 2 == 1 ? LinkFault::kDrop : LinkFault::kNone;
  }
  std::vector<int> seen;
};

TEST(LoopbackLink, CustomInjectorSeesEveryDatagram) {
  LoopbackPair pair(8, 8);
  EveryOther faults;
  faults.seen.reserve(8);
  pair.b().set_faults(&faults);
  for (int i = 0; i < 4; ++i)
    ASSERT_EQ(pair.b().send(bytes({i})).status, LinkStatus::kOk);
  EXPECT_EQ(faults.seen, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(drain(pair.a()), (std::vector<std::vector<std::byte>>{bytes({0}), bytes({2})}));
}

// qemu-user 7.2 (Debian 12) hangs starting a thread in a dynamically linked aarch64 program
// (a static one runs): under emulation this test is skipped rather than hang the cross tests.
// The emulator is recognised by /proc/cpuinfo, which it does not emulate (the host's x86 one).
bool emulated_arm() {
#if defined(__aarch64__) || defined(__arm__)
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("vendor_id", 0) == 0) return true;
  }
#endif
  return false;
}

TEST(LoopbackLink, TwoThreadsExchangeEverything) {
  if (emulated_arm()) GTEST_SKIP() << "qemu-user cannot start threads here";
  LoopbackPair pair(8, 64);
  constexpr int kCount = 2000;
  std::thread sender([&] {
    for (int i = 0; i < kCount;) {
      const auto d = bytes({i & 0xff, (i >> 8) & 0xff});
      if (pair.a().send(d).status == LinkStatus::kOk)
        ++i;  // full queue: try again
      else
        std::this_thread::yield();
    }
  });
  int next = 0;
  std::vector<std::byte> buf(8);
  while (next < kCount) {
    const LinkResult r = pair.b().receive(buf);
    if (r.status == LinkStatus::kWouldBlock) {
      std::this_thread::yield();
      continue;
    }
    ASSERT_EQ(r.status, LinkStatus::kOk);
    ASSERT_EQ(r.size, 2u);
    ASSERT_EQ(static_cast<int>(buf[0]) | (static_cast<int>(buf[1]) << 8), next);
    ++next;
  }
  sender.join();
}

}  // namespace
}  // namespace vigil::hal
