// Mode names against libdc1394's enums, frame rates, Bayer filters and Format_7 packet sizes.
#include <gtest/gtest.h>

#include "hal/iidc/iidc_modes.hpp"

namespace vigil::hal {
namespace {

TEST(IidcModes, NamesRoundTripForEveryModeAndCoding) {
  int named = 0;
  for (int m = DC1394_VIDEO_MODE_MIN; m <= DC1394_VIDEO_MODE_MAX; ++m) {
    if (m == DC1394_VIDEO_MODE_EXIF) continue;
    for (int c = DC1394_COLOR_CODING_MIN; c <= DC1394_COLOR_CODING_MAX; ++c) {
      const auto mode = static_cast<dc1394video_mode_t>(m);
      const std::string name = mode_name(mode, static_cast<dc1394color_coding_t>(c));
      const auto back = parse_mode_name(name);
      ASSERT_TRUE(back) << name;
      EXPECT_EQ(back->first, mode) << name;
      if (m >= DC1394_VIDEO_MODE_FORMAT7_MIN) {
        EXPECT_EQ(back->second, c) << name;
      }
      ++named;
    }
  }
  EXPECT_EQ(named, (DC1394_VIDEO_MODE_NUM - 1) * DC1394_COLOR_CODING_NUM);
}

TEST(IidcModes, NamesMatchLibdc1394) {
  // The fixed modes' sizes and codings against libdc1394's own tables (no camera needed for
  // non-scalable modes).
  for (int m = DC1394_VIDEO_MODE_MIN; m < DC1394_VIDEO_MODE_EXIF; ++m) {
    const auto mode = static_cast<dc1394video_mode_t>(m);
    std::uint32_t w = 0, h = 0;
    ASSERT_EQ(dc1394_get_image_size_from_video_mode(nullptr, mode, &w, &h), DC1394_SUCCESS);
    dc1394color_coding_t coding{};
    ASSERT_EQ(dc1394_get_color_coding_from_video_mode(nullptr, mode, &coding), DC1394_SUCCESS);
    const std::string name = mode_name(mode, coding);
    EXPECT_EQ(name.rfind(std::to_string(w) + "x" + std::to_string(h) + "_", 0), 0u) << name;
    const auto back = parse_mode_name(name);
    ASSERT_TRUE(back) << name;
    EXPECT_EQ(back->second, coding) << name;
  }
  EXPECT_EQ(mode_name(DC1394_VIDEO_MODE_640x480_MONO8, DC1394_COLOR_CODING_RAW8), "640x480_mono8");
  EXPECT_EQ(mode_name(DC1394_VIDEO_MODE_FORMAT7_3, DC1394_COLOR_CODING_RAW8), "format7_3_raw8");
  EXPECT_FALSE(parse_mode_name("format7_8_raw8"));
  EXPECT_FALSE(parse_mode_name("format7_0_raw9"));
  EXPECT_FALSE(parse_mode_name("640x480"));
  EXPECT_FALSE(parse_mode_name(""));
}

TEST(IidcModes, FrameRatesMatchLibdc1394) {
  for (int r = DC1394_FRAMERATE_MIN; r <= DC1394_FRAMERATE_MAX; ++r) {
    float fps = 0;
    ASSERT_EQ(dc1394_framerate_as_float(static_cast<dc1394framerate_t>(r), &fps), DC1394_SUCCESS);
    EXPECT_EQ(framerate_fps(static_cast<dc1394framerate_t>(r)), static_cast<double>(fps));
    EXPECT_EQ(framerate_for(static_cast<double>(fps)), static_cast<dc1394framerate_t>(r));
  }
  EXPECT_FALSE(framerate_for(25));
  EXPECT_FALSE(framerate_for(29.97));
}

TEST(IidcModes, BayerFilters) {
  EXPECT_EQ(bayer_from_filter(DC1394_COLOR_FILTER_RGGB), BayerPattern::kRggb);
  EXPECT_EQ(bayer_from_filter(DC1394_COLOR_FILTER_GBRG), BayerPattern::kGbrg);
  EXPECT_EQ(bayer_from_filter(DC1394_COLOR_FILTER_GRBG), BayerPattern::kGrbg);
  EXPECT_EQ(bayer_from_filter(DC1394_COLOR_FILTER_BGGR), BayerPattern::kBggr);
  EXPECT_FALSE(bayer_from_filter(static_cast<dc1394color_filter_t>(0)));
}

TEST(IidcModes, Format7PacketSize) {
  EXPECT_EQ(format7_packet_size(640, 480, 30, 4), 1152u);  // exactly 1152 bytes per 125 us
  EXPECT_EQ(format7_packet_size(640, 480, 30, 8), 1152u);
  EXPECT_EQ(format7_packet_size(640, 480, 30, 100), 1200u);  // rounded up to the unit
  EXPECT_EQ(format7_packet_size(752, 480, 30, 4), 1356u);    // 1353.6 -> 1356
  EXPECT_EQ(format7_packet_size(640, 480, 0.001, 4), 4u);    // at least one unit
  EXPECT_EQ(format7_packet_size(640, 480, 30, 0), 0u);
}

}  // namespace
}  // namespace vigil::hal
