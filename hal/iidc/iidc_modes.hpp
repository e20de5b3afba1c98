#pragma once
// IIDC video modes as the camera file names them, and the choice of the mode, frame rate and
// Bayer pattern that deliver what the pipeline needs: width x height bytes of 8-bit raw Bayer
// mosaic per frame.
//
// Names: a fixed (non-scalable) mode is "WxH_coding" ("640x480_mono8", "1024x768_yuv422"); a
// scalable Format_7 mode with a colour coding is "format7_N_coding" ("format7_0_raw8").
// 8-bit raw Bayer comes from RAW8 (Format_7) or MONO8: on a Bayer sensor, IIDC cameras deliver
// the unprocessed mosaic in their MONO8 modes. Automatic choice prefers, in this order, a
// Format_7 mode with RAW8 (it says what it is and reports its filter), a fixed MONO8 mode of
// exactly the requested size, a Format_7 mode with MONO8. A Format_7 ROI starts at the sensor's
// top-left corner (0, 0): calibrate the camera in the same mode.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "hal/api/frame.hpp"
#include "hal/iidc/iidc_config.hpp"
#include "hal/iidc/iidc_device.hpp"

namespace vigil::hal {

// Name of a fixed mode ("640x480_mono8", "exif") or of a Format_7 mode with a coding
// ("format7_0_raw8"); `coding` is ignored for fixed modes. O(1).
std::string mode_name(dc1394video_mode_t mode, dc1394color_coding_t coding);
// Inverse of mode_name: the mode and its coding; nullopt for an unknown name. O(number of
// modes).
std::optional<std::pair<dc1394video_mode_t, dc1394color_coding_t>> parse_mode_name(
    std::string_view name);

// IIDC rate enum for an fps value (exact: 1.875, 3.75, 7.5, 15, 30, 60, 120, 240).
std::optional<dc1394framerate_t> framerate_for(double fps);
double framerate_fps(dc1394framerate_t rate);
std::optional<BayerPattern> bayer_from_filter(dc1394color_filter_t filter);
std::string_view bayer_name(BayerPattern p);  // "rggb", ...

// Format_7 bytes per isochronous packet for width x height x fps (8000 packets per second),
// rounded up to unit_bytes. 0 when unit_bytes is 0.
std::uint32_t format7_packet_size(int width, int height, double fps, std::uint32_t unit_bytes);

struct ModeChoice {
  dc1394video_mode_t mode = DC1394_VIDEO_MODE_640x480_MONO8;
  dc1394color_coding_t coding = DC1394_COLOR_CODING_MONO8;
  bool format7 = false;
  dc1394framerate_t framerate = DC1394_FRAMERATE_30;  // fixed modes
  std::uint32_t packet_size = 0;                      // Format_7
  BayerPattern pattern = BayerPattern::kRggb;
  std::string name;
};

// Queries the open camera through `device` and picks the mode for config (explicit or
// automatic), its frame rate and the Bayer pattern. `camera` names the camera in messages. On
// failure returns nullopt and sets `error`, prefixed with the config key it concerns, e.g.
//   col1.yaml:9: iidc.mode: '640x480_rgb8' does not deliver 8-bit raw Bayer (needs MONO8 or
//   RAW8); usable at 640x480: format7_0_raw8, 640x480_mono8
// Start-up only.
std::optional<ModeChoice> choose_mode(IidcDevice& device, const IidcConfig& config, int width,
                                      int height, const std::string& camera, std::string& error);

}  // namespace vigil::hal
