#pragma once
// The `iidc:` block of a colour camera's camera file, e.g.
//   iidc: {guid: "0x00b09d0100a01b2c", mode: format7_0_raw8, fps: 30}
// Keys (all optional):
//   guid       the camera's 64-bit GUID as hex "0x..." (quoted or plain); absent: the only
//              camera on the bus (an error when there are several)
//   mode       WxH_coding ("640x480_mono8") or format7_N_coding ("format7_0_raw8"); absent: the
//              best mode delivering 8-bit raw Bayer at the camera file's width x height
//              (format7 RAW8, then a fixed MONO8 mode, then format7 MONO8)
//   fps        frame rate, > 0 and <= 240 (fixed modes: one of the IIDC rates 1.875 .. 240);
//              absent: the caller's default (the camera file's fps)
//   bayer      rggb | grbg | gbrg | bggr: the sensor's colour filter; absent: as the camera
//              reports it (format7 colour filter register); if both, they must agree
//   iso_speed  100 | 200 | 400 | 800 Mbit/s (800 switches the camera to 1394b mode); default 400
// Errors are config::Error naming file, line, key and reason. Errors found only when the camera
// is known (unknown GUID, unsupported mode) name the same key through IidcConfig::where_*.
#include <cstdint>
#include <optional>
#include <string>

#include "hal/api/frame.hpp"
#include "shared/config/yaml_reader.hpp"

namespace vigil::hal {

struct IidcConfig {
  std::optional<std::uint64_t> guid;
  std::string mode;  // empty: automatic
  double fps = 30.0;
  std::optional<BayerPattern> bayer;
  int iso_speed = 400;
  // Prefixes for messages about each key: "col1.yaml:9: iidc.guid" from a file; the bare key
  // path when the configuration was built in code.
  std::string where_guid = "iidc.guid";
  std::string where_mode = "iidc.mode";
  std::string where_fps = "iidc.fps";
  std::string where_bayer = "iidc.bayer";
};

// Reads the `iidc` mapping. default_fps: used when `fps` is absent. Throws config::Error.
// Start-up only.
IidcConfig parse_iidc_config(const config::YamlNode& iidc, double default_fps);

// "0x00b09d0100a01b2c" (16 hex digits).
std::string format_guid(std::uint64_t guid);

}  // namespace vigil::hal
