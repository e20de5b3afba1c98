// A.a segmentation + A.b labelling per frame on simulator frames of the demo workcell (pmd1:
// PMD 160x120; col1: colour 640x480 Bayer), ours side by side with a reference built from OpenCV
// in the same run, single thread (cv::setNumThreads(1)):
//   depth:  cv::compare (range < per-pixel threshold) + cv::inRange (amplitude band) + validity,
//           cv::morphologyEx close, cv::connectedComponentsWithStats, silhouettes by
//           cv::findContours + cv::convexHull;
//   colour: cv::cvtColor Bayer -> BGR, global gain by cv::mean, cv::absdiff + cv::threshold
//           against the demosaiced background, any channel -> mask, close, CCL, hulls.
// The reference does the same job (same thresholds where they exist); it is not bit-identical
// (demosaiced colour, a non-robust mean gain). Per-stage medians (wall) and the per-frame median
// of this thread's CPU time, allocations per frame, and the ratios reference / ours are printed
// at the end. Issue 3's budget for the whole camera pipeline: PMD <= 0.3 ms, colour <= 3 ms.
#define VIGIL_DEFINE_ALLOC_COUNTER  // own executable: the only definition
// GCC 12 cannot see that the counter's operator new/delete pair malloc with free.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#include "tests/support/alloc_counter.hpp"
#pragma GCC diagnostic pop

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <initializer_list>
#include <limits>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "tests/shared/pipeline/sim_frames.hpp"

namespace {

namespace pl = vigil::pipeline;
namespace sim = vigil::sim;
using Clock = std::chrono::steady_clock;

double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

double ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Medians by "pipeline/stage" and allocations per frame by pipeline, for the summary.
std::map<std::string, double>& medians() {
  static std::map<std::string, double> m;
  return m;
}
std::map<std::string, double>& allocs_per_frame() {
  static std::map<std::string, double> a;
  return a;
}

// Frames rendered once: the background learned from the empty cell, then frames spread over
// the scenario's 20 s (robot moving, person walking in and out, box).
struct Frames {
  std::unique_ptr<sim::World> world;
  // Depth.
  pl::DepthBackgroundModel depth_model;
  std::vector<std::vector<float>> range, amplitude;
  std::vector<std::vector<std::uint8_t>> valid;
  // Colour.
  pl::ColourBackgroundModel colour_model;
  std::vector<std::vector<std::uint8_t>> raw;
};

const Frames& frames() {
  static const Frames f = [] {
    Frames r;
    r.world = std::make_unique<sim::World>(sim::load_scenario(pl::test::demo_scenario()));
    sim::World& w = *r.world;
    const std::uint64_t seed = w.scenario().seed;
    pl::test::SimCamera pmd(w, 0), col(w, 2);
    r.depth_model = pl::test::learn_depth(pmd, seed);
    r.colour_model = pl::test::learn_colour(col, seed);
    const int n = 40;
    for (int k = 0; k < n; ++k) {
      const double t = w.scenario().duration_s * k / n;
      w.set_time(t);
      pmd.render(w.scene(), seed, static_cast<std::uint64_t>(t * pmd.fps()), t);
      r.range.emplace_back(pmd.range().begin(), pmd.range().end());
      r.amplitude.emplace_back(pmd.amplitude().begin(), pmd.amplitude().end());
      r.valid.emplace_back(pmd.valid().begin(), pmd.valid().end());
      col.render(w.scene(), seed, static_cast<std::uint64_t>(t * col.fps()), t);
      r.raw.emplace_back(col.raw().begin(), col.raw().end());
    }
    return r;
  }();
  return f;
}

// Stage marks inside a frame: mark(i) records the time since the previous mark as stage i.
// Storage is reserved up front so that timing allocates nothing inside the measured loop.
class StageTimer {
 public:
  static constexpr std::size_t kMaxStages = 4;
  explicit StageTimer(std::size_t frames) {
    for (auto& v : times_)
      v.reserve(frames + 1);
  }
  void start() { last_ = Clock::now(); }
  void mark(std::size_t stage) {
    const auto now = Clock::now();
    times_[stage].push_back(ms(last_, now));
    last_ = now;
  }
  void clear() {
    for (auto& v : times_)
      v.clear();
  }
  const std::vector<double>& times(std::size_t stage) const { return times_[stage]; }

 private:
  std::array<std::vector<double>, kMaxStages> times_;
  Clock::time_point last_;
};

// Runs frame(k, timer) once per iteration over `count` frames; records the stage medians under
// the names `stages`, the median CPU time per frame ("pipeline/cpu") and allocations per frame.
template <class Frame>
void run(benchmark::State& state, const std::string& pipeline,
         std::initializer_list<const char*> stages, std::size_t count, Frame&& frame) {
  const auto n = static_cast<std::size_t>(state.max_iterations);
  StageTimer timer(n);
  std::vector<double> cpu;
  cpu.reserve(n + 1);
  timer.start();
  frame(std::size_t{0}, timer);  // warm-up: lets OpenCV size its buffers
  timer.clear();
  std::size_t i = 0;
  const vigil::test::AllocationScope allocs;
  for (auto _ : state) {
    const double c0 = thread_cpu_ms();
    timer.start();
    frame(i % count, timer);
    cpu.push_back(thread_cpu_ms() - c0);
    ++i;
  }
  const long long allocations = allocs.count();
  const double a =
      static_cast<double>(allocations) / static_cast<double>(std::max<std::size_t>(i, 1));
  state.counters["allocs_per_frame"] = a;
  state.counters["median_cpu_ms"] = median(cpu);
  allocs_per_frame()[pipeline] = a;
  medians()[pipeline + "/cpu"] = median(cpu);
  std::size_t k = 0;
  for (const char* name : stages)
    medians()[pipeline + "/" + name] = median(timer.times(k++));
}

void BM_DepthOurs(benchmark::State& state) {
  const Frames& f = frames();
  pl::DepthSegmenter seg(f.depth_model, pl::DepthSegmentParams{});
  pl::Labeller labeller({160, 120, 32, 160 * 120, 64});
  std::vector<std::uint8_t> classes(160 * 120);
  std::size_t components = 0;
  run(state, "depth_ours", {"segment", "label"}, f.range.size(), [&](std::size_t k, StageTimer& t) {
    const pl::DepthFrame frame{160, 120, f.range[k], f.valid[k], f.amplitude[k]};
    seg.segment(frame, {160, 120, classes});
    t.mark(0);
    components = labeller.label({160, 120, classes}).components.size();
    t.mark(1);
  });
  state.counters["components"] = static_cast<double>(components);
}

// Silhouettes the OpenCV way: outer contours of the mask, convex hull of each.
std::size_t cv_silhouettes(const cv::Mat& mask, std::vector<std::vector<cv::Point>>& contours,
                           std::vector<cv::Point>& hull) {
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  std::size_t corners = 0;
  for (const auto& c : contours) {
    cv::convexHull(c, hull);
    corners += hull.size();
  }
  return corners;
}

void BM_DepthOpenCv(benchmark::State& state) {
  const Frames& f = frames();
  // The same thresholds as ours: foreground below the per-pixel range threshold, or amplitude
  // outside its band (from the model, as DepthSegmenter computes them).
  const pl::DepthSegmenter ours(f.depth_model, pl::DepthSegmentParams{});
  const pl::DepthSegmentParams p;
  const pl::DepthBackgroundModel& m = f.depth_model;
  cv::Mat thr(120, 160, CV_32F), lo(120, 160, CV_32F), hi(120, 160, CV_32F);
  for (std::size_t i = 0; i < 160 * 120; ++i) {
    const int j = static_cast<int>(i);
    thr.at<float>(j) = std::min(ours.foreground_threshold()[i], std::numeric_limits<float>::max());
    const float tol =
        p.amplitude_k_sigma * m.amplitude_sigma[i] + p.amplitude_rel_tolerance * m.amplitude[i];
    lo.at<float>(j) = m.known(i) ? m.amplitude[i] - tol : -1e30f;
    hi.at<float>(j) = m.known(i) ? m.amplitude[i] + tol : 1e30f;
  }
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
  cv::Mat by_range, above_lo, below_hi, valid_mask, mask, closed, labels, stats, centroids;
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Point> hull;
  run(state, "depth_opencv", {"segment", "ccl", "hulls"}, f.range.size(),
      [&](std::size_t k, StageTimer& t) {
        const cv::Mat range(120, 160, CV_32F, const_cast<float*>(f.range[k].data()));
        const cv::Mat amp(120, 160, CV_32F, const_cast<float*>(f.amplitude[k].data()));
        const cv::Mat valid(120, 160, CV_8U, const_cast<std::uint8_t*>(f.valid[k].data()));
        cv::compare(range, thr, by_range, cv::CMP_LT);
        cv::compare(amp, lo, above_lo, cv::CMP_GE);
        cv::compare(amp, hi, below_hi, cv::CMP_LE);
        cv::bitwise_and(above_lo, below_hi, above_lo);  // inside the band
        cv::bitwise_not(above_lo, above_lo);
        cv::bitwise_or(by_range, above_lo, mask);
        cv::compare(valid, 0, valid_mask, cv::CMP_NE);
        cv::bitwise_and(mask, valid_mask, mask);
        cv::morphologyEx(mask, closed, cv::MORPH_CLOSE, kernel);
        t.mark(0);
        cv::connectedComponentsWithStats(closed, labels, stats, centroids, 8, CV_32S);
        t.mark(1);
        cv_silhouettes(closed, contours, hull);
        t.mark(2);
      });
}

void BM_ColourOurs(benchmark::State& state) {
  const Frames& f = frames();
  pl::ColourSegmenter seg(f.colour_model, pl::ColourSegmentParams{});
  pl::Labeller labeller({640, 480, 32, 640 * 480, 64});
  std::vector<std::uint8_t> mask(640 * 480);
  std::size_t components = 0;
  run(state, "colour_ours", {"segment", "label"}, f.raw.size(), [&](std::size_t k, StageTimer& t) {
    seg.segment({640, 480, f.raw[k]}, {640, 480, mask});
    t.mark(0);
    components = labeller.label({640, 480, mask}).components.size();
    t.mark(1);
  });
  state.counters["components"] = static_cast<double>(components);
}

void BM_ColourOpenCv(benchmark::State& state) {
  const Frames& f = frames();
  // Background as a mosaic, demosaiced once. OpenCV names Bayer codes after the second row's
  // second and third pixels: an RGGB sensor is COLOR_BayerBG2BGR.
  cv::Mat bg_raw(480, 640, CV_8U);
  for (std::size_t i = 0; i < 640 * 480; ++i)
    bg_raw.at<std::uint8_t>(static_cast<int>(i)) =
        cv::saturate_cast<std::uint8_t>(f.colour_model.mean_dn[i]);
  cv::Mat bg_bgr;
  cv::cvtColor(bg_raw, bg_bgr, cv::COLOR_BayerBG2BGR);
  const double bg_mean = cv::mean(bg_raw)[0];
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
  cv::Mat bgr, scaled, diff, gray, mask, closed, labels, stats, centroids;
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Point> hull;
  const double threshold = 12.0;  // about ours: 5 sigma of ~2 DN plus a few % of the value
  run(state, "colour_opencv", {"demosaic", "segment", "ccl", "hulls"}, f.raw.size(),
      [&](std::size_t k, StageTimer& t) {
        const cv::Mat raw(480, 640, CV_8U, const_cast<std::uint8_t*>(f.raw[k].data()));
        cv::cvtColor(raw, bgr, cv::COLOR_BayerBG2BGR);
        t.mark(0);
        const double gain = cv::mean(raw)[0] / bg_mean;
        bg_bgr.convertTo(scaled, -1, gain);
        cv::absdiff(bgr, scaled, diff);
        cv::threshold(diff, diff, threshold, 255, cv::THRESH_BINARY);
        cv::cvtColor(diff, gray, cv::COLOR_BGR2GRAY);  // any channel set -> > 0
        cv::threshold(gray, mask, 0, 255, cv::THRESH_BINARY);
        cv::morphologyEx(mask, closed, cv::MORPH_CLOSE, kernel);
        t.mark(1);
        cv::connectedComponentsWithStats(closed, labels, stats, centroids, 8, CV_32S);
        t.mark(2);
        cv_silhouettes(closed, contours, hull);
        t.mark(3);
      });
}

// A.b alone on the same masks (ours from the colour frames): our labeller (components, stats,
// pixel lists, silhouettes) vs cv::connectedComponentsWithStats with the default algorithm and
// with BBDT (labels and stats only, no silhouettes).
const std::vector<std::vector<std::uint8_t>>& colour_masks() {
  static const std::vector<std::vector<std::uint8_t>> masks = [] {
    const Frames& f = frames();
    pl::ColourSegmenter seg(f.colour_model, pl::ColourSegmentParams{});
    std::vector<std::vector<std::uint8_t>> out;
    for (const auto& raw : f.raw) {
      out.emplace_back(640 * 480);
      seg.segment({640, 480, raw}, {640, 480, out.back()});
    }
    return out;
  }();
  return masks;
}

void BM_LabelOurs(benchmark::State& state) {
  const auto& masks = colour_masks();
  pl::Labeller labeller({640, 480, 32, 640 * 480, 64});
  run(state, "label_ours", {"label"}, masks.size(), [&](std::size_t k, StageTimer& t) {
    benchmark::DoNotOptimize(labeller.label({640, 480, masks[k]}).components.size());
    t.mark(0);
  });
}

void BM_LabelOpenCv(benchmark::State& state) {
  const auto& masks = colour_masks();
  const int algorithm = static_cast<int>(state.range(0));
  cv::Mat labels, stats, centroids;
  run(state, algorithm == cv::CCL_BBDT ? "label_cv_bbdt" : "label_cv_default", {"label"},
      masks.size(), [&](std::size_t k, StageTimer& t) {
        const cv::Mat m(480, 640, CV_8U, const_cast<std::uint8_t*>(masks[k].data()));
        benchmark::DoNotOptimize(
            cv::connectedComponentsWithStats(m, labels, stats, centroids, 8, CV_32S, algorithm));
        t.mark(0);
      });
}

BENCHMARK(BM_DepthOurs)->Iterations(2000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DepthOpenCv)->Iterations(2000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ColourOurs)->Iterations(300)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ColourOpenCv)->Iterations(300)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LabelOurs)->Iterations(300)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LabelOpenCv)
    ->Arg(cv::CCL_DEFAULT)
    ->Arg(cv::CCL_BBDT)
    ->Iterations(300)
    ->Unit(benchmark::kMicrosecond);

double med(const std::string& name) {
  const auto it = medians().find(name);
  return it == medians().end() ? 0.0 : it->second;
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();

  auto& a = allocs_per_frame();
  std::printf(
      "\nMedians per frame (stages: wall ms; totals: this thread's CPU ms), ratio = OpenCV / "
      "ours\n");
  if (med("depth_ours/cpu") > 0 && med("depth_opencv/cpu") > 0) {
    const double s = med("depth_ours/segment"), l = med("depth_ours/label"),
                 c = med("depth_ours/cpu");
    const double rs = med("depth_opencv/segment"),
                 rl = med("depth_opencv/ccl") + med("depth_opencv/hulls");
    const double rc = med("depth_opencv/cpu");
    std::printf("PMD 160x120     A.a segment           %8.4f | OpenCV %8.4f  ratio %5.1fx\n", s, rs,
                rs / s);
    std::printf(
        "PMD 160x120     A.b label+silhouettes %8.4f | OpenCV %8.4f  ratio %5.1fx (CCL %.4f + "
        "hulls %.4f)\n",
        l, rl, rl / l, med("depth_opencv/ccl"), med("depth_opencv/hulls"));
    std::printf(
        "PMD 160x120     A.a+A.b               %8.4f | OpenCV %8.4f  ratio %5.1fx; allocs/frame "
        "%.0f | %.1f; %.0f %% of the 0.3 ms camera budget\n",
        c, rc, rc / c, a["depth_ours"], a["depth_opencv"], 100.0 * c / 0.3);
  }
  if (med("colour_ours/cpu") > 0 && med("colour_opencv/cpu") > 0) {
    const double s = med("colour_ours/segment"), l = med("colour_ours/label"),
                 c = med("colour_ours/cpu");
    const double rs = med("colour_opencv/demosaic") + med("colour_opencv/segment");
    const double rl = med("colour_opencv/ccl") + med("colour_opencv/hulls");
    const double rc = med("colour_opencv/cpu");
    std::printf(
        "colour 640x480  A.a segment           %8.4f | OpenCV %8.4f  ratio %5.1fx (demosaic %.4f + "
        "subtract %.4f)\n",
        s, rs, rs / s, med("colour_opencv/demosaic"), med("colour_opencv/segment"));
    std::printf(
        "colour 640x480  A.b label+silhouettes %8.4f | OpenCV %8.4f  ratio %5.1fx (CCL %.4f + "
        "hulls %.4f)\n",
        l, rl, rl / l, med("colour_opencv/ccl"), med("colour_opencv/hulls"));
    std::printf(
        "colour 640x480  A.a+A.b               %8.4f | OpenCV %8.4f  ratio %5.1fx; allocs/frame "
        "%.0f | %.1f; %.0f %% of the 3 ms camera budget\n",
        c, rc, rc / c, a["colour_ours"], a["colour_opencv"], 100.0 * c / 3.0);
  }
  if (med("label_ours/cpu") > 0) {
    const double o = med("label_ours/cpu");
    std::printf(
        "same 640x480 masks: ours %.4f ms (%.0f allocs) | CCL default %.4f ms (%.1f allocs) ratio "
        "%.1fx | CCL BBDT %.4f ms (%.1f allocs) ratio %.1fx\n",
        o, a["label_ours"], med("label_cv_default/cpu"), a["label_cv_default"],
        med("label_cv_default/cpu") / o, med("label_cv_bbdt/cpu"), a["label_cv_bbdt"],
        med("label_cv_bbdt/cpu") / o);
  }
  return 0;
}
