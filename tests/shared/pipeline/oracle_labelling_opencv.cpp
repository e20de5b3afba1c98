// A.b labelling against OpenCV: cv::connectedComponentsWithStats (8-connectivity) on random
// masks (same partition, same area and bounding box per component), silhouettes against
// cv::convexHull of the component's pixels and against its external contour (cv::findContours);
// the mask morphology against cv::morphologyEx / cv::dilate (3x3, default border); the range
// median against cv::medianBlur where both are defined alike (all pixels valid, interior).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "shared/pipeline/labelling.hpp"
#include "shared/pipeline/mask_morphology.hpp"
#include "shared/pipeline/range_median.hpp"

namespace vigil::pipeline {
namespace {

// Random blobs: a random field thresholded after a box blur, so that components of all sizes
// and shapes (holes, spirals, diagonal contacts) appear; plus salt noise.
cv::Mat random_mask(int w, int h, std::mt19937& rng, double fill) {
  cv::Mat noise(h, w, CV_32F);
  std::uniform_real_distribution<float> u(0, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      noise.at<float>(y, x) = u(rng);
  const int k = 1 + 2 * static_cast<int>(rng() % 4);
  cv::blur(noise, noise, cv::Size(k, k));
  cv::Mat mask(h, w, CV_8U);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool salt = rng() % 200 == 0;
      mask.at<std::uint8_t>(y, x) =
          (noise.at<float>(y, x) < fill) != salt ? kForeground : kBackground;
    }
  return mask;
}

ImageView<const std::uint8_t> view(const cv::Mat& m) {
  return {
      m.cols, m.rows,
      std::span<const std::uint8_t>(m.ptr<std::uint8_t>(0), static_cast<std::size_t>(m.total()))};
}

TEST(LabellingVsOpenCv, SamePartitionAndStatsOnRandomMasks) {
  std::mt19937 rng(2024);
  const int sizes[][2] = {{160, 120}, {640, 480}, {37, 29}, {1, 50}, {50, 1}, {65, 64}};
  int masks = 0;
  for (const auto& s : sizes) {
    const int w = s[0], h = s[1];
    Labeller l({w, h, ((w + 1) / 2) * ((h + 1) / 2), w * h, 4});  // silhouettes: next test
    for (const double fill : {0.2, 0.45, 0.5, 0.55, 0.8}) {
      const cv::Mat mask = random_mask(w, h, rng, fill);
      cv::Mat labels, stats, centroids;
      const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
      const LabellingResult& r = l.label(view(mask));
      ASSERT_TRUE(r.ok);
      ASSERT_EQ(static_cast<int>(r.components.size()), n - 1) << w << "x" << h << " " << fill;
      std::vector<std::int32_t> ours(static_cast<std::size_t>(w) * h);
      ASSERT_TRUE(paint_labels(r, {w, h, ours}));
      std::map<int, int> ours_to_cv, cv_to_ours;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const int a = ours[static_cast<std::size_t>(y) * w + x];
          const int b = labels.at<int>(y, x);
          ASSERT_EQ(a == 0, b == 0);
          if (a == 0) continue;
          ASSERT_EQ(ours_to_cv.emplace(a, b).first->second, b) << x << "," << y;
          ASSERT_EQ(cv_to_ours.emplace(b, a).first->second, a) << x << "," << y;
        }
      for (const auto& [a, b] : ours_to_cv) {
        const Component& k = r.components[static_cast<std::size_t>(a - 1)];
        EXPECT_EQ(static_cast<int>(k.pixel_count), stats.at<int>(b, cv::CC_STAT_AREA));
        EXPECT_EQ(k.box.x0, stats.at<int>(b, cv::CC_STAT_LEFT));
        EXPECT_EQ(k.box.y0, stats.at<int>(b, cv::CC_STAT_TOP));
        EXPECT_EQ(k.box.x1 - k.box.x0 + 1, stats.at<int>(b, cv::CC_STAT_WIDTH));
        EXPECT_EQ(k.box.y1 - k.box.y0 + 1, stats.at<int>(b, cv::CC_STAT_HEIGHT));
      }
      ++masks;
    }
  }
  EXPECT_EQ(masks, 30);
}

TEST(LabellingVsOpenCv, SilhouettesAreTheConvexHullOfPixelsAndOfTheContour) {
  std::mt19937 rng(7);
  const int w = 160, h = 120;
  Labeller l({w, h, w * h / 4, w * h, 256});
  int compared = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const cv::Mat mask = random_mask(w, h, rng, 0.35 + 0.05 * trial);
    const LabellingResult& r = l.label(view(mask));
    ASSERT_TRUE(r.ok);
    for (const Component& k : r.components) {
      std::vector<cv::Point> pixels;
      for (const geo::Pixel& p : k.pixels)
        pixels.emplace_back(p.x, p.y);
      ASSERT_EQ(pixels.size(), k.pixel_count);
      std::vector<cv::Point> hull;
      cv::convexHull(pixels, hull, /*clockwise=*/false, /*returnPoints=*/true);
      ASSERT_EQ(hull.size(), k.silhouette.size());
      for (const cv::Point& c : hull)
        EXPECT_NE(std::find(k.silhouette.begin(), k.silhouette.end(), geo::Pixel{c.x, c.y}),
                  k.silhouette.end());
      // The component's external contour has the same hull and lies inside the silhouette.
      cv::Mat own = cv::Mat::zeros(h, w, CV_8U);
      for (const geo::Pixel& p : k.pixels)
        own.at<std::uint8_t>(p.y, p.x) = 255;
      std::vector<std::vector<cv::Point>> contours;
      cv::findContours(own, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
      ASSERT_EQ(contours.size(), 1u);  // one 8-connected component, one outer contour
      for (const cv::Point& c : contours[0])
        EXPECT_TRUE(inside_silhouette(k.silhouette, c.x, c.y));
      std::vector<cv::Point> contour_hull;
      cv::convexHull(contours[0], contour_hull, false, true);
      EXPECT_EQ(contour_hull.size(), hull.size());
      if (hull.size() >= 3) {
        EXPECT_DOUBLE_EQ(cv::contourArea(contour_hull), cv::contourArea(hull));
      }
      ++compared;
    }
  }
  EXPECT_GT(compared, 100);
}

TEST(MorphologyVsOpenCv, ClosingOpeningAndDilationMatchMorphologyEx) {
  std::mt19937 rng(5);
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
  for (const auto& s : {std::pair{160, 120}, std::pair{640, 480}, std::pair{67, 33}}) {
    const int w = s.first, h = s.second;
    MaskMorphology morph(w, h);
    for (int trial = 0; trial < 4; ++trial) {
      const cv::Mat mask = random_mask(w, h, rng, 0.3 + 0.1 * trial);
      const cv::Mat binary = mask * 255;
      struct Case {
        MorphologyOptions ours;
        cv::Mat expected;
      };
      cv::Mat closed, opened, open_close, dilated;
      cv::morphologyEx(binary, closed, cv::MORPH_CLOSE, kernel);
      cv::morphologyEx(binary, opened, cv::MORPH_OPEN, kernel);
      cv::morphologyEx(opened, open_close, cv::MORPH_CLOSE, kernel);
      cv::dilate(closed, dilated, kernel, cv::Point(-1, -1), 2);
      const Case cases[] = {{{false, true, 0}, closed},
                            {{true, false, 0}, opened},
                            {{true, true, 0}, open_close},
                            {{false, true, 2}, dilated}};
      for (const Case& c : cases) {
        cv::Mat ours = mask.clone();
        morph.apply({w, h, std::span<std::uint8_t>(ours.ptr<std::uint8_t>(0), ours.total())},
                    c.ours);
        const cv::Mat differ = (ours * 255) != c.expected;
        EXPECT_EQ(cv::countNonZero(differ), 0)
            << w << "x" << h << " opening " << c.ours.opening << " closing " << c.ours.closing
            << " dilate " << c.ours.dilate_px;
      }
    }
  }
}

TEST(RangeMedianVsOpenCv, MatchesMedianBlurInTheInterior) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(0.5f, 7.0f);
  const int w = 160, h = 120;
  cv::Mat range(h, w, CV_32F);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      range.at<float>(y, x) = u(rng);
  cv::Mat blurred;
  cv::medianBlur(range, blurred, 3);
  std::vector<std::uint8_t> valid(static_cast<std::size_t>(w) * h, 1);
  std::vector<float> out(valid.size());
  ASSERT_TRUE(median3x3_usable({w, h, std::span<const float>(range.ptr<float>(0), range.total())},
                               {w, h, valid}, {w, h, out}));
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x)
      ASSERT_EQ(out[static_cast<std::size_t>(y) * w + x], blurred.at<float>(y, x)) << x << "," << y;
}

}  // namespace
}  // namespace vigil::pipeline
