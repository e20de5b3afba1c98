// The `iidc:` block of a camera file: accepted forms, errors with file, line, key and reason,
// and the key positions carried into the messages that only the camera can trigger.
#include <gtest/gtest.h>

#include "hal/iidc/iidc_config.hpp"
#include "tests/hal/iidc/iidc_rig.hpp"

namespace vigil::hal::test {
namespace {

IidcConfig parse(const std::string& text, double default_fps = 30) {
  const auto root = config::YamlNode::parse(text, "col1.yaml");
  return parse_iidc_config(root.get("iidc"), default_fps);
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const config::Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for: " << text;
  return "";
}

TEST(IidcConfig, FullBlock) {
  const IidcConfig c = parse(
      "iidc:\n"
      "  guid: \"0x00B09D0100A01B2C\"\n"
      "  mode: format7_0_raw8\n"
      "  fps: 15\n"
      "  bayer: gbrg\n"
      "  iso_speed: 800\n");
  ASSERT_TRUE(c.guid);
  EXPECT_EQ(*c.guid, 0x00b09d0100a01b2cull);
  EXPECT_EQ(c.mode, "format7_0_raw8");
  EXPECT_EQ(c.fps, 15);
  ASSERT_TRUE(c.bayer);
  EXPECT_EQ(*c.bayer, BayerPattern::kGbrg);
  EXPECT_EQ(c.iso_speed, 800);
  EXPECT_EQ(c.where_guid, "col1.yaml:2: iidc.guid");
  EXPECT_EQ(c.where_mode, "col1.yaml:3: iidc.mode");
  EXPECT_EQ(c.where_fps, "col1.yaml:4: iidc.fps");
}

TEST(IidcConfig, EmptyBlockTakesDefaults) {
  const IidcConfig c = parse("iidc: {}\n", 7.5);
  EXPECT_FALSE(c.guid);
  EXPECT_TRUE(c.mode.empty());
  EXPECT_EQ(c.fps, 7.5);
  EXPECT_FALSE(c.bayer);
  EXPECT_EQ(c.iso_speed, 400);
  EXPECT_EQ(c.where_guid, "col1.yaml:1: iidc.guid");
}

TEST(IidcConfig, PlainHexGuidIsAcceptedToo) {
  EXPECT_EQ(*parse("iidc: {guid: 0x1f}\n").guid, 0x1fu);
}

TEST(IidcConfig, Errors) {
  EXPECT_EQ(error_of("iidc:\n  guid: 12345\n"),
            "col1.yaml:2: iidc.guid: expected a 64-bit GUID as hex, e.g. \"0x00b09d0100a01b2c\"");
  EXPECT_EQ(error_of("iidc:\n  guid: \"0x00b09d0100a01b2c0\"\n"),
            "col1.yaml:2: iidc.guid: expected a 64-bit GUID as hex, e.g. \"0x00b09d0100a01b2c\"");
  EXPECT_EQ(error_of("iidc:\n  guid: \"0xg1\"\n"),
            "col1.yaml:2: iidc.guid: expected a 64-bit GUID as hex, e.g. \"0x00b09d0100a01b2c\"");
  EXPECT_EQ(error_of("iidc:\n  mode: 640x480_bayer\n"),
            "col1.yaml:2: iidc.mode: unknown mode '640x480_bayer': expected WxH_coding (e.g. "
            "640x480_mono8) or format7_N_coding (e.g. format7_0_raw8)");
  EXPECT_NE(error_of("iidc:\n  fps: 0\n").find("col1.yaml:2: iidc.fps:"), std::string::npos);
  EXPECT_NE(error_of("iidc:\n  fps: 500\n").find("col1.yaml:2: iidc.fps:"), std::string::npos);
  EXPECT_NE(error_of("iidc:\n  bayer: rgbg\n").find("col1.yaml:2: iidc.bayer:"), std::string::npos);
  EXPECT_EQ(error_of("iidc:\n  iso_speed: 300\n"),
            "col1.yaml:2: iidc.iso_speed: expected 100, 200, 400 or 800 (Mbit/s), got 300");
  EXPECT_NE(error_of("iidc:\n  fsp: 30\n").find("col1.yaml:2: iidc.fsp"), std::string::npos);
}

TEST(IidcConfig, CameraDependentErrorsPointAtTheKey) {
  Rig rig;
  rig.bus->typical_camera();
  rig.config = parse("iidc:\n  guid: \"0x42\"\n");
  std::string error;
  EXPECT_FALSE(rig.open(error));
  EXPECT_EQ(error.rfind("col1.yaml:2: iidc.guid: no camera with GUID 0x0000000000000042", 0), 0u)
      << error;
  rig.config = parse("iidc:\n  fps: 30\n  mode: 1024x768_mono8\n");
  EXPECT_FALSE(rig.open(error));
  EXPECT_EQ(error.rfind("col1.yaml:3: iidc.mode: '1024x768_mono8' is not a mode", 0), 0u) << error;
}

}  // namespace
}  // namespace vigil::hal::test
