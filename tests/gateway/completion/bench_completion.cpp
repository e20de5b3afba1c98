// Time of the gateway's completion per received frame, per level (0..5) and camera kind (pmd2 and
// col2 of the demo: the robot and the person in view). The payloads are made before any timing
// (simulator, camera pipeline and encoder are not measured): 20 frames spread over the run, the
// camera pipeline at the level, encoded with LevelEncoder; one benchmark iteration completes one
// payload (cycling through the set) at the true robot state of its capture time. Heap allocations
// per iteration are reported as a counter (target 0).
#define VIGIL_DEFINE_ALLOC_COUNTER  // own executable: the only definition
// GCC 12 cannot see that the counter's operator new/delete pair malloc with free.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#include "tests/support/alloc_counter.hpp"
#pragma GCC diagnostic pop

#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "tests/gateway/completion/completion_rig.hpp"

namespace vigil::completion::test {
namespace {

struct Recorded {
  wire::PayloadType type;
  std::vector<std::byte> bytes;
  std::uint64_t capture_ns;
  pipeline::RobotJoints joints;
};

struct Set {
  std::unique_ptr<Rig> rig;
  std::vector<Recorded> frames;
};

Set& set_for(std::size_t camera, int level) {
  static std::unique_ptr<Set> sets[4][6];
  auto& s = sets[camera][level];
  if (s) return *s;
  s = std::make_unique<Set>();
  s->rig = std::make_unique<Rig>(camera, level);
  Rig& rig = *s->rig;
  if (level == 0) rig.learn_gateway();
  for (int i = 0; i < 20; ++i) {
    const auto k = static_cast<std::uint64_t>((1.0 + 18.0 * i / 19.0) * rig.cam.fps());
    rig.render(k);
    const pipeline::EncodedPayload e = rig.encode(rig.process_current(k));
    s->frames.push_back(
        {e.type,
         std::vector<std::byte>(rig.payload.begin(),
                                rig.payload.begin() + static_cast<std::ptrdiff_t>(e.size)),
         rig.joints.measured_ns, rig.joints});
  }
  return *s;
}

void BM_Complete(benchmark::State& state, std::size_t camera) {
  const int level = static_cast<int>(state.range(0));
  Set& s = set_for(camera, level);
  std::size_t i = 0;
  long long allocations = 0;
  long long pieces = 0;
  for (auto _ : state) {
    const Recorded& f = s.frames[i];
    i = (i + 1) % s.frames.size();
    const vigil::test::AllocationScope scope;
    const fusion::CameraOccupancy& occ =
        s.rig->completer->complete(f.type, f.bytes, f.capture_ns, &f.joints);
    allocations += scope.count();
    pieces += static_cast<long long>(occ.pieces.size());
    benchmark::DoNotOptimize(occ.pieces.data());
  }
  state.counters["allocs_per_frame"] =
      benchmark::Counter(static_cast<double>(allocations), benchmark::Counter::kAvgIterations);
  state.counters["pieces"] =
      benchmark::Counter(static_cast<double>(pieces), benchmark::Counter::kAvgIterations);
}

BENCHMARK_CAPTURE(BM_Complete, pmd2, std::size_t{1})
    ->DenseRange(0, 5)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(BM_Complete, col2, std::size_t{3})
    ->DenseRange(0, 5)
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace vigil::completion::test

BENCHMARK_MAIN();
