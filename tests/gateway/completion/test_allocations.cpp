// The gateway's per-frame completion allocates nothing, at every level and on both camera kinds:
// construction and the level-0 background learning may allocate; from the first frame on,
// complete() does not (the camera pipeline that makes the payloads is not measured).
#define VIGIL_DEFINE_ALLOC_COUNTER  // the only definition in gateway_completion_tests
// GCC 12 cannot see that the counter's operator new/delete pair malloc with free.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#include "tests/support/alloc_counter.hpp"
#pragma GCC diagnostic pop

#include <gtest/gtest.h>

#include "tests/gateway/completion/completion_rig.hpp"

namespace vigil::completion::test {
namespace {

void expect_no_heap(std::size_t camera) {
  Rig rig(camera, 0);
  rig.learn_gateway();
  for (int level = 0; level <= 5; ++level) {
    rig.set_level(level);
    long long allocations = 0;
    int frames = 0;
    for (int i = 0; i < 3; ++i) {
      const auto k = static_cast<std::uint64_t>((3.0 + 3.0 * i) * rig.cam.fps());
      rig.render(k);
      const pipeline::FrameResult& r = rig.process_current(k);
      const pipeline::EncodedPayload e = rig.encode(r);
      const std::span<const std::byte> payload(rig.payload.data(), e.size);
      const vigil::test::AllocationScope scope;
      const fusion::CameraOccupancy& occ =
          rig.completer->complete(e.type, payload, rig.joints.measured_ns, &rig.joints);
      allocations += scope.count();
      EXPECT_TRUE(occ.valid) << "level " << level << ": " << to_string(rig.completer->last_error());
      ++frames;
    }
    EXPECT_EQ(allocations, 0) << "camera " << camera << " level " << level;
    std::printf("camera %zu level %d: %lld heap allocations in %d completions\n", camera, level,
                allocations, frames);
  }
}

TEST(CompletionAllocations, PmdEveryLevelAllocatesNothingPerFrame) {
  expect_no_heap(0);
}
TEST(CompletionAllocations, ColourEveryLevelAllocatesNothingPerFrame) {
  expect_no_heap(2);
}

}  // namespace
}  // namespace vigil::completion::test
