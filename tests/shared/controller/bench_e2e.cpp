// Cost per frame of the controller link's codecs and E2E checks (one core): what the gateway
// spends per cycle on the link is a SpeedLimit transmit plus a few receives.
#include <benchmark/benchmark.h>

#include "shared/controller/controller_end.hpp"
#include "shared/controller/crc8.hpp"
#include "shared/controller/gateway_end.hpp"

namespace vigil::ctl {
namespace {

void BM_Crc8NineBytes(benchmark::State& s) {
  const std::array<std::uint8_t, 9> d{0x10, 0x56, 0x03, 0x88, 0x13, 0xE2, 0x04, 0, 0};
  for (auto _ : s)
    benchmark::DoNotOptimize(crc8(d));
}
BENCHMARK(BM_Crc8NineBytes);

void BM_GatewaySpeedLimitTransmit(benchmark::State& s) {
  GatewayTransmitter tx;
  for (auto _ : s)
    benchmark::DoNotOptimize(tx.speed_limit({0.5, 1.0, LimitReason::kSeparation}));
}
BENCHMARK(BM_GatewaySpeedLimitTransmit);

void BM_ControllerSpeedLimitReceive(benchmark::State& s) {
  GatewayTransmitter tx;
  ControllerReceiver rx({});
  std::array<CanFrame, 16> frames{};
  for (auto& f : frames)
    f = tx.speed_limit({0.5, 1.0, LimitReason::kSeparation});
  std::uint64_t t = 0;
  std::size_t i = 0;
  for (auto _ : s) {
    t += 10'000'000;
    benchmark::DoNotOptimize(rx.receive(frames[i++ % 16], t));
  }
}
BENCHMARK(BM_ControllerSpeedLimitReceive);

void BM_GatewayJointStateReceivePair(benchmark::State& s) {
  ControllerTransmitter tx;
  GatewayReceiver rx({});
  std::array<std::array<CanFrame, 2>, 16> frames{};
  JointState q;
  q.q = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  for (auto& f : frames)
    f = tx.joint_state(q);
  std::uint64_t t = 0;
  std::size_t i = 0;
  for (auto _ : s) {
    t += 10'000'000;
    const auto& p = frames[i++ % 16];
    rx.receive(p[0], t);
    benchmark::DoNotOptimize(rx.receive(p[1], t));
  }
}
BENCHMARK(BM_GatewayJointStateReceivePair);

}  // namespace
}  // namespace vigil::ctl
BENCHMARK_MAIN();
