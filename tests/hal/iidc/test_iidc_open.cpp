// Opening an IIDC camera through the fake device: which camera (none, one, several, by GUID),
// which mode (automatic preference, explicit, unsupported with the supported list), frame rate,
// Bayer pattern, ISO speed, and what is torn down when a step fails.
#include <gtest/gtest.h>

#include "tests/hal/iidc/iidc_rig.hpp"

namespace vigil::hal::test {
namespace {

TEST(IidcOpen, NoCameraOnTheBus) {
  Rig rig;
  std::string error;
  EXPECT_FALSE(rig.open(error));
  EXPECT_EQ(error.rfind("iidc: no IIDC camera on the bus", 0), 0u) << error;
  EXPECT_EQ(rig.bus->log.back(), "dc1394_free");
  EXPECT_FALSE(rig.has("close_camera"));  // nothing was opened
}

TEST(IidcOpen, EnumerationFailureNamesTheCall) {
  Rig rig;
  rig.bus->typical_camera();
  rig.bus->fail[static_cast<std::size_t>(Call::kEnumerate)] = DC1394_FAILURE;
  std::string error;
  EXPECT_FALSE(rig.open(error));
  EXPECT_EQ(error, "iidc: dc1394_camera_enumerate: Generic failure");
}

TEST(IidcOpen, TheOnlyCameraIsTakenWithoutGuid) {
  Rig rig;
  auto src = rig.open_typical();
  ASSERT_TRUE(src);
  EXPECT_EQ(src->camera().guid, 0x00b09d0100a01b2cull);
  EXPECT_EQ(src->camera().model, "Guppy F-036C");
  EXPECT_TRUE(rig.has("open " + std::to_string(0x00b09d0100a01b2cull) + " 0"));
  EXPECT_EQ(describe(src->camera()), "0x00b09d0100a01b2c (AVT Guppy F-036C)");
  const SourceInfo& info = src->info();
  EXPECT_EQ(info.kind, FrameKind::kBayer);
  EXPECT_EQ(info.width, 640);
  EXPECT_EQ(info.height, 480);
  EXPECT_EQ(info.fps, 30.0);
  EXPECT_EQ(info.ring_size, 4);
  EXPECT_EQ(info.backend, "iidc");
  EXPECT_TRUE(rig.bus->capturing && rig.bus->transmitting);
  EXPECT_EQ(rig.bus->capture_flags, DC1394_CAPTURE_FLAGS_DEFAULT);
  EXPECT_EQ(rig.bus->ring, 4u);
}

TEST(IidcOpen, SeveralCamerasNeedAGuid) {
  Rig rig;
  rig.bus->typical_camera(0x1);
  rig.bus->add_camera(0x2, "Point Grey", "Flea2");
  rig.bus->add_camera(0x3, "Basler", "A602fc", 1);
  std::string error;
  EXPECT_FALSE(rig.open(error));
  EXPECT_EQ(error,
            "iidc.guid: missing, and 3 cameras are present: 0x0000000000000001 (AVT Guppy "
            "F-036C), 0x0000000000000002 (Point Grey Flea2), 0x0000000000000003 unit 1 (Basler "
            "A602fc); set it to one of them");
  EXPECT_FALSE(rig.has("close_camera"));
}

TEST(IidcOpen, GuidSelectsAmongSeveral) {
  Rig rig;
  rig.bus->add_camera(0x2, "Point Grey", "Flea2");
  rig.bus->typical_camera(0x1);
  rig.bus->add_camera(0x3, "Basler", "A602fc");
  rig.config.guid = 0x1;
  std::string error;
  auto src = rig.open(error);
  ASSERT_TRUE(src) << error;
  EXPECT_EQ(src->camera().model, "Guppy F-036C");
  EXPECT_TRUE(rig.has("open 1 0"));
}

TEST(IidcOpen, UnknownGuidListsThePresentCameras) {
  Rig rig;
  rig.bus->typical_camera(0x1);
  rig.bus->add_camera(0x2, "Point Grey", "Flea2");
  rig.config.guid = 0xdeadbeefull;
  rig.config.where_guid = "col1.yaml:7: iidc.guid";
  std::string error;
  EXPECT_FALSE(rig.open(error));
  EXPECT_EQ(error,
            "col1.yaml:7: iidc.guid: no camera with GUID 0x00000000deadbeef on the bus; present: "
            "0x0000000000000001 (AVT Guppy F-036C), 0x0000000000000002 (Point Grey Flea2)");
}

TEST(IidcOpen, AutomaticModePrefersFormat7Raw8) {
  Rig rig;
  auto src = rig.open_typical();
  ASSERT_TRUE(src);
  EXPECT_EQ(src->mode().name, "format7_0_raw8");
  EXPECT_TRUE(rig.has("set_mode " + std::to_string(DC1394_VIDEO_MODE_FORMAT7_0)));
  EXPECT_EQ(rig.bus->coding, DC1394_COLOR_CODING_RAW8);
  // 640 * 480 * 30 / 8000 = 1152 bytes per packet, a multiple of the 4-byte unit.
  EXPECT_EQ(rig.bus->roi, (std::array<std::int32_t, 5>{1152, 0, 0, 640, 480}));
  EXPECT_EQ(src->mode().pattern, BayerPattern::kGbrg);  // the camera's filter register
  EXPECT_FALSE(rig.has("framerate " + std::to_string(DC1394_FRAMERATE_30)));
}

TEST(IidcOpen, ExplicitFixedMono8ModeWithFramerate) {
  Rig rig;
  rig.config.mode = "640x480_mono8";
  rig.config.fps = 15;
  auto src = rig.open_typical();
  ASSERT_TRUE(src);
  EXPECT_EQ(src->mode().name, "640x480_mono8");
  EXPECT_EQ(rig.bus->mode, DC1394_VIDEO_MODE_640x480_MONO8);
  EXPECT_EQ(rig.bus->framerate, DC1394_FRAMERATE_15);
  EXPECT_EQ(src->mode().pattern, BayerPattern::kGbrg);  // from the Format_7 register
}

TEST(IidcOpen, FixedOnlyCameraFallsBackToMono8AndNeedsTheBayerKey) {
  Rig rig;
  rig.bus->add_camera(0x5, "Sony", "DFW-X700");
  rig.bus->add_fixed(DC1394_VIDEO_MODE_640x480_YUV422, 640, 480);
  rig.bus->add_fixed(DC1394_VIDEO_MODE_640x480_MONO8, 640, 480);
  std::string error;
  EXPECT_FALSE(rig.open(error));
  EXPECT_EQ(error,
            "iidc.bayer: camera 0x0000000000000005 (Sony DFW-X700) does not report its colour "
            "filter for 640x480_mono8; set iidc.bayer (rggb, grbg, gbrg or bggr)");
  EXPECT_TRUE(rig.has("close_camera"));
  rig.config.bayer = BayerPattern::kBggr;
  auto src = rig.open(error);
  ASSERT_TRUE(src) << error;
  EXPECT_EQ(src->mode().name, "640x480_mono8");
  EXPECT_EQ(src->mode().pattern, BayerPattern::kBggr);
}

TEST(IidcOpen, ConfiguredBayerMustAgreeWithTheCamera) {
  Rig rig;
  rig.config.bayer = BayerPattern::kRggb;
  rig.bus->typical_camera();
  std::string error;
  EXPECT_FALSE(rig.open(error));
  EXPECT_EQ(error,
            "iidc.bayer: rggb, but camera 0x00b09d0100a01b2c (AVT Guppy F-036C) reports gbrg");
}

TEST(IidcOpen, UnknownModeListsTheSupportedOnes) {
  Rig rig;
  rig.config.mode = "800x600_mono8";
  rig.config.where_mode = "col1.yaml:8: iidc.mode";
  rig.bus->typical_camera();
  std::string error;
  EXPECT_FALSE(rig.open(error));
  EXPECT_EQ(error,
            "col1.yaml:8: iidc.mode: '800x600_mono8' is not a mode of camera 0x00b09d0100a01b2c "
            "(AVT Guppy F-036C); it supports: 640x480_yuv422, 640x480_mono8, format7_0_mono8 (up "
            "to 752x480), format7_0_raw8 (up to 752x480)");
}

TEST(IidcOpen, ModesThatCannotDeliverRawBayerAreRejectedWithTheUsableList) {
  Rig rig;
  rig.config.mode = "640x480_yuv422";
  rig.bus->typical_camera();
  std::string error;
  EXPECT_FALSE(rig.open(error));
  EXPECT_EQ(error,
            "iidc.mode: '640x480_yuv422' does not deliver 8-bit raw Bayer (needs MONO8 or RAW8); "
            "usable at 640x480: 640x480_mono8, format7_0_mono8, format7_0_raw8");
}

TEST(IidcOpen, WrongSizeIsRejected) {
  Rig rig;
  rig.bus->add_camera(0x5, "AVT", "Marlin");
  rig.bus->add_fixed(DC1394_VIDEO_MODE_800x600_MONO8, 800, 600);
  rig.bus->add_format7(1, 320, 240, {DC1394_COLOR_CODING_RAW8});
  rig.config.mode = "800x600_mono8";
  std::string error;
  EXPECT_FALSE(rig.open(error));
  EXPECT_EQ(error,
            "iidc.mode: '800x600_mono8' delivers 800x600, the camera file says 640x480; usable "
            "at 640x480: none");
  rig.config.mode = "format7_1_raw8";
  EXPECT_FALSE(rig.open(error));
  EXPECT_EQ(error,
            "iidc.mode: 'format7_1_raw8' cannot deliver 640x480 (at most 320x240 in steps of 4x2); "
            "usable at 640x480: none");
}

TEST(IidcOpen, NoUsableModeAtAll) {
  Rig rig;
  rig.bus->add_camera(0x5, "AVT", "Marlin");
  rig.bus->add_fixed(DC1394_VIDEO_MODE_640x480_YUV422, 640, 480);
  rig.bus->add_fixed(DC1394_VIDEO_MODE_640x480_RGB8, 640, 480);
  rig.bus->add_format7(0, 752, 480, {DC1394_COLOR_CODING_MONO16});
  std::string error;
  EXPECT_FALSE(rig.open(error));
  EXPECT_EQ(error,
            "iidc.mode: camera 0x0000000000000005 (AVT Marlin) has no mode delivering 8-bit raw "
            "Bayer at 640x480; it supports: 640x480_yuv422, 640x480_rgb8, format7_0_mono16 (up to "
            "752x480)");
}

TEST(IidcOpen, FixedModeFrameRates) {
  Rig rig;
  rig.bus->typical_camera();
  rig.config.mode = "640x480_mono8";
  rig.config.fps = 25;
  std::string error;
  EXPECT_FALSE(rig.open(error));
  EXPECT_EQ(error.rfind("iidc.fps: 25 is not a frame rate of fixed mode 640x480_mono8", 0), 0u)
      << error;
  rig.config.fps = 60;
  EXPECT_FALSE(rig.open(error));
  EXPECT_EQ(error,
            "iidc.fps: 60 is not offered by 640x480_mono8 of camera 0x00b09d0100a01b2c (AVT Guppy "
            "F-036C); it offers: 7.5, 15, 30");
}

TEST(IidcOpen, Format7PacketLimit) {
  Rig rig;
  rig.bus->typical_camera();
  rig.bus->format7[DC1394_VIDEO_MODE_FORMAT7_0].max_packet_size = 1024;
  std::string error;
  EXPECT_FALSE(rig.open(error));
  EXPECT_EQ(error,
            "iidc.fps: 30 fps at 640x480 needs 1152-byte packets; format7_0_raw8 allows at most "
            "1024 (in steps of 4) at iso_speed 400");
  rig.config.fps = 25;  // any rate for Format_7: 960-byte packets fit
  auto src = rig.open(error);
  ASSERT_TRUE(src) << error;
  EXPECT_EQ(rig.bus->roi[0], 960);
}

TEST(IidcOpen, IsoSpeed800SwitchesTo1394b) {
  Rig rig;
  rig.config.iso_speed = 800;
  auto src = rig.open_typical();
  ASSERT_TRUE(src);
  EXPECT_TRUE(rig.has("operation_mode " + std::to_string(DC1394_OPERATION_MODE_1394B)));
  EXPECT_TRUE(rig.has("iso_speed " + std::to_string(DC1394_ISO_SPEED_800)));
}

TEST(IidcOpen, BadOptionsAreRejected) {
  Rig rig;
  rig.bus->typical_camera();
  std::string error;
  rig.options.ring_size = 1;
  EXPECT_FALSE(rig.open(error));
  EXPECT_EQ(error, "iidc: ring_size 1 out of range 2..64");
  rig.options.ring_size = 4;
  rig.options.width = 641;
  EXPECT_FALSE(rig.open(error));
  EXPECT_EQ(error, "iidc: image size 641x480 is not a positive, even Bayer mosaic size");
  rig.options.width = 640;
  rig.config.fps = 0;
  EXPECT_FALSE(rig.open(error));
  EXPECT_EQ(error, "iidc.fps: 0 out of range (0, 240]");
  EXPECT_TRUE(rig.bus->log.empty() || rig.bus->log.back() == "dc1394_free");
}

TEST(IidcOpen, FailedStepsNameTheCallAndTearDownWhatWasSetUp) {
  struct Case {
    Call call;
    const char* message_start;
    bool capture_stopped;
  };
  const Case cases[] = {
      {Call::kOpenCamera, "iidc: dc1394_camera_new_unit: Generic failure (camera 0x", false},
      {Call::kSetIsoSpeed, "iidc: dc1394_video_set_iso_speed(400): Generic failure", false},
      {Call::kSupportedModes, "iidc: dc1394_video_get_supported_modes: Generic failure", false},
      {Call::kSetMode, "iidc: dc1394_video_set_mode(format7_0_raw8): Generic failure", false},
      {Call::kSetFormat7Roi, "iidc: dc1394_format7_set_roi(format7_0_raw8, packet 1152)", false},
      {Call::kCaptureSetup, "iidc: dc1394_capture_setup(4 buffers): Generic failure", false},
      {Call::kSetTransmission, "iidc: dc1394_video_set_transmission(on): Generic failure", true},
  };
  for (const Case& c : cases) {
    Rig rig;
    rig.bus->typical_camera();
    rig.bus->fail[static_cast<std::size_t>(c.call)] = DC1394_FAILURE;
    std::string error;
    EXPECT_FALSE(rig.open(error));
    EXPECT_EQ(error.rfind(c.message_start, 0), 0u) << error;
    EXPECT_EQ(rig.has("capture_stop"), c.capture_stopped) << c.message_start;
    EXPECT_EQ(rig.has("close_camera"), c.call != Call::kOpenCamera) << c.message_start;
    EXPECT_FALSE(rig.has("transmission off")) << c.message_start;
    EXPECT_EQ(rig.bus->log.back(), "dc1394_free");
  }
}

}  // namespace
}  // namespace vigil::hal::test
