// The gateway's cycle allocates nothing after start-up (gateway.hpp): intake, completion of
// every level the scenario's cameras send, fusion, SSM and the speed-limit frame, measured over
// the steady state of a simulated workcell (cameras and controller included in the scope; their
// own paths are allocation-free by their own tests).
#define VIGIL_DEFINE_ALLOC_COUNTER  // the only definition in gateway_service_tests
#include "tests/support/alloc_counter.hpp"

#include <gtest/gtest.h>

#include "tests/gateway/service/gateway_workcell.hpp"

namespace vigil::gateway::test {
namespace {

TEST(GatewayAllocations, SteadyCyclesAllocateNothing) {
  GatewayWorkcell cell(std::string(VIGIL_SOURCE_DIR) +
                       "/tests/gateway/service/scenarios/two_objects.yaml");
  // Warm-up: every camera seen, the fail-safe state monitoring.
  for (int i = 0; i < 30; ++i)
    cell.step();
  long long allocations = 0;
  int monitoring = 0;
  for (int i = 0; i < 60; ++i) {
    const vigil::test::AllocationScope scope;
    const CycleReport& r = cell.step();
    allocations += scope.count();
    if (r.state == SafetyState::kMonitoring) ++monitoring;
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(monitoring, 60);  // the measured cycles ran the whole path
}

}  // namespace
}  // namespace vigil::gateway::test
