// send/receive of UdpLink and LoopbackLink allocate nothing, on every path: delivery, empty
// queue, truncation, oversize, refusal, injected faults.
#define VIGIL_DEFINE_ALLOC_COUNTER  // the only definition in hal_udp_tests
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#include "tests/support/alloc_counter.hpp"
#pragma GCC diagnostic pop

#include <gtest/gtest.h>

#include "hal/udp/memory_link.hpp"
#include "tests/hal/udp/udp_test_util.hpp"

namespace vigil::hal::test {
namespace {

TEST(Allocations, UdpSendAndReceiveAllocateNothing) {
  std::string error;
  LinkPair p = connected_pair(1500, error);
  ASSERT_TRUE(p.a && p.b) << error;
  const auto d = pattern(1500, 1);
  const auto big = pattern(1501, 2);
  std::vector<std::byte> buf(1500);
  std::vector<std::byte> small(10);
  long long allocations = 0;
  std::uint64_t ok = 0;
  for (int k = 0; k < 300; ++k) {
    const vigil::test::AllocationScope scope;
    p.a->send(d);
    p.a->send(big);  // kTooLarge
    if (wait_readable(p.b->native_handle(), 2000)) {
      ok += p.b->receive(k % 3 == 0 ? std::span<std::byte>(small) : std::span<std::byte>(buf))
                .status == LinkStatus::kOk;
    }
    p.b->receive(buf);  // usually kWouldBlock
    allocations += scope.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(ok, 0u);
  EXPECT_GT(p.b->stats().receive_errors, 0u);  // the truncation path ran
}

TEST(Allocations, UdpRefusedPathAllocatesNothing) {
  std::string error;
  auto link = UdpLink::open(loopback(0), loopback(closed_port()), 100, error);
  ASSERT_TRUE(link) << error;
  const auto d = pattern(20, 3);
  std::vector<std::byte> buf(100);
  int refused = 0;
  const vigil::test::AllocationScope scope;
  for (int k = 0; k < 50; ++k) {
    refused += link->send(d).status == LinkStatus::kRefused;
    wait_readable(link->native_handle(), 20);
    refused += link->receive(buf).status == LinkStatus::kRefused;
  }
  EXPECT_EQ(scope.count(), 0);
  EXPECT_GT(refused, 0);
}

TEST(Allocations, LoopbackWithFaultsAllocatesNothing) {
  LoopbackPair pair(64, 8);
  LinkFaultSchedule faults({{1, LinkFault::kDrop},
                            {2, LinkFault::kCorrupt},
                            {3, LinkFault::kDuplicate},
                            {5, LinkFault::kReorder}});
  pair.a().set_faults(&faults);
  const auto d = pattern(64, 4);
  std::vector<std::byte> buf(64);
  std::vector<std::byte> small(8);
  const vigil::test::AllocationScope scope;
  for (int k = 0; k < 200; ++k) {
    pair.a().send(d);
    pair.a().send({});
    pair.b().receive(k % 5 == 0 ? std::span<std::byte>(small) : std::span<std::byte>(buf));
    pair.b().receive(buf);
  }
  pair.b().set_listening(false);
  pair.a().send(d);
  EXPECT_EQ(scope.count(), 0);
}

}  // namespace
}  // namespace vigil::hal::test
