// cycles.jsonl lines (gateway/service/cycle_log.hpp): each camera's entry says what it has at the
// closest point ("closest": the kind of its piece, or null), so that a run's records show what
// limits the distance. The HIL checker and the report read these lines with Python's json.
#include <gtest/gtest.h>

#include <array>
#include <limits>
#include <string>
#include <vector>

#include "gateway/service/cycle_log.hpp"

namespace vigil::gateway {
namespace {

std::string format(const CycleReport& r) {
  std::array<char, 8192> buf{};
  const std::size_t n = format_cycle_json(r, buf, 0);
  return std::string(buf.data(), n);
}

TEST(CycleLog, EachCameraNamesTheKindOfItsClosestPiece) {
  std::array<CameraCycleStatus, 3> cams{};
  for (std::size_t i = 0; i < cams.size(); ++i) {
    cams[i].node_id = static_cast<std::uint16_t>(i + 1);
    cams[i].seen = true;
    cams[i].occupancy_valid = true;
    cams[i].workcell_digest = 0xF0A0AE12u;
    cams[i].workcell_same = true;
    cams[i].calibration_digest = 0x1CCFF4B5u;
    cams[i].calibration_same = true;
  }
  cams[0].level = 3;
  cams[0].use = fusion::CameraUse::kFused;
  cams[0].has_closest = true;
  cams[0].closest_kind = fusion::PieceKind::kUnseen;
  cams[1].level = 3;
  cams[1].use = fusion::CameraUse::kFused;
  cams[1].has_closest = true;
  cams[1].closest_kind = fusion::PieceKind::kRobotShadow;
  cams[2].level = 5;
  cams[2].use = fusion::CameraUse::kImplausible;
  CycleReport r;
  r.has_distance = true;
  r.distance_m = 0.25;
  r.cameras = cams;
  const std::string line = format(r);
  ASSERT_FALSE(line.empty());
  EXPECT_NE(line.find(R"({"id":1,"level":3,"state":"ok","age_ms":0.000,"use":"fused",)"
                      R"("closest":"unseen","rejected":0,"lost":0})"),
            std::string::npos)
      << line;
  EXPECT_NE(line.find(R"("use":"fused","closest":"robot_shadow","rejected")"), std::string::npos)
      << line;
  const std::size_t third = line.find(R"({"id":3,)");
  ASSERT_NE(third, std::string::npos) << line;
  EXPECT_NE(line.find(R"(,"closest":null,"rejected":0,"lost":0})", third), std::string::npos)
      << line;
  EXPECT_EQ(line.back(), '}');
}

TEST(CycleLog, ALineThatDoesNotFitIsNotWritten) {
  CameraCycleStatus cam;
  cam.has_closest = true;
  CycleReport r;
  r.cameras = std::span<const CameraCycleStatus>(&cam, 1);
  std::array<char, 64> small{};
  EXPECT_EQ(format_cycle_json(r, small, 0), 0u);
}

// The widest line a configured gateway writes: every fault, 64-bit counters and ages at their
// maximum, the longest names, distances and points far beyond any cell. It must fit the log's
// buffer with room to spare (cycle_line_capacity's claim), from 1 camera to far more than a cell
// has: a line lost for size would be a cycle missing from the record.
TEST(CycleLog, TheWidestLineFitsTheCapacityForItsCameras) {
  constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
  for (const std::size_t n : {std::size_t{1}, std::size_t{12}, std::size_t{64}, std::size_t{256}}) {
    std::vector<CameraCycleStatus> cams(n);
    for (CameraCycleStatus& c : cams) {
      c.node_id = std::numeric_limits<std::uint16_t>::max();
      c.level = std::numeric_limits<int>::min();
      c.seen = true;
      c.workcell_digest = 1;
      c.workcell_same = true;
      c.calibration_digest = 1;
      c.calibration_same = false;  // "other_calibration": the longest state
      c.age_ns = kMax;
      c.use = fusion::CameraUse::kImplausible;
      c.has_closest = true;
      c.closest_kind = fusion::PieceKind::kRobotShadow;
      c.rejected = kMax;
      c.lost = kMax;
    }
    CycleReport r;
    r.cycle = kMax;
    r.t_ns = kMax;
    r.capture_ns = 1;
    r.has_distance = true;
    r.distance_m = -1e6;
    r.distance_at_send_m = -1e6;
    r.robot_point = geo::Vec3(-1e6, -1e6, -1e6);
    r.object_point = geo::Vec3(-1e6, -1e6, -1e6);
    r.source = fusion::Source::kLevel5;
    r.source_camera = std::numeric_limits<std::uint16_t>::max();
    r.shadow_beyond_robot_m3 = 1e9;
    r.speed_limit = -1.0;
    r.max_tool_speed_mps = -1e6;
    r.faults = 0xFFFFFFFFu;
    r.latency_ns = kMax;
    r.joint_age_ns = kMax;
    r.step_ns.fill(kMax);
    r.cycle_ns = kMax;
    r.cameras = cams;
    const std::size_t capacity = cycle_line_capacity(n);
    std::vector<char> buf(capacity);
    const std::size_t len = format_cycle_json(r, buf, kMax);
    ASSERT_GT(len, 0u) << n << " cameras";
    EXPECT_LE(2 * len, capacity) << n << " cameras: " << len << " of " << capacity;
  }
}

TEST(CycleLog, WritesEveryLineOfAManyCameraGatewayAndCountsThem) {
  constexpr std::size_t kCameras = 64;  // ~190 bytes each: beyond a fixed 8 KiB line
  std::vector<CameraCycleStatus> cams(kCameras);
  for (std::size_t i = 0; i < kCameras; ++i) {
    cams[i].node_id = static_cast<std::uint16_t>(1000 + i);
    cams[i].seen = true;
    cams[i].rejected = 123456789;
  }
  CycleReport r;
  r.cameras = cams;
  const std::string path = ::testing::TempDir() + "vigil_cycle_log_many.jsonl";
  std::string error;
  auto log = CycleLog::open(path, error, kCameras);
  ASSERT_NE(log, nullptr) << error;
  for (int i = 0; i < 3; ++i) {
    r.cycle = static_cast<std::uint64_t>(i);
    log->write(r);
  }
  log->flush();
  EXPECT_EQ(log->lines(), 3u);
  EXPECT_EQ(log->errors(), 0u);
  std::FILE* f = std::fopen(path.c_str(), "r");
  ASSERT_NE(f, nullptr);
  std::string text;
  for (int c = std::fgetc(f); c != EOF; c = std::fgetc(f))
    text.push_back(static_cast<char>(c));
  std::fclose(f);
  std::size_t newlines = 0, ids = 0;
  for (char c : text)
    newlines += c == '\n' ? 1 : 0;
  for (std::size_t at = text.find("\"id\":"); at != std::string::npos;
       at = text.find("\"id\":", at + 1))
    ++ids;
  EXPECT_EQ(newlines, 3u);
  EXPECT_EQ(ids, 3 * kCameras);
  EXPECT_NE(text.find("\"id\":1063,"), std::string::npos);
}

TEST(CycleLog, AnUnwritablePathIsAnErrorNamingIt) {
  std::string error;
  EXPECT_EQ(CycleLog::open("/nonexistent-dir/cycles.jsonl", error, 4), nullptr);
  EXPECT_NE(error.find("/nonexistent-dir/cycles.jsonl"), std::string::npos) << error;
}

}  // namespace
}  // namespace vigil::gateway
