// A.d's per-pixel surface margin (cone_hull.hpp "Near plane") and the range noise model it shares
// with B.a (range_noise.hpp), against hand-computed values: sigma = 5 mm / amplitude, the margin
// max(5 cm, 5 sigma) capped at 1 m, each pixel's start range - margin, an object's start the
// minimum over its pixels (not its minimum range minus one margin), the corners' range of a
// reduced pixel list, and the cone the gateway builds from level-2 pixels with amplitude.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "shared/camera/camera_model.hpp"
#include "shared/pipeline/cone_hull.hpp"
#include "shared/pipeline/labelling.hpp"
#include "shared/pipeline/object_summary.hpp"
#include "shared/pipeline/range_noise.hpp"
#include "shared/pipeline/robot_render.hpp"

namespace vigil::pipeline {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

TEST(RangeNoise, SigmaFollowsTheAmplitude) {
  EXPECT_FLOAT_EQ(range_sigma(1.0f, 0.005f), 0.005f);
  EXPECT_FLOAT_EQ(range_sigma(0.5f, 0.005f), 0.01f);
  EXPECT_FLOAT_EQ(range_sigma(0.05f, 0.005f), 0.1f);
  EXPECT_FLOAT_EQ(range_sigma(0.03f, 0.005f), 0.005f / 0.03f);  // the PMD's confidence limit
  EXPECT_FLOAT_EQ(range_sigma(2.0f, 0.005f), 0.005f);           // saturated: as at 1
  EXPECT_EQ(range_sigma(0.0f, 0.005f), kInf);
  EXPECT_EQ(range_sigma(-0.1f, 0.005f), kInf);
  EXPECT_EQ(range_sigma(kNaN, 0.005f), kInf);
  EXPECT_EQ(kPmdSigmaAtUnitAmplitudeM, 0.005f);
  EXPECT_EQ(RobotClassifyParams{}.sigma_at_unit_amplitude_m, kPmdSigmaAtUnitAmplitudeM);
}

TEST(RangeNoise, ToleranceIsClampedKSigma) {
  // B.a's defaults: 5 sigma within [3 cm, 1 m].
  const float k1 = 5.0f * 0.005f;
  EXPECT_FLOAT_EQ(noise_tolerance(1.0f, k1, 0.03f, 1.0f), 0.03f);  // 2.5 cm: the floor
  EXPECT_FLOAT_EQ(noise_tolerance(0.5f, k1, 0.03f, 1.0f), 0.05f);
  EXPECT_FLOAT_EQ(noise_tolerance(0.05f, k1, 0.03f, 1.0f), 0.5f);
  EXPECT_FLOAT_EQ(noise_tolerance(0.01f, k1, 0.03f, 1.0f), 1.0f);  // 2.5 m: the cap
  EXPECT_EQ(noise_tolerance(0.0f, k1, 0.03f, 1.0f), 1.0f);         // unusable: the widest
  EXPECT_EQ(noise_tolerance(kNaN, k1, 0.03f, 1.0f), 1.0f);
  EXPECT_EQ(noise_tolerance(kInf, k1, 0.03f, 1.0f), 0.03f);  // as amplitude 1
  EXPECT_EQ(fixed_noise_tolerance(k1, 0.03f, 1.0f), 0.03f);
  EXPECT_EQ(fixed_noise_tolerance(k1, 0.01f, 1.0f), k1);
}

TEST(SurfaceMargin, FollowsSigmaAboveTheFloorUpToTheCap) {
  const SurfaceMargin m;  // 5 cm floor, 5 sigma, 1 m cap
  EXPECT_EQ(m.min_m, 0.05f);
  EXPECT_EQ(m.k_sigma, 5.0f);
  EXPECT_EQ(m.max_m, 1.0f);
  EXPECT_FLOAT_EQ(m.at(1.0f), 0.05f);            // 2.5 cm: the floor
  EXPECT_FLOAT_EQ(m.at(0.5f), 0.05f);            // 5 cm exactly
  EXPECT_FLOAT_EQ(m.at(0.25f), 0.1f);            // sigma 2 cm
  EXPECT_FLOAT_EQ(m.at(0.05f), 0.5f);            // sigma 10 cm
  EXPECT_FLOAT_EQ(m.at(0.03f), 0.025f / 0.03f);  // 0.83 m at the confidence limit
  EXPECT_FLOAT_EQ(m.at(0.02f), 1.0f);            // 1.25 m: the cap
  EXPECT_EQ(m.at(0.0f), 1.0f);                   // no usable amplitude: the cap
  EXPECT_EQ(m.at(kNaN), 1.0f);
  EXPECT_EQ(m.fixed(), 0.05f);  // no amplitude image: the fixed sigma, under the floor
  // A floor above the cap wins; a zero floor leaves 5 sigma.
  SurfaceMargin high;
  high.min_m = 2.0f;
  EXPECT_EQ(high.at(0.01f), 2.0f);
  EXPECT_EQ(high.at(1.0f), 2.0f);
  SurfaceMargin none;
  none.min_m = 0.0f;
  EXPECT_FLOAT_EQ(none.at(1.0f), 0.025f);
  // Invalid members: +inf, the whole ray.
  for (float SurfaceMargin::*member :
       {&SurfaceMargin::min_m, &SurfaceMargin::k_sigma, &SurfaceMargin::sigma_at_unit_amplitude_m,
        &SurfaceMargin::max_m}) {
    for (const float bad : {kNaN, -0.01f, kInf}) {
      SurfaceMargin b;
      b.*member = bad;
      EXPECT_EQ(b.at(0.5f), kInf);
      EXPECT_EQ(pixel_start_range(3.0f, b.at(0.5f)), 0.0);
    }
  }
}

TEST(SurfaceMargin, PixelStartAndConeStart) {
  EXPECT_DOUBLE_EQ(pixel_start_range(3.0f, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(pixel_start_range(0.25f, 0.5), -0.25);  // margin beyond the range
  EXPECT_EQ(pixel_start_range(0.0f, 0.05), 0.0);           // unknown depth: the whole ray
  EXPECT_EQ(pixel_start_range(-1.0f, 0.05), 0.0);
  EXPECT_EQ(pixel_start_range(kNaN, 0.05), 0.0);
  EXPECT_EQ(pixel_start_range(kInf, 0.05), 0.0);
  EXPECT_EQ(pixel_start_range(3.0f, std::numeric_limits<double>::quiet_NaN()), 0.0);
  EXPECT_EQ(pixel_start_range(3.0f, -0.01), 0.0);
  EXPECT_DOUBLE_EQ(cone_start_of(2.5), 2.5);
  EXPECT_EQ(cone_start_of(-0.25), 0.0);
  EXPECT_EQ(cone_start_of(std::numeric_limits<double>::infinity()), 0.0);
  EXPECT_EQ(cone_start_of(std::numeric_limits<double>::quiet_NaN()), 0.0);
  // The one-margin form (the robot's shadow cones) is unchanged.
  EXPECT_DOUBLE_EQ(cone_start_range(2.0f, 0.0), 2.0);
  EXPECT_DOUBLE_EQ(cone_start_range(2.0f, 0.05), 2.0 - 0.05);
  EXPECT_EQ(cone_start_range(0.03f, 0.05), 0.0);
}

// Two pixels of one object: a near bright one (2.0 m, amplitude 1: margin 5 cm, start 1.95) and
// a far dark one (2.6 m, amplitude 0.02: margin 1 m, start 1.6). The object starts at 1.6, not
// at its minimum range minus 5 cm (1.95).
constexpr int kW = 20, kH = 10;

struct Frame {
  std::vector<std::uint8_t> mask = std::vector<std::uint8_t>(kW * kH, kBackground);
  std::vector<float> range = std::vector<float>(kW * kH, 9.0f);
  std::vector<float> amplitude = std::vector<float>(kW * kH, 1.0f);
  void set(int x, int y, float r, float a) {
    const std::size_t i = static_cast<std::size_t>(y) * kW + static_cast<std::size_t>(x);
    mask[i] = kForeground;
    range[i] = r;
    amplitude[i] = a;
  }
  ImageView<const float> range_view() const { return {kW, kH, range}; }
  ImageView<const float> amplitude_view() const { return {kW, kH, amplitude}; }
};

TEST(SurfaceMargin, ObjectStartIsTheMinimumOverItsPixels) {
  Frame f;
  f.set(5, 4, 2.0f, 1.0f);
  f.set(6, 4, 2.6f, 0.02f);
  f.set(7, 4, 2.3f, 0.25f);  // margin 10 cm: start 2.2
  Labeller lab({kW, kH, 4, 64, 16});
  const LabellingResult& r = lab.label({kW, kH, f.mask});
  ASSERT_EQ(r.components.size(), 1u);
  const Component& c = r.components[0];
  const ObjectSummary with = summarize(c, f.range_view(), f.amplitude_view());
  EXPECT_EQ(with.min_range_m, 2.0f);
  EXPECT_NEAR(with.min_start_m, 1.6, 1e-6);
  EXPECT_EQ(with.min_start_m, static_cast<double>(2.6f) - static_cast<double>(1.0f));
  // The corners of a reduced list: the start plus the fixed margin (1.65), rounded down.
  EXPECT_NEAR(with.reduced_range_m, 1.65f, 1e-6f);
  EXPECT_LE(static_cast<double>(with.reduced_range_m) - SurfaceMargin{}.fixed(), with.min_start_m);
  EXPECT_GT(
      static_cast<double>(std::nextafter(with.reduced_range_m, kInf)) - SurfaceMargin{}.fixed(),
      with.min_start_m);
  // Without an amplitude image: the fixed sigma (5 cm) everywhere, the old rule; the corners
  // carry the minimum range itself.
  const ObjectSummary without = summarize(c, f.range_view());
  EXPECT_EQ(without.min_start_m, static_cast<double>(2.0f) - static_cast<double>(0.05f));
  EXPECT_EQ(without.reduced_range_m, 2.0f);
  // A floor of 30 cm (PipelineSettings::surface_margin_m) above the near pixel's sigma.
  SurfaceMargin wide;
  wide.min_m = 0.3f;
  EXPECT_NEAR(summarize(c, f.range_view(), f.amplitude_view(), wide).min_start_m, 1.6, 1e-6);
  EXPECT_NEAR(summarize(c, f.range_view(), {}, wide).min_start_m, 1.7, 1e-6);
  // An amplitude image of another shape: every pixel the widest margin (1 m).
  const ImageView<const float> narrow(10, kH, std::span(f.amplitude).first(10 * kH));
  EXPECT_NEAR(summarize(c, f.range_view(), narrow).min_start_m, 1.0, 1e-6);
  // An unusable range: start 0 (the whole ray), corners at 0.
  f.range[4 * kW + 7] = 0.0f;
  const ObjectSummary unknown = summarize(c, f.range_view(), f.amplitude_view());
  EXPECT_EQ(unknown.min_start_m, 0.0);
  EXPECT_EQ(unknown.reduced_range_m, 0.0f);
  // Colour: nothing measured.
  EXPECT_EQ(summarize(c, {}, {}).min_start_m, std::numeric_limits<double>::infinity());
}

TEST(SurfaceMargin, ReducedListCarriesTheStartEquivalentRange) {
  Frame f;
  for (int x = 2; x < 14; ++x)
    for (int y = 2; y < 8; ++y)
      f.set(x, y, 3.0f + 0.01f * static_cast<float>(x), 0.8f);
  f.set(13, 7, 3.5f, 0.03f);  // a dark corner pixel: margin 0.83 m, start 2.67
  Labeller lab({kW, kH, 4, 16, 16});
  const Component& c = lab.label({kW, kH, f.mask}).components[0];
  const ObjectSummary sum = summarize(c, f.range_view(), f.amplitude_view());
  EXPECT_NEAR(sum.min_start_m, 3.5 - 0.025 / 0.03, 1e-6);
  std::vector<wire::PixelSample> out(16);
  const PixelListResult pl = object_pixel_samples(c, sum, f.range_view(), out);
  ASSERT_TRUE(pl.reduced);
  ASSERT_EQ(pl.count, c.silhouette.size());
  for (std::size_t i = 0; i < pl.count; ++i)
    EXPECT_EQ(out[i].range, sum.reduced_range_m);
  // As pixels of amplitude 1 (what the gateway fills in), the list starts no later than the
  // object.
  double start = kInf;
  for (std::size_t i = 0; i < pl.count; ++i)
    start = std::min(start, pixel_start_range(out[i].range, SurfaceMargin{}.fixed()));
  EXPECT_LE(start, sum.min_start_m);
  EXPECT_NEAR(start, sum.min_start_m, 1e-6);
}

// The gateway's level-2 path with amplitude gives the camera's cone for the object's minimum
// start, also when the nearest pixel is not the one with the smallest start.
TEST(SurfaceMargin, GatewayLevel2ConeStartsAtTheMinimumStart) {
  const cam::CameraModel c = cam::pmd_vision_19k(cam::look_at({1.85, 1.85, 2.85}, {0, 0, 0.8}));
  const geo::Aabb box{geo::Vec3(-2, -2, 0), geo::Vec3(2, 2, 3)};
  ConeHullBuilder builder(c, box, 16);
  const std::vector<wire::PixelSample> px{{80, 60, 3.0f}, {81, 60, 3.4f}, {80, 61, 3.1f}};
  const std::vector<float> amp{1.0f, 0.04f, 0.5f};  // starts 2.95, 2.775, 3.05
  geo::FixedPolytope<cone_vertex_capacity(16), cone_plane_capacity(16)> gw, cam_cone, old;
  const ConeResult rg = builder.build_from_pixels(px, amp, true, SurfaceMargin{}, gw);
  ASSERT_TRUE(rg.ok());
  const std::vector<geo::Pixel> sil{{80, 60}, {81, 60}, {80, 61}};
  const double start = static_cast<double>(3.4f) - static_cast<double>(SurfaceMargin{}.at(0.04f));
  EXPECT_NEAR(start, 3.4 - 0.625, 1e-6);
  const ConeResult rc = builder.build(sil, start, cam_cone);
  EXPECT_EQ(rg.z_near, rc.z_near);
  ASSERT_EQ(gw.vertices().size(), cam_cone.vertices().size());
  for (std::size_t i = 0; i < gw.vertices().size(); ++i)
    EXPECT_EQ(gw.vertices()[i], cam_cone.vertices()[i]);
  // The old rule (minimum range minus 5 cm) starts later: the dark pixel's surface may lie
  // 0.625 m in front of its 3.4 m.
  const ConeResult ro = builder.build_from_pixels(px, true, 0.05, old);
  EXPECT_GT(ro.z_near, rg.z_near + 0.01);
  // Without amplitude the new form is the old rule (5 cm as a float).
  const ConeResult rf = builder.build_from_pixels(px, {}, true, SurfaceMargin{}, gw);
  const ConeResult rof = builder.build_from_pixels(px, true, static_cast<double>(0.05f), old);
  EXPECT_EQ(rf.z_near, rof.z_near);
  // An amplitude per pixel or none: anything else is bad input (the safe state).
  EXPECT_EQ(
      builder.build_from_pixels(px, std::span(amp).first(2), true, SurfaceMargin{}, gw).status,
      ConeStatus::kBadInput);
  const std::vector<wire::Point3f> pts(6);
  EXPECT_EQ(
      builder.build_from_points(pts, std::span(amp).first(2), true, SurfaceMargin{}, gw).status,
      ConeStatus::kBadInput);
}

}  // namespace
}  // namespace vigil::pipeline
