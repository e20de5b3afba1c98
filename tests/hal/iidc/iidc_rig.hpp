#pragma once
// A fake bus plus the configuration to open an IidcFrameSource on it.
#include <memory>
#include <string>

#include "hal/iidc/iidc_frame_source.hpp"
#include "tests/hal/iidc/fake_iidc_device.hpp"

namespace vigil::hal::test {

struct Rig {
  std::shared_ptr<FakeBus> bus = std::make_shared<FakeBus>();
  IidcConfig config;
  IidcOptions options;

  std::unique_ptr<IidcFrameSource> open(std::string& error) {
    return IidcFrameSource::open(std::make_unique<FakeIidcDevice>(bus), config, options, bus->clock,
                                 error);
  }
  // Opens on a typical camera; fails the test (returns nullptr) when that does not work.
  std::unique_ptr<IidcFrameSource> open_typical() {
    bus->typical_camera();
    std::string error;
    auto s = open(error);
    if (!s) ADD_FAILURE() << error;
    return s;
  }
  bool has(const std::string& entry) const {
    for (const auto& e : bus->log) {
      if (e == entry) return true;
    }
    return false;
  }
};

constexpr std::uint64_t kMs = 1'000'000;

}  // namespace vigil::hal::test
