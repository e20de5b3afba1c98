// Reading the `iidc:` block of a camera file (see iidc_config.hpp).
#include "hal/iidc/iidc_config.hpp"

#include <cstdio>

#include "hal/iidc/iidc_modes.hpp"

namespace vigil::hal {
namespace {

// Appends piece by piece: GCC 12 at -O3 warns (-Wrestrict, a false positive) on
// ":" + std::to_string(...) here.
std::string where(const config::YamlNode& n) {
  std::string s = n.source();
  if (n.line() > 0) {
    s += ':';
    s += std::to_string(n.line());
  }
  s += ": ";
  s += n.path();
  return s;
}

std::uint64_t parse_guid(const config::YamlNode& n) {
  const std::string s = n.as_string();
  const char* msg = "expected a 64-bit GUID as hex, e.g. \"0x00b09d0100a01b2c\"";
  if (s.size() < 3 || s.size() > 18 || s[0] != '0' || (s[1] != 'x' && s[1] != 'X')) n.fail(msg);
  std::uint64_t v = 0;
  for (std::size_t i = 2; i < s.size(); ++i) {
    const char c = s[i];
    int d = 0;
    if (c >= '0' && c <= '9') {
      d = c - '0';
    } else if (c >= 'a' && c <= 'f') {
      d = c - 'a' + 10;
    } else if (c >= 'A' && c <= 'F') {
      d = c - 'A' + 10;
    } else {
      n.fail(msg);
    }
    v = v << 4 | static_cast<std::uint64_t>(d);
  }
  return v;
}

}  // namespace

std::string format_guid(std::uint64_t guid) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(guid));
  return buf;
}

IidcConfig parse_iidc_config(const config::YamlNode& iidc, double default_fps) {
  iidc.expect_keys({"guid", "mode", "fps", "bayer", "iso_speed"});
  IidcConfig c;
  c.fps = default_fps;
  if (auto n = iidc.find("guid")) {
    c.guid = parse_guid(*n);
    c.where_guid = where(*n);
  } else {
    c.where_guid = where(iidc) + ".guid";
  }
  if (auto n = iidc.find("mode")) {
    c.mode = n->as_string();
    if (!parse_mode_name(c.mode)) {
      n->fail("unknown mode '" + c.mode +
              "': expected WxH_coding (e.g. 640x480_mono8) or format7_N_coding (e.g. "
              "format7_0_raw8)");
    }
    c.where_mode = where(*n);
  } else {
    c.where_mode = where(iidc) + ".mode";
  }
  if (auto n = iidc.find("fps")) {
    c.fps = n->as_number(config::Range{0.0, 240.0, true, false});
    c.where_fps = where(*n);
  } else {
    c.where_fps = where(iidc) + ".fps";
  }
  if (auto n = iidc.find("bayer")) {
    c.bayer = n->as_enum<BayerPattern>({{"rggb", BayerPattern::kRggb},
                                        {"grbg", BayerPattern::kGrbg},
                                        {"gbrg", BayerPattern::kGbrg},
                                        {"bggr", BayerPattern::kBggr}});
    c.where_bayer = where(*n);
  } else {
    c.where_bayer = where(iidc) + ".bayer";
  }
  if (auto n = iidc.find("iso_speed")) {
    const std::int64_t v = n->as_integer(100, 800);
    if (v != 100 && v != 200 && v != 400 && v != 800) {
      n->fail("expected 100, 200, 400 or 800 (Mbit/s), got " + std::to_string(v));
    }
    c.iso_speed = static_cast<int>(v);
  }
  return c;
}

}  // namespace vigil::hal
