// The real libdc1394 device on a machine without an IIDC camera (this one): the library
// context opens, enumeration succeeds with no camera, and the source reports that clearly.
// On a machine with a camera attached the test is skipped (hal/iidc/README.md says how to run
// the backend against a real camera).
#include <gtest/gtest.h>

#include "hal/iidc/dc1394_device.hpp"
#include "hal/iidc/iidc_frame_source.hpp"
#include "tests/hal/iidc/fake_iidc_device.hpp"

namespace vigil::hal::test {
namespace {

TEST(Dc1394Device, WithoutACameraOpenReportsAnEmptyBus) {
  std::string error;
  auto device = open_dc1394_device(error);
  if (!device) {
    EXPECT_NE(error.find("dc1394_new failed"), std::string::npos) << error;
    GTEST_SKIP() << error;
  }
  std::vector<IidcCameraId> cameras;
  ASSERT_EQ(device->enumerate(cameras), DC1394_SUCCESS);
  if (!cameras.empty()) GTEST_SKIP() << "a camera is attached: " << describe(cameras[0]);
  ManualClock clock;
  auto src = IidcFrameSource::open(std::move(device), IidcConfig{}, IidcOptions{}, clock, error);
  EXPECT_FALSE(src);
  EXPECT_EQ(error.rfind("iidc: no IIDC camera on the bus", 0), 0u) << error;
}

}  // namespace
}  // namespace vigil::hal::test
