#include <gtest/gtest.h>

#include "firmware/camera_app/stage_stats.hpp"

namespace vigil::firmware {
namespace {

TEST(StageStats, NearestRankPercentiles) {
  StageStats s({"a", "b"}, 1000);
  for (int i = 1; i <= 100; ++i)
    s.record(0, static_cast<std::uint64_t>(i) * 1000);
  const auto sum = s.summary();
  ASSERT_EQ(sum.size(), 2u);
  EXPECT_EQ(sum[0].samples, 100u);
  EXPECT_DOUBLE_EQ(sum[0].median_us, 50.0);  // nearest rank: ceil(0.5 * 100) = 50th
  EXPECT_DOUBLE_EQ(sum[0].p99_us, 99.0);
  EXPECT_DOUBLE_EQ(sum[0].max_us, 100.0);
  EXPECT_EQ(sum[1].samples, 0u);
  EXPECT_FALSE(s.wrapped());
}

TEST(StageStats, WindowKeepsTheMostRecent) {
  StageStats s({"a"}, 10);
  for (int i = 0; i < 100; ++i)
    s.record(0, i < 90 ? 1'000'000 : 1000);
  EXPECT_TRUE(s.wrapped());
  const auto sum = s.summary();
  EXPECT_EQ(sum[0].samples, 100u);
  EXPECT_DOUBLE_EQ(sum[0].max_us, 1.0);
}

TEST(StageStats, OutOfRangeStageIgnored) {
  StageStats s({"a"}, 4);
  s.record(5, 1);
  EXPECT_EQ(s.summary()[0].samples, 0u);
}

}  // namespace
}  // namespace vigil::firmware
