// cycles.jsonl lines (gateway/service/cycle_log.hpp): each camera's entry says what it has at the
// closest point ("closest": the kind of its piece, or null), so that a run's records show what
// limits the distance. The HIL checker and the report read these lines with Python's json.
#include <gtest/gtest.h>

#include <array>
#include <string>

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

}  // namespace
}  // namespace vigil::gateway
