// dequeue/enqueue of IidcFrameSource allocate nothing in steady state, on every path: frames,
// timeouts, skipped backlog, lost frames, corrupt frames, foreign frames, kNoBuffer.
#define VIGIL_DEFINE_ALLOC_COUNTER  // the only definition in hal_iidc_tests
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#include "tests/support/alloc_counter.hpp"
#pragma GCC diagnostic pop

#include <gtest/gtest.h>

#include "tests/hal/iidc/iidc_rig.hpp"

namespace vigil::hal::test {
namespace {

TEST(Allocations, IidcCaptureAllocatesNothing) {
  Rig rig;
  rig.bus->report_frames_behind = true;
  auto src = rig.open_typical();
  ASSERT_TRUE(src);
  Frame stranger;
  std::uint64_t delivered = 0;
  const vigil::test::AllocationScope scope;
  for (int k = 0; k < 500; ++k) {
    rig.bus->clock.t += 33 * kMs;
    rig.bus->produce(0, k % 7 == 0);
    if (k % 5 == 0) rig.bus->produce();              // backlog: skipped
    if (k % 11 == 0) rig.bus->clock.t += 100 * kMs;  // a gap: lost frames
    CaptureResult r = src->dequeue(10 * kMs);
    if (r.status == CaptureStatus::kOk) {
      ++delivered;
      if (k % 13 == 0) {  // hold one over: kNoBuffer paths later
        CaptureResult r2 = src->dequeue(0);
        if (r2.status == CaptureStatus::kOk) src->enqueue(*r2.frame);
      }
      src->enqueue(*r.frame);
    }
    src->dequeue(1 * kMs);  // usually a timeout
    if (k % 17 == 0) src->enqueue(stranger);
  }
  EXPECT_EQ(scope.count(), 0);
  EXPECT_GT(delivered, 400u);
  EXPECT_GT(src->stats().dropped, 0u);
  EXPECT_GT(src->stats().corrupt, 0u);
  EXPECT_GT(src->usage_errors(), 0u);
}

}  // namespace
}  // namespace vigil::hal::test
