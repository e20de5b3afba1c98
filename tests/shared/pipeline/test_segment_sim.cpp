// A.a + A.b on the simulated demo workcell (hal/sim/scenarios/demo.yaml): backgrounds learned
// from frames of the empty cell, then the scenario's run (the robot swings, a person walks in,
// stands near the robot and leaves, a box stands on the floor), judged against the renderer's
// ground truth:
//  - completeness (issue 3's proof): every visible pixel of each object of at least 3x3 pixels
//    lies inside a detected silhouette (or is kInvalid: an invalid ray counts as occupied
//    downstream). Colour: all such pixels. Depth: all pixels whose true surface stands in front
//    of the pixel's blind layer (DepthSegmenter::foreground_threshold()) by more than 3 sigma of
//    the sensor's noise there; the strict all-pixel figure is printed too (the feet of a person
//    standing 5 m away are within the noise margin of the floor behind them), and the figure
//    with the blind layer (blind_layer.hpp): a pixel also counts as covered when its true
//    surface (the simulator's noise-free centre-ray point) lies in a blind-layer piece (that
//    space is unseen, so occupied, downstream) or behind the threshold on a segment thinner
//    than the detection capability D;
//  - specificity: background pixels away from the robot and the objects rarely turn foreground
//    (without it, "everything is foreground" would pass the completeness test).
// The robot is foreground too (robot suppression is a later step, B.a).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "shared/pipeline/blind_layer.hpp"
#include "tests/shared/pipeline/sim_frames.hpp"

namespace vigil::pipeline::test {
namespace {

struct RunStats {
  std::string camera;
  int frames = 0;
  int frames_with_objects = 0;
  int strict_ok = 0;    // frames where every pixel of every counting object is covered
  int required_ok = 0;  // same for the required pixels (depth: outside the blind layer)
  int blind_ok = 0;     // same, blind-layer pieces counting as covered (depth)
  long uncovered_blind = 0;
  long object_pixels = 0;
  long uncovered = 0;
  long uncovered_required = 0;
  long exempt_pixels = 0;      // object pixels in the blind layer (depth)
  long far_background = 0;     // background pixels >= 4 px from the robot and the objects
  long far_background_fg = 0;  // of which foreground
  long overflow_frames = 0;
};

// Background pixels at Chebyshev distance > r from every robot / object pixel, by an integral
// image of the dynamic pixels: O(pixels).
void far_background(std::span<const std::uint16_t> truth, int w, int h, int r,
                    std::vector<std::uint32_t>& integral, std::vector<std::uint8_t>& far) {
  const std::size_t W = static_cast<std::size_t>(w) + 1;
  integral.assign(W * (static_cast<std::size_t>(h) + 1), 0);
  for (int y = 0; y < h; ++y) {
    std::uint32_t row = 0;
    for (int x = 0; x < w; ++x) {
      row += truth[static_cast<std::size_t>(y) * w + x] >= sim::kTruthRobot ? 1u : 0u;
      integral[(y + 1) * W + x + 1] = integral[y * W + x + 1] + row;
    }
  }
  far.assign(static_cast<std::size_t>(w) * h, 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t x0 = std::max(x - r, 0), x1 = std::min(x + r, w - 1) + 1;
      const std::size_t y0 = std::max(y - r, 0), y1 = std::min(y + r, h - 1) + 1;
      const std::uint32_t n = integral[y1 * W + x1] - integral[y0 * W + x1] -
                              integral[y1 * W + x0] + integral[y0 * W + x0];
      far[static_cast<std::size_t>(y) * w + x] = n == 0 ? 1 : 0;
    }
  }
}

// Release: every PMD frame (200) and every third colour frame (200 of 600). The aarch64 build
// runs under qemu here (colour: every tenth frame, 60), Debug builds and sanitizers run the
// simulator 10-30x slower (40 PMD and 6 colour frames): the same checks on fewer frames.
#if defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__) && !defined(__aarch64__)
constexpr int kDepthStep = 1;
constexpr int kColourStep = 3;
#elif defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__)
constexpr int kDepthStep = 1;
constexpr int kColourStep = 10;
#else
constexpr int kDepthStep = 5;
constexpr int kColourStep = 100;
#endif

RunStats run_camera(std::size_t index, int step) {
  sim::World world(sim::load_scenario(demo_scenario()));
  const sim::Scenario& sc = world.scenario();
  SimCamera cam(world, index);
  cam.enable_ideal(world);
  const int w = cam.width(), h = cam.height();
  const std::size_t n = static_cast<std::size_t>(w) * h;

  std::unique_ptr<DepthSegmenter> depth;
  std::unique_ptr<ColourSegmenter> colour;
  if (cam.depth())
    depth = std::make_unique<DepthSegmenter>(learn_depth(cam, sc.seed), DepthSegmentParams{});
  else
    colour = std::make_unique<ColourSegmenter>(learn_colour(cam, sc.seed), ColourSegmentParams{});
  Labeller labeller({w, h, 32, w * h, 64});
  std::unique_ptr<BlindLayer> blind;
  if (depth) {
    blind = std::make_unique<BlindLayer>(world.cameras()[index], sc.monitored_volume);
    blind->update(depth->foreground_threshold());
  }
  std::vector<std::uint8_t> in_blind(n);

  std::vector<std::uint8_t> classes(n), exempt(n), far;
  std::vector<std::uint32_t> integral;
  const ImageView<std::uint8_t> view(w, h, classes);
  const sim::PmdNoise pmd;
  RunStats s;
  s.camera = sc.cameras[index].id;
  const int total = static_cast<int>(sc.duration_s * cam.fps());
  for (int k = 0; k < total; k += step) {
    const double t = k / cam.fps();
    world.set_time(t);
    cam.render(world.scene(), sc.seed, static_cast<std::uint64_t>(k), t);
    const SegmentStats st =
        depth ? depth->segment(cam.depth_frame(), view) : colour->segment(cam.bayer_frame(), view);
    EXPECT_TRUE(st.ok);
    const LabellingResult& labels = labeller.label(view);
    EXPECT_TRUE(labels.ok);
    s.overflow_frames += labels.object_overflow;

    // Depth: a pixel is required when its true surface is in front of its blind layer by more
    // than 3 sigma of the range noise the simulator gives it (sigma = range_sigma / amplitude).
    std::fill(exempt.begin(), exempt.end(), 0);
    if (depth) {
      const auto thr = depth->foreground_threshold();
      for (std::size_t i = 0; i < n; ++i) {
        const double a = std::max<double>(cam.ideal_amplitude()[i], pmd.min_amplitude);
        const double sigma = pmd.range_sigma_m / a;
        exempt[i] =
            cam.ideal_valid()[i] != 0 && cam.ideal_range()[i] + 3.0 * sigma < thr[i] ? 0 : 1;
      }
    }
    // Blind layer: the true surface in a piece, or behind the threshold on a segment < D.
    std::fill(in_blind.begin(), in_blind.end(), 0);
    if (depth) {
      const auto thr = depth->foreground_threshold();
      const double d = blind->params().detection_capability_m;
      const cam::CameraModel& model = world.cameras()[index];
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          const std::size_t i = static_cast<std::size_t>(y) * w + x;
          if (cam.truth()[i] < sim::kTruthFirstObject || !cam.ideal_valid()[i]) continue;
          const double r = cam.ideal_range()[i];
          const bool thin = r >= thr[i] && blind->exit_range()[i] - thr[i] < d;
          in_blind[i] = thin || blind->contains(model.back_project(geo::Vec2(x, y), r), 1e-6);
        }
      }
    }
    const Coverage strict = measure_coverage(cam.truth(), view, labels, true);
    const Coverage required = measure_coverage(cam.truth(), view, labels, true, exempt);
    const Coverage with_blind = measure_coverage(cam.truth(), view, labels, true, in_blind);
    ++s.frames;
    if (strict.objects > 0) {
      ++s.frames_with_objects;
      s.strict_ok += strict.covered_objects == strict.objects;
      s.required_ok += required.covered_objects == required.objects;
      s.blind_ok += with_blind.covered_objects == with_blind.objects;
    }
    s.uncovered_blind += with_blind.uncovered_pixels;
    s.object_pixels += strict.object_pixels;
    s.uncovered += strict.uncovered_pixels;
    s.uncovered_required += required.uncovered_pixels;
    for (std::size_t i = 0; i < n; ++i)
      s.exempt_pixels += exempt[i] != 0 && cam.truth()[i] >= sim::kTruthFirstObject;

    far_background(cam.truth(), w, h, 3, integral, far);
    for (std::size_t i = 0; i < n; ++i) {
      if (!far[i]) continue;
      ++s.far_background;
      s.far_background_fg += classes[i] == kForeground;
    }
  }
  std::printf(
      "%s: %d frames, %d with objects; all object pixels covered in %d (%.2f %%), required "
      "pixels in %d (%.2f %%); uncovered pixels %ld (required %ld) of %ld (%ld in the blind "
      "layer); far-background "
      "foreground %.4f %%; overflow frames %ld\n",
      s.camera.c_str(), s.frames, s.frames_with_objects, s.strict_ok,
      100.0 * s.strict_ok / std::max(s.frames_with_objects, 1), s.required_ok,
      100.0 * s.required_ok / std::max(s.frames_with_objects, 1), s.uncovered, s.uncovered_required,
      s.object_pixels, s.exempt_pixels,
      100.0 * static_cast<double>(s.far_background_fg) /
          static_cast<double>(std::max(s.far_background, 1L)),
      s.overflow_frames);
  if (depth)
    std::printf(
        "%s with the blind layer (%zu pieces): all object pixels covered in %d (%.2f %%); "
        "uncovered %ld\n",
        s.camera.c_str(), blind->pieces().size(), s.blind_ok,
        100.0 * s.blind_ok / std::max(s.frames_with_objects, 1), s.uncovered_blind);
  return s;
}

void expect_complete(const RunStats& s, bool strict, int min_frames_with_objects) {
  ASSERT_GE(s.frames_with_objects, min_frames_with_objects) << s.camera;  // not vacuous
  const int ok = strict ? s.strict_ok : s.required_ok;
  // >= 99.9 % of frames; with a few hundred frames that is every frame.
  EXPECT_GE(ok, s.frames_with_objects - s.frames_with_objects / 1000) << s.camera;
}

TEST(SegmentSim, DepthPmd1CoversEveryObjectPixelOutsideTheBlindLayer) {
  const RunStats s = run_camera(0, kDepthStep);
  expect_complete(s, false, 150 / kDepthStep);
  EXPECT_LT(s.far_background_fg, s.far_background / 1000) << "more than 0.1 % false foreground";
  EXPECT_EQ(s.overflow_frames, 0);
}

TEST(SegmentSim, DepthPmd2CoversEveryObjectPixel) {
  const RunStats s = run_camera(1, kDepthStep);
  expect_complete(s, false, 100 / kDepthStep);
  EXPECT_GE(s.strict_ok, s.frames_with_objects - s.frames_with_objects / 1000);
  EXPECT_LT(s.far_background_fg, s.far_background / 1000);
  EXPECT_EQ(s.overflow_frames, 0);
}

TEST(SegmentSim, ColourCol1CoversEveryObjectPixel) {
  const RunStats s = run_camera(2, kColourStep);
  expect_complete(s, true, 600 / kColourStep / 2);
  EXPECT_LT(s.far_background_fg, s.far_background / 10000) << "more than 0.01 % false foreground";
  EXPECT_EQ(s.overflow_frames, 0);
}

TEST(SegmentSim, ColourCol2CoversEveryObjectPixel) {
  const RunStats s = run_camera(3, kColourStep);
  expect_complete(s, true, 600 / kColourStep / 2);
  EXPECT_LT(s.far_background_fg, s.far_background / 10000);
  EXPECT_EQ(s.overflow_frames, 0);
}

}  // namespace
}  // namespace vigil::pipeline::test
