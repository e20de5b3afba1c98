// Recording read back by independent readers: cv::imread for the PGM files, a tiny .npy parser
// written here from the numpy format spec, and yaml-cpp for the sidecars. Frames are synthetic
// (edge values: invalid, clamped, NaN) and rendered from the demo scenario.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <vector>

#include "hal/sim/recorder.hpp"
#include "hal/sim/render_colour.hpp"
#include "hal/sim/render_depth.hpp"
#include "hal/sim/rng.hpp"
#include "hal/sim/scenario.hpp"
#include "hal/sim/world.hpp"
#include "tests/hal/sim/sim_test_util.hpp"

namespace vigil::sim {
namespace {

namespace fs = std::filesystem;

std::vector<unsigned char> read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Independent .npy v1.0 reader for '<f4' 2-D arrays (numpy format spec): magic, version,
// little-endian header length, Python-literal dict, data.
struct Npy {
  int rows = 0, cols = 0;
  std::vector<float> data;
};
Npy read_npy(const fs::path& p) {
  const std::vector<unsigned char> b = read_bytes(p);
  Npy out;
  EXPECT_GE(b.size(), 10u);
  if (b.size() < 10) return out;
  EXPECT_EQ(std::memcmp(b.data(), "\x93NUMPY", 6), 0);
  EXPECT_EQ(b[6], 1);
  EXPECT_EQ(b[7], 0);
  const std::size_t hlen = b[8] | (static_cast<std::size_t>(b[9]) << 8);
  EXPECT_EQ((10 + hlen) % 64, 0u) << "data must start 64-byte aligned";
  const std::string header(b.begin() + 10, b.begin() + 10 + static_cast<long>(hlen));
  EXPECT_EQ(header.back(), '\n');
  EXPECT_NE(header.find("'descr': '<f4'"), std::string::npos) << header;
  EXPECT_NE(header.find("'fortran_order': False"), std::string::npos) << header;
  const auto s = header.find("'shape': (");
  EXPECT_NE(s, std::string::npos);
  if (std::sscanf(header.c_str() + s, "'shape': (%d, %d)", &out.rows, &out.cols) != 2) {
    ADD_FAILURE() << header;
    return out;
  }
  const std::size_t n = static_cast<std::size_t>(out.rows) * static_cast<std::size_t>(out.cols);
  EXPECT_EQ(b.size(), 10 + hlen + 4 * n);
  if (b.size() != 10 + hlen + 4 * n) return out;
  out.data.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char* q = b.data() + 10 + hlen + 4 * i;
    const std::uint32_t u = q[0] | (std::uint32_t{q[1]} << 8) | (std::uint32_t{q[2]} << 16) |
                            (std::uint32_t{q[3]} << 24);
    std::memcpy(&out.data[i], &u, 4);
  }
  return out;
}

void expect_same_bits(float a, float b, std::size_t i) {
  std::uint32_t ua = 0, ub = 0;
  std::memcpy(&ua, &a, 4);
  std::memcpy(&ub, &b, 4);
  if (std::isnan(a) || std::isnan(b)) {
    EXPECT_TRUE(std::isnan(a) && std::isnan(b)) << "pixel " << i;
  } else {
    EXPECT_EQ(ua, ub) << "pixel " << i << ": " << a << " vs " << b;
  }
}

// In-memory PMD frame with its own storage.
struct DepthBuffers {
  int w, h;
  std::vector<float> range, amplitude;
  std::vector<std::uint8_t> valid;
  std::vector<std::uint16_t> truth;
  DepthBuffers(int width, int height)
      : w(width), h(height), range(n()), amplitude(n()), valid(n()), truth(n()) {}
  std::size_t n() const { return static_cast<std::size_t>(w) * static_cast<std::size_t>(h); }
  DepthFrameView view() { return {w, h, range, amplitude, valid, truth}; }
};
struct BayerBuffers {
  int w, h;
  std::vector<std::uint8_t> raw;
  std::vector<std::uint16_t> truth;
  BayerBuffers(int width, int height)
      : w(width), h(height), raw(static_cast<std::size_t>(w * h)), truth(raw.size()) {}
  BayerFrameView view() { return {w, h, raw, truth}; }
};

// Compares one recorded PMD frame with the in-memory frame, through OpenCV and the .npy reader.
void check_depth_files(const fs::path& dir, const YAML::Node& files, DepthBuffers& f, bool truth) {
  const cv::Mat mm =
      cv::imread((dir / files["range_mm"].as<std::string>()).string(), cv::IMREAD_ANYDEPTH);
  ASSERT_FALSE(mm.empty());
  ASSERT_EQ(mm.type(), CV_16UC1);
  ASSERT_EQ(mm.rows, f.h);
  ASSERT_EQ(mm.cols, f.w);
  const cv::Mat mask =
      cv::imread((dir / files["valid"].as<std::string>()).string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(mask.type(), CV_8UC1);
  ASSERT_EQ(mask.rows, f.h);
  const Npy range = read_npy(dir / files["range_m"].as<std::string>());
  ASSERT_EQ(range.rows, f.h);
  ASSERT_EQ(range.cols, f.w);
  const Npy amp = read_npy(dir / files["amplitude"].as<std::string>());
  ASSERT_EQ(amp.data.size(), f.n());
  cv::Mat tr;
  if (truth) {
    tr = cv::imread((dir / files["truth"].as<std::string>()).string(), cv::IMREAD_ANYDEPTH);
    ASSERT_EQ(tr.type(), CV_16UC1);
  } else {
    EXPECT_FALSE(files["truth"].IsDefined());
  }
  for (int y = 0; y < f.h; ++y) {
    for (int x = 0; x < f.w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y * f.w + x);
      const bool valid = f.valid[i] != 0;
      const std::uint16_t got_mm = mm.at<std::uint16_t>(y, x);
      if (!valid) {
        ASSERT_EQ(got_mm, 0) << i;
        ASSERT_EQ(mask.at<std::uint8_t>(y, x), 0) << i;
        ASSERT_TRUE(std::isnan(range.data[i])) << i;
      } else {
        const double want = std::round(static_cast<double>(f.range[i]) * 1000.0);
        ASSERT_EQ(got_mm, static_cast<std::uint16_t>(std::clamp(want, 1.0, 65535.0))) << i;
        ASSERT_EQ(mask.at<std::uint8_t>(y, x), 255) << i;
        expect_same_bits(range.data[i], f.range[i], i);
      }
      expect_same_bits(amp.data[i], f.amplitude[i], i);
      if (truth) {
        ASSERT_EQ(tr.at<std::uint16_t>(y, x), f.truth[i]) << i;
      }
    }
  }
}

void check_bayer_files(const fs::path& dir, const YAML::Node& files, BayerBuffers& f, bool truth) {
  const cv::Mat raw =
      cv::imread((dir / files["bayer"].as<std::string>()).string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(raw.type(), CV_8UC1);
  ASSERT_EQ(raw.rows, f.h);
  ASSERT_EQ(raw.cols, f.w);
  for (int y = 0; y < f.h; ++y) {
    for (int x = 0; x < f.w; ++x) {
      ASSERT_EQ(raw.at<std::uint8_t>(y, x), f.raw[static_cast<std::size_t>(y * f.w + x)]);
    }
  }
  // OpenCV names Bayer patterns by row 1, columns 1-2: our RGGB is its "BG".
  cv::Mat bgr;
  cv::cvtColor(raw, bgr, cv::COLOR_BayerBG2BGR);
  EXPECT_EQ(bgr.type(), CV_8UC3);
  if (truth) {
    const cv::Mat tr =
        cv::imread((dir / files["truth"].as<std::string>()).string(), cv::IMREAD_ANYDEPTH);
    ASSERT_EQ(tr.type(), CV_16UC1);
    for (int y = 0; y < f.h; ++y) {
      for (int x = 0; x < f.w; ++x) {
        ASSERT_EQ(tr.at<std::uint16_t>(y, x), f.truth[static_cast<std::size_t>(y * f.w + x)]);
      }
    }
  }
}

void check_sidecar_calibration(const YAML::Node& s, const RecordedCamera& c) {
  EXPECT_EQ(s["format_version"].as<int>(), 1);
  EXPECT_EQ(s["id"].as<std::string>(), c.id);
  EXPECT_EQ(s["type"].as<std::string>(), c.model.type == cam::SensorType::kPmd ? "pmd" : "colour");
  EXPECT_EQ(s["level"].as<int>(), c.level);
  EXPECT_EQ(s["width"].as<int>(), c.model.intrinsics.width);
  EXPECT_EQ(s["height"].as<int>(), c.model.intrinsics.height);
  EXPECT_EQ(s["fps"].as<double>(), c.model.fps);
  EXPECT_EQ(s["intrinsics"]["fx"].as<double>(), c.model.intrinsics.fx);  // %.17g round-trips
  EXPECT_EQ(s["intrinsics"]["cy"].as<double>(), c.model.intrinsics.cy);
  EXPECT_EQ(s["camera_matrix"][0][2].as<double>(), c.model.intrinsics.cx);
  ASSERT_EQ(s["distortion"].size(), 5u);
  EXPECT_EQ(s["distortion"][0].as<double>(), c.model.intrinsics.k1);
  EXPECT_EQ(s["distortion"][4].as<double>(), c.model.intrinsics.k3);
  ASSERT_EQ(s["camera_to_world"].size(), 4u);
  const Eigen::Matrix4d m = c.model.camera_to_world.matrix();
  for (int r = 0; r < 4; ++r) {
    ASSERT_EQ(s["camera_to_world"][r].size(), 4u);
    for (int k = 0; k < 4; ++k)
      EXPECT_EQ(s["camera_to_world"][r][k].as<double>(), m(r, k));
  }
  if (c.model.type == cam::SensorType::kColour) {
    EXPECT_EQ(s["bayer_pattern"].as<std::string>(), "RGGB");
  }
}

cam::CameraModel pmd_at(const geo::Vec3& p) {
  return cam::pmd_vision_19k(cam::look_at(p, geo::Vec3(0, 0, 0)));
}

TEST(RecordOracle, SyntheticFramesReadBackExactly) {
  test_util::TempDir tmp("vigil_oracle_record_");
  const fs::path out = tmp.path() / "rec";
  std::vector<RecordedCamera> cams = {
      {"pmd_a", pmd_at({2, 1, 2}), 4},
      {"col_a", cam::colour_firewire(cam::look_at({-2, 1, 2}, {0, 0, 0})), 1}};
  cams[0].model.fps = 5;
  RecorderOptions opt;
  opt.truth = true;
  opt.object_ids = {"person", "box"};
  opt.scenario = "synthetic \"scenario\".yaml";
  opt.seed = 42;
  Recorder rec(out, cams, opt);  // copies cams

  DepthBuffers d(160, 120);
  for (std::size_t i = 0; i < d.n(); ++i) {
    d.valid[i] = (i % 7 == 0) ? 0 : 1;
    d.range[i] = d.valid[i] ? 0.1f + 0.00037f * static_cast<float>(i) : 0.0f;
    d.amplitude[i] = static_cast<float>(i % 100) / 99.0f;
    d.truth[i] = static_cast<std::uint16_t>(i % 5);
  }
  d.range[1] = 0.0002f;  // valid but below 0.5 mm: must stay non-zero (1)
  d.range[2] = 70.0f;    // above 65.535 m: clamped to 65535
  d.range[3] = 0.0015f;  // rounds to 2 mm (not truncated)
  d.range[4] = 1.2344f;  // 1234 mm
  d.truth[5] = 65535;    // full 16-bit range survives the big-endian PGM
  BayerBuffers b(640, 480);
  for (std::size_t i = 0; i < b.raw.size(); ++i) {
    b.raw[i] = static_cast<std::uint8_t>((i * 37) & 0xFF);
    b.truth[i] = static_cast<std::uint16_t>((i * 13) % 700);
  }
  rec.write_depth(0, 0, 0.0, d.view());
  rec.write_colour(1, 0, 0.0, b.view());
  rec.write_depth(0, 1, 0.2, d.view());
  rec.finish();

  const YAML::Node index = YAML::LoadFile((out / "recording.yaml").string());
  EXPECT_EQ(index["scenario"].as<std::string>(), opt.scenario);
  EXPECT_EQ(index["seed"].as<std::uint64_t>(), 42u);
  ASSERT_EQ(index["cameras"].size(), 2u);
  EXPECT_EQ(index["cameras"][1].as<std::string>(), "col_a");

  const YAML::Node sp = YAML::LoadFile((out / "pmd_a" / "camera.yaml").string());
  check_sidecar_calibration(sp, cams[0]);
  EXPECT_EQ(sp["frame_count"].as<int>(), 2);
  ASSERT_EQ(sp["frames"].size(), 2u);
  EXPECT_EQ(sp["frames"][1]["index"].as<int>(), 1);
  EXPECT_DOUBLE_EQ(sp["frames"][1]["t"].as<double>(), 0.2);
  EXPECT_EQ(sp["truth_ids"][3].as<std::string>(), "person");
  EXPECT_EQ(sp["truth_ids"][4].as<std::string>(), "box");
  EXPECT_EQ(sp["frames"][1]["files"]["range_mm"].as<std::string>(), "range_mm_000001.pgm");
  check_depth_files(out / "pmd_a", sp["frames"][1]["files"], d, true);

  const cv::Mat mm =
      cv::imread((out / "pmd_a" / "range_mm_000000.pgm").string(), cv::IMREAD_ANYDEPTH);
  EXPECT_EQ(mm.at<std::uint16_t>(0, 0), 0);  // i = 0 is invalid
  EXPECT_EQ(mm.at<std::uint16_t>(0, 1), 1);
  EXPECT_EQ(mm.at<std::uint16_t>(0, 2), 65535);
  EXPECT_EQ(mm.at<std::uint16_t>(0, 3), 2);
  EXPECT_EQ(mm.at<std::uint16_t>(0, 4), 1234);
  const cv::Mat tr = cv::imread((out / "pmd_a" / "truth_000000.pgm").string(), cv::IMREAD_ANYDEPTH);
  EXPECT_EQ(tr.at<std::uint16_t>(0, 5), 65535);

  const YAML::Node sc = YAML::LoadFile((out / "col_a" / "camera.yaml").string());
  check_sidecar_calibration(sc, cams[1]);
  EXPECT_EQ(sc["frame_count"].as<int>(), 1);
  check_bayer_files(out / "col_a", sc["frames"][0]["files"], b, true);
}

TEST(RecordOracle, RenderedDemoFramesReadBackExactly) {
  Scenario demo = load_scenario(fs::path(VIGIL_SOURCE_DIR) / "hal/sim/scenarios/demo.yaml");
  // Colour cameras at 160x120 (same 90 degree aperture): the 640x480 renderer's start-up takes
  // seconds in sanitizer builds; full-size files are covered by the synthetic test above.
  for (CameraSpec& c : demo.cameras) {
    if (c.type != cam::SensorType::kColour) continue;
    c.intrinsics.width = 160;
    c.intrinsics.height = 120;
    c.intrinsics.fx = c.intrinsics.fy = 80.0;
    c.intrinsics.cx = 79.5;
    c.intrinsics.cy = 59.5;
  }
  World world(std::move(demo));
  const Scenario& sc = world.scenario();
  std::vector<RecordedCamera> cams;
  for (std::size_t i = 0; i < sc.cameras.size(); ++i) {
    cams.push_back({sc.cameras[i].id, world.cameras()[i], sc.cameras[i].level});
  }
  test_util::TempDir tmp("vigil_oracle_record_");
  Recorder rec(tmp.path(), cams);  // copies cams; without truth images

  constexpr int kFrames = 2;
  std::vector<DepthBuffers> depth;
  std::vector<BayerBuffers> colour;
  for (std::size_t i = 0; i < sc.cameras.size(); ++i) {
    const cam::CameraModel& m = world.cameras()[i];
    std::optional<DepthRenderer> dr;
    std::optional<ColourRenderer> cr;
    if (m.type == cam::SensorType::kPmd) {
      dr.emplace(m, world.scene(), PmdNoise{});
    } else {
      cr.emplace(m, world.scene(), ColourNoise{});
    }
    for (int k = 0; k < kFrames; ++k) {
      const double t = 5.0 + k / m.fps;  // the person is in the cell: robot and object in view
      world.set_time(t);
      const std::uint64_t seed =
          frame_seed(sc.seed, static_cast<std::uint32_t>(i), static_cast<std::uint64_t>(k));
      if (dr) {
        DepthBuffers& f = depth.emplace_back(m.intrinsics.width, m.intrinsics.height);
        dr->render(world.scene(), seed, f.view());
        rec.write_depth(i, static_cast<std::uint64_t>(k), t, f.view());
      } else {
        BayerBuffers& f = colour.emplace_back(m.intrinsics.width, m.intrinsics.height);
        cr->render(world.scene(), seed, t, f.view());
        rec.write_colour(i, static_cast<std::uint64_t>(k), t, f.view());
      }
    }
  }
  rec.finish();

  std::size_t di = 0, ci = 0;
  for (std::size_t i = 0; i < sc.cameras.size(); ++i) {
    const fs::path dir = tmp.path() / sc.cameras[i].id;
    const YAML::Node s = YAML::LoadFile((dir / "camera.yaml").string());
    check_sidecar_calibration(s, cams[i]);
    ASSERT_EQ(s["frames"].size(), static_cast<std::size_t>(kFrames));
    EXPECT_EQ(s["frame_count"].as<int>(), kFrames);
    for (int k = 0; k < kFrames; ++k) {
      const YAML::Node files = s["frames"][k]["files"];
      if (cams[i].model.type == cam::SensorType::kPmd) {
        DepthBuffers& f = depth[di++];
        // A rendered PMD frame of the demo has both valid and invalid pixels.
        EXPECT_GT(std::count(f.valid.begin(), f.valid.end(), 1), 0);
        check_depth_files(dir, files, f, false);
      } else {
        check_bayer_files(dir, files, colour[ci++], false);
      }
    }
  }
}

TEST(RecordOracle, ErrorsNameThePath) {
  test_util::TempDir tmp("vigil_oracle_record_");
  const fs::path file = tmp.path() / "plain_file";
  std::ofstream(file) << "x";
  try {
    Recorder rec(file / "sub", {{"c", pmd_at({1, 1, 1}), 0}});
    FAIL() << "no error";
  } catch (const RecordError& e) {
    EXPECT_NE(
        std::string(e.what()).find("cannot create directory '" + (file / "sub").string() + "'"),
        std::string::npos)
        << e.what();
  }
  const std::vector<std::uint8_t> px(4, 0);
  if (fs::exists("/dev/full")) {  // writes fail with ENOSPC, as on a full disk
    try {
      write_pgm("/dev/full", 2, 2, std::span<const std::uint8_t>(px));
      FAIL() << "no error";
    } catch (const RecordError& e) {
      EXPECT_EQ(std::string(e.what()), "cannot write '/dev/full': No space left on device");
    }
  }
  EXPECT_THROW(write_pgm(tmp.path() / "x.pgm", 3, 2, std::span<const std::uint8_t>(px)),
               std::invalid_argument);
  EXPECT_THROW(Recorder(tmp.path() / "r", {{"../up", pmd_at({1, 1, 1}), 0}}),
               std::invalid_argument);
  try {
    write_npy(tmp.path() / "missing_dir" / "a.npy", 1, 1, std::vector<float>{1.0f});
    FAIL() << "no error";
  } catch (const RecordError& e) {
    EXPECT_EQ(std::string(e.what()), "cannot create file '" +
                                         (tmp.path() / "missing_dir" / "a.npy").string() +
                                         "': No such file or directory");
  }
}

TEST(RecordOracle, NpyHeaderIsPaddedTo64Bytes) {
  for (const auto& [r, c] : std::vector<std::pair<int, int>>{{1, 1}, {120, 160}, {100000, 99999}}) {
    const std::string h = npy_header_f32(r, c);
    EXPECT_EQ(h.size() % 64, 0u);
    EXPECT_EQ(h.back(), '\n');
    EXPECT_EQ(static_cast<unsigned char>(h[8]) + 256 * static_cast<unsigned char>(h[9]),
              static_cast<int>(h.size()) - 10);
  }
}

}  // namespace
}  // namespace vigil::sim
