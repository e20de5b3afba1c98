// Mode naming and choice (see iidc_modes.hpp). The fixed modes' sizes and codings are IIDC's
// (dc1394 types.h order), so naming them needs no camera.
#include "hal/iidc/iidc_modes.hpp"

#include <array>
#include <cmath>
#include <vector>

namespace vigil::hal {
namespace {

struct FixedMode {
  dc1394video_mode_t mode;
  int width;
  int height;
  dc1394color_coding_t coding;
};

constexpr std::array<FixedMode, 23> kFixedModes = {{
    {DC1394_VIDEO_MODE_160x120_YUV444, 160, 120, DC1394_COLOR_CODING_YUV444},
    {DC1394_VIDEO_MODE_320x240_YUV422, 320, 240, DC1394_COLOR_CODING_YUV422},
    {DC1394_VIDEO_MODE_640x480_YUV411, 640, 480, DC1394_COLOR_CODING_YUV411},
    {DC1394_VIDEO_MODE_640x480_YUV422, 640, 480, DC1394_COLOR_CODING_YUV422},
    {DC1394_VIDEO_MODE_640x480_RGB8, 640, 480, DC1394_COLOR_CODING_RGB8},
    {DC1394_VIDEO_MODE_640x480_MONO8, 640, 480, DC1394_COLOR_CODING_MONO8},
    {DC1394_VIDEO_MODE_640x480_MONO16, 640, 480, DC1394_COLOR_CODING_MONO16},
    {DC1394_VIDEO_MODE_800x600_YUV422, 800, 600, DC1394_COLOR_CODING_YUV422},
    {DC1394_VIDEO_MODE_800x600_RGB8, 800, 600, DC1394_COLOR_CODING_RGB8},
    {DC1394_VIDEO_MODE_800x600_MONO8, 800, 600, DC1394_COLOR_CODING_MONO8},
    {DC1394_VIDEO_MODE_1024x768_YUV422, 1024, 768, DC1394_COLOR_CODING_YUV422},
    {DC1394_VIDEO_MODE_1024x768_RGB8, 1024, 768, DC1394_COLOR_CODING_RGB8},
    {DC1394_VIDEO_MODE_1024x768_MONO8, 1024, 768, DC1394_COLOR_CODING_MONO8},
    {DC1394_VIDEO_MODE_800x600_MONO16, 800, 600, DC1394_COLOR_CODING_MONO16},
    {DC1394_VIDEO_MODE_1024x768_MONO16, 1024, 768, DC1394_COLOR_CODING_MONO16},
    {DC1394_VIDEO_MODE_1280x960_YUV422, 1280, 960, DC1394_COLOR_CODING_YUV422},
    {DC1394_VIDEO_MODE_1280x960_RGB8, 1280, 960, DC1394_COLOR_CODING_RGB8},
    {DC1394_VIDEO_MODE_1280x960_MONO8, 1280, 960, DC1394_COLOR_CODING_MONO8},
    {DC1394_VIDEO_MODE_1600x1200_YUV422, 1600, 1200, DC1394_COLOR_CODING_YUV422},
    {DC1394_VIDEO_MODE_1600x1200_RGB8, 1600, 1200, DC1394_COLOR_CODING_RGB8},
    {DC1394_VIDEO_MODE_1600x1200_MONO8, 1600, 1200, DC1394_COLOR_CODING_MONO8},
    {DC1394_VIDEO_MODE_1280x960_MONO16, 1280, 960, DC1394_COLOR_CODING_MONO16},
    {DC1394_VIDEO_MODE_1600x1200_MONO16, 1600, 1200, DC1394_COLOR_CODING_MONO16},
}};

constexpr std::array<std::string_view, DC1394_COLOR_CODING_NUM> kCodingNames = {
    "mono8", "yuv411",  "yuv422", "yuv444", "rgb8", "mono16",
    "rgb16", "mono16s", "rgb16s", "raw8",   "raw16"};

constexpr std::array<dc1394framerate_t, DC1394_FRAMERATE_NUM> kRates = {
    DC1394_FRAMERATE_1_875, DC1394_FRAMERATE_3_75, DC1394_FRAMERATE_7_5, DC1394_FRAMERATE_15,
    DC1394_FRAMERATE_30,    DC1394_FRAMERATE_60,   DC1394_FRAMERATE_120, DC1394_FRAMERATE_240};

bool is_format7(dc1394video_mode_t m) {
  return m >= DC1394_VIDEO_MODE_FORMAT7_MIN && m <= DC1394_VIDEO_MODE_FORMAT7_MAX;
}

std::string coding_name(dc1394color_coding_t c) {
  if (c < DC1394_COLOR_CODING_MIN || c > DC1394_COLOR_CODING_MAX) {
    return "coding" + std::to_string(static_cast<int>(c));
  }
  return std::string(kCodingNames[static_cast<std::size_t>(c - DC1394_COLOR_CODING_MIN)]);
}

bool raw8_capable(dc1394color_coding_t c) {
  return c == DC1394_COLOR_CODING_RAW8 || c == DC1394_COLOR_CODING_MONO8;
}

std::string size_text(std::uint32_t w, std::uint32_t h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

std::string dc_error(const char* call, dc1394error_t err) {
  return std::string("iidc: ") + call + ": " + dc1394_error_get_string(err);
}

// One (mode, coding) the camera offers, with what is needed to judge and set it.
struct Candidate {
  std::string name;
  dc1394video_mode_t mode;
  dc1394color_coding_t coding;
  bool format7 = false;
  std::uint32_t width = 0, height = 0;  // fixed: the size; Format_7: the maximum
  dc1394format7mode_t info{};           // Format_7 only
  int rank = 99;                        // automatic choice: lower is better; 99 = unusable
  std::string why_not;                  // empty when usable
};

void judge(Candidate& c, int width, int height) {
  const auto w = static_cast<std::uint32_t>(width);
  const auto h = static_cast<std::uint32_t>(height);
  if (!raw8_capable(c.coding)) {
    c.why_not = "does not deliver 8-bit raw Bayer (needs MONO8 or RAW8)";
    return;
  }
  if (!c.format7) {
    if (c.width != w || c.height != h) {
      c.why_not =
          "delivers " + size_text(c.width, c.height) + ", the camera file says " + size_text(w, h);
      return;
    }
    c.rank = 1;
    return;
  }
  const std::uint32_t ux = c.info.unit_size_x, uy = c.info.unit_size_y;
  if (w > c.width || h > c.height || (ux > 0 && w % ux != 0) || (uy > 0 && h % uy != 0)) {
    c.why_not = "cannot deliver " + size_text(w, h) + " (at most " + size_text(c.width, c.height) +
                " in steps of " + size_text(ux, uy) + ")";
    return;
  }
  c.rank = c.coding == DC1394_COLOR_CODING_RAW8 ? 0 : 2;
}

std::string join_names(const std::vector<Candidate>& cs, bool usable_only) {
  std::string s;
  for (const Candidate& c : cs) {
    if (usable_only && c.rank == 99) continue;
    if (!s.empty()) s += ", ";
    s += c.name;
    if (c.format7 && !usable_only) s += " (up to " + size_text(c.width, c.height) + ")";
  }
  return s.empty() ? "none" : s;
}

std::string rates_text(const dc1394framerates_t& rates) {
  std::string s;
  for (std::uint32_t i = 0; i < rates.num && i < DC1394_FRAMERATE_NUM; ++i) {
    if (!s.empty()) s += ", ";
    s += config::format_number(framerate_fps(rates.framerates[i]));
  }
  return s.empty() ? "none" : s;
}

}  // namespace

std::string mode_name(dc1394video_mode_t mode, dc1394color_coding_t coding) {
  for (const FixedMode& f : kFixedModes) {
    if (f.mode == mode) {
      return std::to_string(f.width) + "x" + std::to_string(f.height) + "_" + coding_name(f.coding);
    }
  }
  if (mode == DC1394_VIDEO_MODE_EXIF) return "exif";
  if (is_format7(mode)) {
    return "format7_" + std::to_string(mode - DC1394_VIDEO_MODE_FORMAT7_MIN) + "_" +
           coding_name(coding);
  }
  return "mode" + std::to_string(static_cast<int>(mode));
}

std::optional<std::pair<dc1394video_mode_t, dc1394color_coding_t>> parse_mode_name(
    std::string_view name) {
  for (const FixedMode& f : kFixedModes) {
    if (mode_name(f.mode, f.coding) == name) return std::pair{f.mode, f.coding};
  }
  constexpr std::string_view prefix = "format7_";
  if (name.size() < prefix.size() + 3 || name.substr(0, prefix.size()) != prefix) {
    return std::nullopt;
  }
  const char n = name[prefix.size()];
  if (n < '0' || n > '7' || name[prefix.size() + 1] != '_') return std::nullopt;
  const std::string_view coding = name.substr(prefix.size() + 2);
  for (std::size_t i = 0; i < kCodingNames.size(); ++i) {
    if (kCodingNames[i] == coding) {
      return std::pair{static_cast<dc1394video_mode_t>(DC1394_VIDEO_MODE_FORMAT7_MIN + (n - '0')),
                       static_cast<dc1394color_coding_t>(DC1394_COLOR_CODING_MIN + i)};
    }
  }
  return std::nullopt;
}

double framerate_fps(dc1394framerate_t rate) {
  // 1.875 * 2^k for k = 0 .. 7.
  return 1.875 * std::ldexp(1.0, static_cast<int>(rate - DC1394_FRAMERATE_MIN));
}

std::optional<dc1394framerate_t> framerate_for(double fps) {
  for (const dc1394framerate_t r : kRates) {
    if (framerate_fps(r) == fps) return r;
  }
  return std::nullopt;
}

std::optional<BayerPattern> bayer_from_filter(dc1394color_filter_t filter) {
  switch (filter) {
    case DC1394_COLOR_FILTER_RGGB:
      return BayerPattern::kRggb;
    case DC1394_COLOR_FILTER_GBRG:
      return BayerPattern::kGbrg;
    case DC1394_COLOR_FILTER_GRBG:
      return BayerPattern::kGrbg;
    case DC1394_COLOR_FILTER_BGGR:
      return BayerPattern::kBggr;
  }
  return std::nullopt;  // not a filter value (a camera that does not report one)
}

std::string_view bayer_name(BayerPattern p) {
  switch (p) {
    case BayerPattern::kRggb:
      return "rggb";
    case BayerPattern::kGrbg:
      return "grbg";
    case BayerPattern::kGbrg:
      return "gbrg";
    case BayerPattern::kBggr:
      return "bggr";
  }
  return "?";
}

std::uint32_t format7_packet_size(int width, int height, double fps, std::uint32_t unit_bytes) {
  if (unit_bytes == 0) return 0;
  const double per_packet = static_cast<double>(width) * height * fps / 8000.0;
  const auto units = static_cast<std::uint32_t>(std::ceil(per_packet / unit_bytes - 1e-9));
  return (units == 0 ? 1 : units) * unit_bytes;
}

std::optional<ModeChoice> choose_mode(IidcDevice& device, const IidcConfig& config, int width,
                                      int height, const std::string& camera, std::string& error) {
  dc1394video_modes_t modes{};
  if (const dc1394error_t err = device.supported_modes(modes); err != DC1394_SUCCESS) {
    error = dc_error("dc1394_video_get_supported_modes", err);
    return std::nullopt;
  }
  std::vector<Candidate> cs;
  for (std::uint32_t i = 0; i < modes.num && i < DC1394_VIDEO_MODE_NUM; ++i) {
    const dc1394video_mode_t m = modes.modes[i];
    if (is_format7(m)) {
      dc1394format7mode_t info{};
      if (const dc1394error_t err = device.format7_mode_info(m, info); err != DC1394_SUCCESS) {
        error = dc_error("dc1394_format7_get_mode_info", err) + " (format7_" +
                std::to_string(m - DC1394_VIDEO_MODE_FORMAT7_MIN) + ")";
        return std::nullopt;
      }
      if (info.present != DC1394_TRUE) continue;
      for (std::uint32_t k = 0; k < info.color_codings.num && k < DC1394_COLOR_CODING_NUM; ++k) {
        Candidate c;
        c.mode = m;
        c.coding = info.color_codings.codings[k];
        c.format7 = true;
        c.width = info.max_size_x;
        c.height = info.max_size_y;
        c.info = info;
        c.name = mode_name(m, c.coding);
        cs.push_back(std::move(c));
      }
      continue;
    }
    for (const FixedMode& f : kFixedModes) {
      if (f.mode != m) continue;
      Candidate c;
      c.mode = m;
      c.coding = f.coding;
      c.width = static_cast<std::uint32_t>(f.width);
      c.height = static_cast<std::uint32_t>(f.height);
      c.name = mode_name(m, f.coding);
      cs.push_back(std::move(c));
    }
  }
  for (Candidate& c : cs)
    judge(c, width, height);
  const std::string size =
      size_text(static_cast<std::uint32_t>(width), static_cast<std::uint32_t>(height));

  const Candidate* pick = nullptr;
  if (!config.mode.empty()) {
    for (const Candidate& c : cs) {
      if (c.name == config.mode) pick = &c;
    }
    if (pick == nullptr) {
      error = config.where_mode + ": '" + config.mode + "' is not a mode of camera " + camera +
              "; it supports: " + join_names(cs, false);
      return std::nullopt;
    }
    if (pick->rank == 99) {
      error = config.where_mode + ": '" + config.mode + "' " + pick->why_not + "; usable at " +
              size + ": " + join_names(cs, true);
      return std::nullopt;
    }
  } else {
    for (const Candidate& c : cs) {
      if (c.rank < 99 && (pick == nullptr || c.rank < pick->rank)) pick = &c;
    }
    if (pick == nullptr) {
      error = config.where_mode + ": camera " + camera +
              " has no mode delivering 8-bit raw Bayer at " + size +
              "; it supports: " + join_names(cs, false);
      return std::nullopt;
    }
  }

  ModeChoice out;
  out.mode = pick->mode;
  out.coding = pick->coding;
  out.format7 = pick->format7;
  out.name = pick->name;
  const std::string fps = config::format_number(config.fps);
  if (!pick->format7) {
    const auto rate = framerate_for(config.fps);
    if (!rate) {
      error = config.where_fps + ": " + fps + " is not a frame rate of fixed mode " + pick->name +
              " (IIDC rates: 1.875, 3.75, 7.5, 15, 30, 60, 120, 240; Format_7 modes take any)";
      return std::nullopt;
    }
    dc1394framerates_t rates{};
    if (const dc1394error_t err = device.supported_framerates(pick->mode, rates);
        err != DC1394_SUCCESS) {
      error = dc_error("dc1394_video_get_supported_framerates", err) + " (" + pick->name + ")";
      return std::nullopt;
    }
    bool offered = false;
    for (std::uint32_t i = 0; i < rates.num && i < DC1394_FRAMERATE_NUM; ++i) {
      offered = offered || rates.framerates[i] == *rate;
    }
    if (!offered) {
      error = config.where_fps + ": " + fps + " is not offered by " + pick->name + " of camera " +
              camera + "; it offers: " + rates_text(rates);
      return std::nullopt;
    }
    out.framerate = *rate;
  } else {
    const std::uint32_t unit = pick->info.unit_packet_size;
    out.packet_size = format7_packet_size(width, height, config.fps, unit);
    if (out.packet_size == 0 || out.packet_size > pick->info.max_packet_size) {
      error = config.where_fps + ": " + fps + " fps at " + size + " needs " +
              std::to_string(out.packet_size) + "-byte packets; " + pick->name +
              " allows at most " + std::to_string(pick->info.max_packet_size) + " (in steps of " +
              std::to_string(unit) + ") at iso_speed " + std::to_string(config.iso_speed);
      return std::nullopt;
    }
  }

  // The sensor's colour filter: the chosen Format_7 mode's, else any Format_7 mode's (the same
  // sensor); fixed modes have no register for it.
  std::optional<BayerPattern> reported;
  if (pick->format7) reported = bayer_from_filter(pick->info.color_filter);
  for (const Candidate& c : cs) {
    if (!reported && c.format7) reported = bayer_from_filter(c.info.color_filter);
  }
  if (config.bayer) {
    if (reported && *reported != *config.bayer) {
      error = config.where_bayer + ": " + std::string(bayer_name(*config.bayer)) + ", but camera " +
              camera + " reports " + std::string(bayer_name(*reported));
      return std::nullopt;
    }
    out.pattern = *config.bayer;
  } else if (reported) {
    out.pattern = *reported;
  } else {
    error = config.where_bayer + ": camera " + camera + " does not report its colour filter for " +
            pick->name + "; set iidc.bayer (rggb, grbg, gbrg or bggr)";
    return std::nullopt;
  }
  return out;
}

}  // namespace vigil::hal
